// Indirect light of a shading pass with ray-traced effects (rt_effects.wgsl, denoised): the
// environment's light (ibl.wgsl) with, where enabled, ray-traced ambient occlusion (rt_ao.r
// scales the indirect light), reflections (rt_reflections: radiance, and in a the weight that
// blends it over the prefiltered environment: 1 on smooth surfaces, 0 above the roughness
// threshold) and one-bounce diffuse GI (rt_gi: the radiance a white Lambertian surface would
// reflect, replacing the irradiance map's).

override RT_AO: bool = false;
override RT_REFLECTIONS: bool = false;
override RT_GI: bool = false;

fn indirect_light(s: Surface, c: ShadingContext, pixel: vec2f) -> vec3f {
    let p = vec2i(pixel);
    var l = IndirectRadiance(vec3f(0.0), vec3f(0.0), vec3f(0.0));
    if (environment.enabled != 0u) {
        l = environment_light(s);
    }
    var diffuse_occlusion = s.occlusion;
    var specular_occlusion = s.occlusion;
    if (RT_AO) {
        let ao = textureLoad(rt_ao, p, 0).r;
        diffuse_occlusion *= ao;
        specular_occlusion *= ao;
    }
    if (RT_GI) {
        // Traced rays see what occludes them: only the material's occlusion still applies.
        l.diffuse = textureLoad(rt_gi, p, 0).rgb;
        diffuse_occlusion = s.occlusion;
    }
    if (RT_REFLECTIONS) {
        // One reflection ray, traced about the base's normal, stands for both specular lobes.
        let r = textureLoad(rt_reflections, p, 0);
        l.specular = mix(l.specular, r.rgb, r.a);
        l.coat = mix(l.coat, r.rgb, r.a);
        specular_occlusion = mix(specular_occlusion, s.occlusion, r.a);
    }
    l.diffuse *= diffuse_occlusion;
    l.specular *= specular_occlusion;
    l.coat *= specular_occlusion;
    return indirect_reflected(s, c, l);
}
