// The camera's velocity (compute): each pixel's surface point, from its depth, through this
// and last frame's view-projections. The background is a point at infinity (its direction).

@compute @workgroup_size(8, 8)
fn cs_camera_velocity(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(velocity);
    if (any(id.xy >= size)) {
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let depth = textureLoad(depth_texture, vec2i(id.xy), 0);
    let ndc = vec2f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    // Reversed Z: depth 0 is infinitely far (a direction, w = 0, with an infinite projection).
    let world = view.inv_view_proj * vec4f(ndc, depth, 1.0);
    let now = view.view_proj * world;
    let before = view.previous_view_proj * world;
    textureStore(velocity, vec2i(id.xy), vec4f(motion_pixels(now, before), 0.0, 0.0));
}
