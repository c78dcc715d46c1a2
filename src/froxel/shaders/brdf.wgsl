// Cook-Torrance microfacet BRDF terms and the models that compose them (docs/shading.md).
// Which model runs is chosen per pipeline by overrides:
//   BRDF_MODEL 0 "seed", 1 "gltf", 2 "gltf-ms";  DIFFUSE_MODEL 0 Lambert, 1 Burley.

override BRDF_MODEL: u32 = 2u;
override DIFFUSE_MODEL: u32 = 0u;

// Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces", eq. 33 (GGX)
// Precision: 1 + NoH^2 (a^2 - 1) cancels in f32 as NoH -> 1 (D off by 0.6 % at roughness 0.045);
// the same value as (1 - NoH)(1 + NoH) + (NoH a)^2 adds two non-negative terms instead.
fn D_GGX(NoH: f32, a: f32) -> f32 {
    let a2 = a * a;
    let f = (1.0 - NoH) * (1.0 + NoH) + NoH * NoH * a2;
    return a2 / (PI * f * f);
}

// Schlick 1994 approximation of Smith's G1 for GGX, with Karis 2013's k
fn G_SchlickGGX(NoX: f32, k: f32) -> f32 {
    return NoX / (NoX * (1.0 - k) + k);
}

// Karis 2013, "Real Shading in Unreal Engine 4": separable Smith, k = (roughness + 1)^2 / 8
fn G_Smith(NoV: f32, NoL: f32, perceptual_roughness: f32) -> f32 {
    let r = perceptual_roughness + 1.0;
    let k = r * r / 8.0;
    return G_SchlickGGX(NoV, k) * G_SchlickGGX(NoL, k);
}

// Heitz 2014, "Understanding the Masking-Shadowing Function", eq. 99; glTF 2.0 Appendix B.3.2.
// V = G / (4 NoV NoL), height-correlated Smith for GGX.
fn V_SmithGGXCorrelated(NoV: f32, NoL: f32, a: f32) -> f32 {
    let a2 = a * a;
    let GGXV = NoL * sqrt(NoV * NoV * (1.0 - a2) + a2);
    let GGXL = NoV * sqrt(NoL * NoL * (1.0 - a2) + a2);
    return 0.5 / (GGXV + GGXL);
}

// Schlick 1994, "An Inexpensive BRDF Model for Physically-based Rendering", eq. 15
fn F_Schlick(VoH: f32, F0: vec3f) -> vec3f {
    return F0 + (vec3f(1.0) - F0) * pow5(1.0 - VoH);
}

// Schlick 1994 with an explicit grazing reflectance: F = F0 + (F90 - F0)(1 - VoH)^5
fn F_Schlick_F90(VoH: f32, F0: vec3f, F90: f32) -> vec3f {
    return F0 + (vec3f(F90) - F0) * pow5(1.0 - VoH);
}

// Lambert diffuse, without the albedo.
fn Fd_Lambert() -> f32 {
    return INV_PI;
}

// Burley 2012, "Physically-Based Shading at Disney", sec. 5.3 (perceptual roughness)
fn Fd_Burley(NoV: f32, NoL: f32, LoH: f32, perceptual_roughness: f32) -> f32 {
    let f90 = 0.5 + 2.0 * perceptual_roughness * LoH * LoH;
    let light_scatter = 1.0 + (f90 - 1.0) * pow5(1.0 - NoL);
    let view_scatter = 1.0 + (f90 - 1.0) * pow5(1.0 - NoV);
    return light_scatter * view_scatter * INV_PI;
}

// Diffuse dispatcher.
fn diffuse(NoV: f32, NoL: f32, LoH: f32, perceptual_roughness: f32) -> f32 {
    if (DIFFUSE_MODEL == 1u) {
        return Fd_Burley(NoV, NoL, LoH, perceptual_roughness);
    }
    return Fd_Lambert();
}

