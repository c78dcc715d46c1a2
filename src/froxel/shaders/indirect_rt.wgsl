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
    var diffuse_radiance = vec3f(0.0);
    var specular_radiance = vec3f(0.0);
    if (environment.enabled != 0u) {
        diffuse_radiance = sample_irradiance(s.N) * INV_PI;
        specular_radiance = sample_prefiltered(reflect(-s.V, s.N), s.perceptual_roughness);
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
        diffuse_radiance = textureLoad(rt_gi, p, 0).rgb;
        diffuse_occlusion = s.occlusion;
    }
    if (RT_REFLECTIONS) {
        let r = textureLoad(rt_reflections, p, 0);
        specular_radiance = mix(specular_radiance, r.rgb, r.a);
        specular_occlusion = mix(specular_occlusion, s.occlusion, r.a);
    }
    return indirect_reflected(s, c, diffuse_radiance * diffuse_occlusion,
                              specular_radiance * specular_occlusion);
}
