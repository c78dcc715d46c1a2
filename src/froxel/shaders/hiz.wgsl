// The depth pyramid of a view (hierarchical Z) in a storage buffer: level 0 is the view's
// reversed-Z depth, one f32 per pixel; a texel of level k holds the smallest depth (the
// farthest surface) of the pixels [2^k x, 2^k (x + 1)) x [2^k y, 2^k (y + 1)) inside the image,
// so level k is ceil(width / 2^k) x ceil(height / 2^k). Levels follow each other in the
// buffer. An instance is occluded when its nearest point is farther than the farthest
// surface of every pixel its screen rectangle covers.

// Larger than any depth: texels outside a level bound nothing.
const HIZ_NONE: f32 = 3.0e38;

fn hiz_level_size(base: vec2u, level: u32) -> vec2u {
    let round = (1u << level) - 1u;
    return max((base + vec2u(round)) >> vec2u(level), vec2u(1u));
}

fn hiz_level_offset(base: vec2u, level: u32) -> u32 {
    var offset = 0u;
    for (var k = 0u; k < level; k++) {
        let s = hiz_level_size(base, k);
        offset += s.x * s.y;
    }
    return offset;
}

// The screen rectangle and nearest depth of a world-space box through a view-projection:
// (x0, y0, x1, y1) in pixels (inclusive, clamped to the image) and the largest reversed-Z
// depth; `valid` false when part of the box is in front of the near plane (no test then).
struct ScreenBox {
    rect: vec4i,
    depth: f32,
    valid: bool,
}

fn project_box(lo: vec3f, hi: vec3f, view_proj: mat4x4f, size: vec2u) -> ScreenBox {
    var out: ScreenBox;
    var pmin = vec2f(3.0e38);
    var pmax = vec2f(-3.0e38);
    var depth = 0.0;
    for (var c = 0u; c < 8u; c++) {
        let corner = select(lo, hi, vec3<bool>((c & 1u) != 0u, (c & 2u) != 0u, (c & 4u) != 0u));
        let clip = view_proj * vec4f(corner, 1.0);
        if (clip.w <= 1e-7 || clip.z >= clip.w) {
            out.valid = false;
            return out;
        }
        let ndc = clip.xyz / clip.w;
        let pixel = vec2f(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * vec2f(size);
        pmin = min(pmin, pixel);
        pmax = max(pmax, pixel);
        depth = max(depth, ndc.z);
    }
    // One pixel of margin: the box's fragments sit at pixel centres inside [pmin, pmax].
    let limit = vec2f(size) - 1.0;
    let a = clamp(floor(pmin) - 1.0, vec2f(0.0), limit);
    let b = clamp(floor(pmax) + 1.0, vec2f(0.0), limit);
    out.rect = vec4i(vec2i(a), vec2i(b));
    out.depth = depth;
    out.valid = pmin.x <= f32(size.x) && pmin.y <= f32(size.y) && pmax.x >= 0.0 && pmax.y >= 0.0;
    return out;
}
