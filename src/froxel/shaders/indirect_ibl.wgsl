// Indirect light of a shading pass without ray-traced effects: the environment (ibl.wgsl).

fn indirect_light(s: Surface, c: ShadingContext, pixel: vec2f) -> vec3f {
    return ibl_radiance(s, c);
}
