// Direct light from the directional lights plus the local lights listed for the pixel's grid
// cell (tiles or clusters: light_grid.wgsl).


fn direct_radiance(s: Surface, c: ShadingContext, pixel: vec2f, view_depth: f32) -> vec3f {
    var radiance = vec3f(0.0);
    for (var i = 0u; i < frame.directional_count; i++) {
        radiance += shade_light_shadowed(s, c, i);
    }
    let range = cell_ranges[light_cell(pixel, view_depth)];
    let end = min(range.x + range.y, grid.capacity);
    for (var j = range.x; j < end; j++) {
        radiance += shade_light_shadowed(s, c, cell_lights[j]);
    }
    return radiance;
}
