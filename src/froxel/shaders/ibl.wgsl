// Image-based lighting: the split-sum approximation (Karis 2013, "Real Shading in Unreal
// Engine 4") of the environment's light reflected by the surface, per BRDF_MODEL
// (docs/ibl.md). Diffuse uses the irradiance cube E (lux): a Lambertian surface reflects
// albedo E / pi. Specular uses the GGX-prefiltered radiance at LOD = roughness * max_lod times
// the directional albedo F0 A + B of the split-sum LUT. Occlusion scales both: it only ever
// applies to indirect light.

// Karis 2013 and LearnOpenGL "Diffuse irradiance": Schlick's Fresnel with F90 limited by
// roughness, the seed model's approximation of Fresnel averaged over the specular lobe (F90 is
// 1 but for KHR_materials_specular's weight).
fn F_SchlickRoughness(NoV: f32, F0: vec3f, F90: f32, perceptual_roughness: f32) -> vec3f {
    return F0 + (max(vec3f(F90 * (1.0 - perceptual_roughness)), F0) - F0) * pow5(1.0 - NoV);
}

// Directional albedo of the specular lobe, split into single scattering (F0 A + F90 B) and the
// multiple scattering it misses: Fdez-Aguera 2019, "A Multiple-Scattering Microfacet Model for
// Real-Time Image-based Lighting" (Favg = F0 + (F90 - F0) / 21 is Schlick's hemispherical mean).
struct SpecularAlbedo {
    single: vec3f,    // FssEss
    multiple: vec3f,  // Fms Ems
}

fn specular_albedo_ms(F0: vec3f, F90: vec3f, A: f32, B: f32) -> SpecularAlbedo {
    let FssEss = F0 * A + F90 * B;
    let Ems = 1.0 - (A + B);
    let Favg = F0 + (F90 - F0) / 21.0;
    let Fms = FssEss * Favg / (vec3f(1.0) - Ems * Favg);
    return SpecularAlbedo(FssEss, Fms * Ems);
}

// The glTF models' split-sum albedo: with multiple scattering for gltf-ms, without for gltf.
fn specular_albedo(F0: vec3f, F90: vec3f, A: f32, B: f32) -> SpecularAlbedo {
    if (BRDF_MODEL == 2u) {
        return specular_albedo_ms(F0, F90, A, B);
    }
    return SpecularAlbedo(F0 * A + F90 * B, vec3f(0.0));
}

fn mix_albedo(a: SpecularAlbedo, b: SpecularAlbedo, t: f32) -> SpecularAlbedo {
    return SpecularAlbedo(mix(a.single, b.single, t), mix(a.multiple, b.multiple, t));
}

// What a surface's image-based lighting is made of, per BRDF_MODEL: radiance towards the eye =
// specular x prefiltered radiance + white_diffuse x E / pi + base x (what its dielectric base
// layer sends out: base colour x E / pi for an opaque surface; a transmissive one mixes in the
// light it lets through, transparent.wgsl). Depends on the split-sum LUT, not on the map.
// The dielectric's Fresnel is Schlick(F0 = dielectric_f0(s), F90 = s.specular); an iridescent
// film replaces both Fresnels by mix(Schlick, the film's at NoV, iridescence) (glTF models).
// Sheen and clearcoat layer over this base (indirect_reflected).
struct IblWeights {
    specular: vec3f,
    white_diffuse: vec3f,  // multiple scattering of the specular lobes, treated as diffuse
    base: vec3f,
}

fn ibl_weights(s: Surface, c: ShadingContext) -> IblWeights {
    let dfg = dfg_lookup(c.NoV, s.perceptual_roughness);
    let F0_d = dielectric_f0(s);
    var w: IblWeights;
    if (BRDF_MODEL == 0u) {
        // Seed: kD = (1 - F)(1 - metallic), specular = prefiltered (F A + B), separable-Smith LUT.
        let F0 = mix(F0_d, s.base_color, s.metallic);
        let F90 = mix(s.specular, 1.0, s.metallic);
        let F = F_SchlickRoughness(c.NoV, F0, F90, s.perceptual_roughness);
        w.specular = F * dfg.z + F90 * dfg.w;
        w.base = (vec3f(1.0) - F) * (1.0 - s.metallic);
        return w;
    }
    // glTF: fresnel_mix(F0, diffuse, specular) mixed with the metal lobe by metallic; gltf-ms
    // treats the multiply scattered energy as diffuse (Fdez-Aguera), and the diffuse lobe gets
    // what the specular lobe leaves.
    var d = specular_albedo(F0_d, vec3f(s.specular), dfg.x, dfg.y);
    var m = specular_albedo(s.base_color, vec3f(1.0), dfg.x, dfg.y);
    if (has_lobe(s, MATERIAL_LOBE_IRIDESCENCE)) {
        // The film's Fresnel at NoV stands for both ends of the split sum (F0 = F90).
        let I_d = s.specular * eval_iridescence(1.0, s.iridescence_ior, c.NoV,
                                                s.iridescence_thickness, s.f0);
        let I_m = eval_iridescence(1.0, s.iridescence_ior, c.NoV, s.iridescence_thickness,
                                   s.base_color);
        d = mix_albedo(d, specular_albedo(I_d, I_d, dfg.x, dfg.y), s.iridescence);
        m = mix_albedo(m, specular_albedo(I_m, I_m, dfg.x, dfg.y), s.iridescence);
    }
    w.specular = mix(d.single, m.single, s.metallic);
    w.white_diffuse = mix(d.multiple, m.multiple, s.metallic);
    w.base = vec3f(1.0 - max3(d.single + d.multiple)) * (1.0 - s.metallic);
    return w;
}