// The "seed" model: F0 = mix(F0_dielectric, albedo, metalness) (0.04 in DESIGN.md: IOR 1.5),
// separable Smith, kD = (1 - F)(1 - metalness), specular = D F G / max(4 NoV NoL, 0.001);
// F90 = mix(F90_dielectric, 1, metalness) (KHR_materials_specular; 1 without it).
// diffuse_weight scales the diffuse lobe (1 - transmission: KHR_materials_transmission).
fn brdf_seed(base_color: vec3f, metallic: f32, perceptual_roughness: f32,
             NoV: f32, NoL: f32, NoH: f32, VoH: f32, LoH: f32,
             F0_dielectric: vec3f, F90_dielectric: f32, diffuse_weight: f32) -> vec3f {
    let a = perceptual_roughness * perceptual_roughness;
    let F0 = mix(F0_dielectric, base_color, metallic);
    let F = F_Schlick_F90(VoH, F0, mix(F90_dielectric, 1.0, metallic));
    let specular = D_GGX(NoH, a) * F * G_Smith(NoV, NoL, perceptual_roughness)
        / max(4.0 * NoV * NoL, 0.001);
    let kD = (vec3f(1.0) - F) * (1.0 - metallic) * diffuse_weight;
    return kD * base_color * diffuse(NoV, NoL, LoH, perceptual_roughness) + specular;
}

// glTF 2.0 Appendix B.3.5 with KHR_materials_specular: mix(fresnel_mix(diffuse, specular),
// conductor_fresnel, metallic), the dielectric's Fresnel F = Schlick(F0_dielectric,
// F90_dielectric) (F0 = 0.04 and F90 = 1 for the core's IOR 1.5; F0_dielectric = specular
// weight x min(F0(ior) specular colour, 1), F90 = that weight, KHR_materials_ior/_specular) over
// a diffuse base weighted by 1 - max(F). energy_compensation scales the specular lobe for a unit
// F0 (1 for single scattering); diffuse_weight scales the diffuse lobe (1 - transmission:
// KHR_materials_transmission).
fn brdf_gltf(base_color: vec3f, metallic: f32, perceptual_roughness: f32,
             NoV: f32, NoL: f32, NoH: f32, VoH: f32, LoH: f32, E_ss: f32,
             F0_dielectric: vec3f, F90_dielectric: f32, diffuse_weight: f32) -> vec3f {
    let a = perceptual_roughness * perceptual_roughness;
    let specular = V_SmithGGXCorrelated(NoV, NoL, a) * D_GGX(NoH, a);
    let diffuse_brdf = base_color * (diffuse(NoV, NoL, LoH, perceptual_roughness) * diffuse_weight);
    let F_dielectric = F_Schlick_F90(VoH, F0_dielectric, F90_dielectric);
    return fresnel_mix_metal(diffuse_brdf, specular, F_dielectric, F_Schlick(VoH, base_color),
                             metallic, energy_compensation(F0_dielectric, E_ss),
                             energy_compensation(base_color, E_ss));
}

// glTF 2.0 Appendix B.3.5 and KHR_materials_specular's fresnel_mix, given the lobes: the
// dielectric (1 - max(F_dielectric)) diffuse + F_dielectric specular mixed by metallic with the
// metal F_metal specular; ec_* are the lobes' energy compensation.
fn fresnel_mix_metal(diffuse_brdf: vec3f, specular: f32, F_dielectric: vec3f, F_metal: vec3f,
                     metallic: f32, ec_dielectric: vec3f, ec_metal: vec3f) -> vec3f {
    let dielectric = (1.0 - max3(F_dielectric)) * diffuse_brdf
        + F_dielectric * (specular * ec_dielectric);
    let metal = F_metal * (specular * ec_metal);
    return mix(dielectric, metal, metallic);
}

// Turquin 2019, "Practical multiple scattering compensation for microfacet models", eq. 14:
// scale the single-scattering lobe by 1 + F0 (1 - E_ss) / E_ss, E_ss its directional albedo.
fn energy_compensation(F0: vec3f, E_ss: f32) -> vec3f {
    if (BRDF_MODEL != 2u) {
        return vec3f(1.0);
    }
    return vec3f(1.0) + F0 * (1.0 / E_ss - 1.0);
}

// The BRDF of the selected model, without the NoL cosine.
fn brdf(base_color: vec3f, metallic: f32, perceptual_roughness: f32,
        NoV: f32, NoL: f32, NoH: f32, VoH: f32, LoH: f32, E_ss: f32,
        F0_dielectric: vec3f, F90_dielectric: f32, diffuse_weight: f32) -> vec3f {
    if (BRDF_MODEL == 0u) {
        return brdf_seed(base_color, metallic, perceptual_roughness, NoV, NoL, NoH, VoH, LoH,
                         F0_dielectric, F90_dielectric, diffuse_weight);
    }
    return brdf_gltf(base_color, metallic, perceptual_roughness, NoV, NoL, NoH, VoH, LoH, E_ss,
                     F0_dielectric, F90_dielectric, diffuse_weight);
}
