// Image-based lighting: the split-sum approximation (Karis 2013, "Real Shading in Unreal
// Engine 4") of the environment's light reflected by the surface, per BRDF_MODEL
// (docs/ibl.md). Diffuse uses the irradiance cube E (lux): a Lambertian surface reflects
// albedo E / pi. Specular uses the GGX-prefiltered radiance at LOD = roughness * max_lod times
// the directional albedo F0 A + B of the split-sum LUT. Occlusion scales both: it only ever
// applies to indirect light.

// Karis 2013 and LearnOpenGL "Diffuse irradiance": Schlick's Fresnel with F90 limited by
// roughness, the seed model's approximation of Fresnel averaged over the specular lobe.
fn F_SchlickRoughness(NoV: f32, F0: vec3f, perceptual_roughness: f32) -> vec3f {
    return F0 + (max(vec3f(1.0 - perceptual_roughness), F0) - F0) * pow5(1.0 - NoV);
}

// Directional albedo of the specular lobe, split into single scattering (F0 A + B) and the
// multiple scattering it misses: Fdez-Aguera 2019, "A Multiple-Scattering Microfacet Model for
// Real-Time Image-based Lighting" (Favg = F0 + (1 - F0) / 21 is Schlick's hemispherical mean).
struct SpecularAlbedo {
    single: vec3f,    // FssEss
    multiple: vec3f,  // Fms Ems
}

fn specular_albedo_ms(F0: vec3f, F90: f32, A: f32, B: f32) -> SpecularAlbedo {
    let FssEss = F0 * A + F90 * B;
    let Ems = 1.0 - (A + B);
    let Favg = F0 + (vec3f(1.0) - F0) / 21.0;
    let Fms = FssEss * Favg / (vec3f(1.0) - Ems * Favg);
    return SpecularAlbedo(FssEss, Fms * Ems);
}

// What a surface's image-based lighting is made of, per BRDF_MODEL: radiance towards the eye =
// specular x prefiltered radiance + white_diffuse x E / pi + base x (what its dielectric base
// layer sends out: base colour x E / pi for an opaque surface; a transmissive one mixes in the
// light it lets through, transparent.wgsl). Depends on the split-sum LUT, not on the map.
// The dielectric lobe has F0 = f0 s and F90 = s (KHR_materials_ior's f0, KHR_materials_specular's
// s; the seed model has no specularFactor).
struct IblWeights {
    specular: vec3f,
    white_diffuse: vec3f,  // multiple scattering of the specular lobes, treated as diffuse
    base: vec3f,
}

fn ibl_weights(s: Surface, c: ShadingContext) -> IblWeights {
    let dfg = dfg_lookup(c.NoV, s.perceptual_roughness);
    var w: IblWeights;
    if (BRDF_MODEL == 0u) {
        // Seed: kD = (1 - F)(1 - metallic), specular = prefiltered (F A + B), separable-Smith LUT.
        let F0 = mix(vec3f(s.f0), s.base_color, s.metallic);
        let F = F_SchlickRoughness(c.NoV, F0, s.perceptual_roughness);
        w.specular = F * dfg.z + dfg.w;
        w.base = (vec3f(1.0) - F) * (1.0 - s.metallic);
    } else if (BRDF_MODEL == 1u) {
        // glTF: fresnel_mix(F0, diffuse, specular) mixed with the metal lobe by metallic.
        let dielectric_albedo = s.f0 * s.specular * dfg.x + s.specular * dfg.y;
        let metal_albedo = s.base_color * dfg.x + dfg.y;
        w.specular = mix(vec3f(dielectric_albedo), metal_albedo, s.metallic);
        w.base = vec3f((1.0 - dielectric_albedo) * (1.0 - s.metallic));
    } else {
        // glTF with Fdez-Aguera's multiple scattering: the multiply scattered energy is
        // treated as diffuse, and the diffuse lobe gets what the specular lobe leaves.
        let d = specular_albedo_ms(vec3f(s.f0 * s.specular), s.specular, dfg.x, dfg.y);
        let m = specular_albedo_ms(s.base_color, 1.0, dfg.x, dfg.y);
        w.specular = mix(d.single, m.single, s.metallic);
        w.white_diffuse = mix(d.multiple, m.multiple, s.metallic);
        w.base = (vec3f(1.0) - d.single - d.multiple) * (1.0 - s.metallic);
    }
    return w;
}

// Radiance reflected towards the eye from the environment (a transmissive surface's base layer
// reflects 1 - transmission of it; the rest of that layer is the transmitted light).
fn ibl_radiance(s: Surface, c: ShadingContext) -> vec3f {
    if (environment.enabled == 0u) {
        return vec3f(0.0);
    }
    let R = reflect(-s.V, s.N);
    let diffuse_radiance = sample_irradiance(s.N) * INV_PI;  // reflected by a white Lambertian
    let specular_radiance = sample_prefiltered(R, s.perceptual_roughness);
    return indirect_reflected(s, c, diffuse_radiance, specular_radiance) * s.occlusion;
}

// Light arriving from every direction reflected towards the eye: `diffuse_radiance` is what a
// white Lambertian surface would reflect (E / pi), `specular_radiance` the incident radiance
// averaged over the specular lobe (the environment's, or ray-traced reflections). A
// transmissive surface's base layer reflects 1 - transmission of the diffuse light (the rest
// of that layer is the transmitted light, transparent.wgsl).
fn indirect_reflected(s: Surface, c: ShadingContext, diffuse_radiance: vec3f,
                      specular_radiance: vec3f) -> vec3f {
    let w = ibl_weights(s, c);
    return w.specular * specular_radiance
        + (w.white_diffuse + w.base * s.base_color * (1.0 - s.transmission)) * diffuse_radiance;
}
