// Direct light from every light (forward, deferred).

fn direct_radiance(s: Surface, c: ShadingContext, pixel: vec2f, view_depth: f32) -> vec3f {
    var radiance = vec3f(0.0);
    for (var i = 0u; i < frame.light_count; i++) {
        radiance += shade_light_shadowed(s, c, i);
    }
    return radiance;
}
