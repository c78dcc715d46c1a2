// Indirect light of a shading pass with GTAO (render/passes/gtao.py): the environment's light
// (ibl.wgsl) with the visibility multiplying the material's occlusion and the bent normal
// (world space, the `ao` texture's xyz) gathering the diffuse irradiance. Direct light and
// emission are untouched.

fn indirect_light(s: Surface, c: ShadingContext, pixel: vec2f) -> vec3f {
    if (environment.enabled == 0u) {
        return vec3f(0.0);
    }
    let gtao = textureLoad(ao, vec2i(pixel), 0);
    let bent = select(s.N, normalize(gtao.xyz), dot(gtao.xyz, gtao.xyz) > 1e-6);
    var l = environment_light(s);
    l.diffuse = sample_irradiance(bent) * INV_PI;
    let occlusion = s.occlusion * saturate(gtao.w);
    return indirect_reflected(s, c, l) * occlusion;
}