// Incident light that image-based lighting weighs (indirect_reflected), averaged over each
// lobe. The sheen's lobe spreads over the hemisphere, strongest towards its horizon (a
// Charlie-prefiltered map, as the Sample Renderer makes, averages the light around there):
// it takes the diffuse average too (docs/shading.md, [ibl-light]).
struct IndirectRadiance {
    diffuse: vec3f,   // E / pi at N: what a white Lambertian surface reflects
    specular: vec3f,  // incident radiance averaged over the base's specular lobe
    coat: vec3f,      // ... over the clearcoat's lobe (KHR_materials_clearcoat)
}

// Where the base's specular lobe looks for light: V mirrored about N, or about the bent normal
// of an anisotropic lobe (anisotropic_bent_normal).
fn specular_direction(s: Surface) -> vec3f {
    var N = s.N;
    if (has_lobe(s, MATERIAL_LOBE_ANISOTROPY)) {
        N = anisotropic_bent_normal(s.N, s.V, s.anisotropy_T, s.anisotropy,
                                    s.perceptual_roughness);
    }
    return reflect(-s.V, N);
}

// The environment's light for each lobe of `s`: the irradiance at N, and the GGX-prefiltered
// radiance at each specular lobe's direction and roughness.
fn environment_light(s: Surface) -> IndirectRadiance {
    var l: IndirectRadiance;
    l.diffuse = sample_irradiance(s.N) * INV_PI;
    l.specular = sample_prefiltered(specular_direction(s), s.perceptual_roughness);
    if (has_lobe(s, MATERIAL_LOBE_CLEARCOAT)) {
        l.coat = sample_prefiltered(reflect(-s.V, s.clearcoat_N), s.clearcoat_roughness);
    }
    return l;
}

// Radiance reflected towards the eye from the environment (a transmissive surface's base layer
// reflects 1 - transmission of it; the rest of that layer is the transmitted light).
fn ibl_radiance(s: Surface, c: ShadingContext) -> vec3f {
    if (environment.enabled == 0u) {
        return vec3f(0.0);
    }
    return indirect_reflected(s, c, environment_light(s)) * s.occlusion;
}

// Light arriving from every direction reflected towards the eye (the environment's, or
// ray-traced reflections and GI): the base's split sum, then the sheen and the clearcoat over
// it as their punctual layering does, with their directional albedos (KHR_materials_sheen:
// sheen colour E_sheen(NoV) and the base scaled by 1 - max(sheen colour) E_sheen(NoV);
// KHR_materials_clearcoat: mix(that, the coat's split-sum albedo A + B, clearcoat F_coat(NcoV))).
fn indirect_reflected(s: Surface, c: ShadingContext, l: IndirectRadiance) -> vec3f {
    let w = ibl_weights(s, c);
    var reflected = w.specular * l.specular
        + (w.white_diffuse + w.base * s.base_color * (1.0 - s.transmission)) * l.diffuse;
    if (has_lobe(s, MATERIAL_LOBE_SHEEN)) {
        reflected = s.sheen_color * c.E_sheen * l.diffuse
            + reflected * (1.0 - max3(s.sheen_color) * c.E_sheen);
    }
    if (has_lobe(s, MATERIAL_LOBE_CLEARCOAT)) {
        let NcoV = max(dot(s.clearcoat_N, s.V), 1e-4);
        let coat = dfg_lookup(NcoV, s.clearcoat_roughness);
        reflected = mix(reflected, (coat.x + coat.y) * l.coat,
                        s.clearcoat * clearcoat_fresnel(NcoV));
    }
    return reflected;
}
