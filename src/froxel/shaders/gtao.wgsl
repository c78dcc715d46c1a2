// GTAO (render/passes/gtao.py): what the slice integration and the denoiser share. View
// space is right handed, the camera looks down -Z; pixel coordinates grow right and down.

// View-space position of pixel p (integer coordinates) from its depth.
fn gtao_view_position(p: vec2i, size: vec2f) -> vec3f {
    let depth = textureLoad(depth_texture, p, 0);
    let uv = (vec2f(p) + 0.5) / size;
    let q = view.inv_proj * vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return q.xyz / q.w;
}

// The view-space normal of the depth buffer: per axis, the neighbour whose position is
// nearer the pixel's plane (so edges take the side they belong to).
fn gtao_normal(p: vec2i, P: vec3f, size: vec2f) -> vec3f {
    let hi = vec2i(size) - 1;
    let right = gtao_view_position(min(p + vec2i(1, 0), hi), size) - P;
    let left = P - gtao_view_position(max(p - vec2i(1, 0), vec2i(0)), size);
    let down = gtao_view_position(min(p + vec2i(0, 1), hi), size) - P;
    let up = P - gtao_view_position(max(p - vec2i(0, 1), vec2i(0)), size);
    // At the image's border only the inner neighbour exists.
    let use_right = p.x == 0 || (p.x < hi.x && abs(right.z) < abs(left.z));
    let use_down = p.y == 0 || (p.y < hi.y && abs(down.z) < abs(up.z));
    let dx = select(left, right, use_right);
    let dy = select(up, down, use_down);
    // x grows right and y down on screen: dy x dx points towards the camera.
    return normalize(cross(dy, dx));
}

// The 4x4 ordered-dither (Bayer) rank of a pixel, in [0, 16): each 4x4 block holds every
// rotation of the slice pattern once, so the denoiser's 4x4 average integrates them all.
fn gtao_pattern(p: vec2i) -> f32 {
    let x = u32(p.x) & 3u;
    let y = u32(p.y) & 3u;
    let bayer = array<u32, 16>(0u, 8u, 2u, 10u, 12u, 4u, 14u, 6u, 3u, 11u, 1u, 9u, 15u, 7u,
                               13u, 5u);
    return f32(bayer[y * 4u + x]);
}
