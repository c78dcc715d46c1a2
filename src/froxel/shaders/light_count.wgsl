// Lights listed for each pixel's tile or cluster (the light-count heat map).


@compute @workgroup_size(8, 8)
fn cs_light_count(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= vec2u(view.viewport.xy))) {
        return;
    }
    let depth = load_scene_depth(vec2i(id.xy));
    var count = 0.0;
    if (depth > 0.0) {
        let pixel = vec2f(id.xy) + 0.5;
        let range = cell_ranges[light_cell(pixel, view_depth(depth, pixel * view.viewport.zw))];
        count = f32(min(range.x + range.y, grid.capacity) - min(range.x, grid.capacity));
    }
    textureStore(light_count, vec2i(id.xy), vec4f(count, 0.0, 0.0, 0.0));
}
