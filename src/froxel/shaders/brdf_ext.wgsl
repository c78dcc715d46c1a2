// Lobes and layering of the glTF material extensions (docs/shading.md, "Material extensions").
// One function per equation; needs common.wgsl and brdf.wgsl. Every function has a float64
// twin of the same name and argument order in tests/reference/brdf_ext.py.
//   KHR_materials_ior, _specular:  F0_from_ior, dielectric_specular_F0, fresnel_mix_specular
//                                  (F_Schlick_F90 is brdf.wgsl's)
//   KHR_materials_sheen:           D_Charlie, l_sheen, lambda_sheen, V_Charlie, brdf_sheen,
//                                  sheen_albedo_scaling, sheen_directional_albedo
//   KHR_materials_clearcoat:       clearcoat_fresnel, brdf_clearcoat, fresnel_coat
//   KHR_materials_anisotropy:      anisotropic_alphas, anisotropic_direction,
//                                  D_GGX_anisotropic, V_GGX_anisotropic,
//                                  anisotropic_bent_normal
//   KHR_materials_iridescence:     ior_to_fresnel0, fresnel0_to_ior, eval_sensitivity,
//                                  eval_iridescence
//   KHR_materials_transmission,    transmission_roughness, transmission_lod,
//   KHR_materials_volume:          volume_transmission_ray, volume_transmittance,
//                                  btdf_transmission
//   KHR_materials_dispersion:      dispersion_ior_spread
//   all of them layered:           LayeredMaterial, shade_layered

// --- KHR_materials_ior, KHR_materials_specular ---------------------------------------------

// KHR_materials_ior: normal-incidence reflectance of an interface, ((n - n_out) / (n + n_out))^2
fn F0_from_ior(ior: f32, outside_ior: f32) -> f32 {
    let r = (ior - outside_ior) / (ior + outside_ior);
    return r * r;
}

// KHR_materials_specular, "Implementation": dielectric F0 = min(F0(ior) specular_color, 1) specular
fn dielectric_specular_F0(ior: f32, specular_color: vec3f, specular: f32) -> vec3f {
    return min(vec3f(F0_from_ior(ior, 1.0)) * specular_color, vec3f(1.0)) * specular;
}

// KHR_materials_specular, fresnel_mix: the dielectric's layer (specular lobe) over its base
// (diffuse), (1 - weight max(fr)) base + weight fr layer, fr = Schlick of min(F0 colour, 1).
fn fresnel_mix_specular(VoH: f32, ior: f32, specular_color: vec3f, weight: f32,
                        base: vec3f, layer: vec3f) -> vec3f {
    let f0 = min(vec3f(F0_from_ior(ior, 1.0)) * specular_color, vec3f(1.0));
    let fr = f0 + (vec3f(1.0) - f0) * pow5(1.0 - abs(VoH));
    return (1.0 - weight * max3(fr)) * base + weight * fr * layer;
}

// --- KHR_materials_sheen ---------------------------------------------------------------------

// Estevez & Kulla 2017, "Production Friendly Microfacet Sheen BRDF", eq. 2 (Charlie):
// D = (2 + 1/a) sin(theta_h)^(1/a) / (2 pi), a = sheen_roughness^2.
fn D_Charlie(NoH: f32, sheen_roughness: f32) -> f32 {
    let inv_alpha = 1.0 / (sheen_roughness * sheen_roughness);
    let sin2h = max((1.0 - NoH) * (1.0 + NoH), 0.0);
    return (2.0 + inv_alpha) * pow(sin2h, 0.5 * inv_alpha) / TWO_PI;
}

// Estevez & Kulla 2017, sec. 3 fitted exponent of Lambda, interpolated between alpha 0 and 1
// (the KHR_materials_sheen listing).
fn l_sheen(x: f32, alpha_g: f32) -> f32 {
    let t = (1.0 - alpha_g) * (1.0 - alpha_g);
    let a = mix(21.5473, 25.3245, t);
    let b = mix(3.82987, 3.32435, t);
    let c = mix(0.19823, 0.16801, t);
    let d = mix(-1.97760, -1.27393, t);
    let e = mix(-4.32054, -4.85967, t);
    return a / (1.0 + b * pow(x, c)) + d * x + e;
}

// Estevez & Kulla 2017, eq. 3-4: Lambda(cos) = exp(l(cos)) below 0.5, mirrored above.
fn lambda_sheen(cos_theta: f32, alpha_g: f32) -> f32 {
    if (abs(cos_theta) < 0.5) {
        return exp(l_sheen(cos_theta, alpha_g));
    }
    return exp(2.0 * l_sheen(0.5, alpha_g) - l_sheen(1.0 - cos_theta, alpha_g));
}

// KHR_materials_sheen: V = 1 / ((1 + Lambda(NoV) + Lambda(NoL)) 4 NoV NoL), alpha_g = r^2
fn V_Charlie(NoV: f32, NoL: f32, sheen_roughness: f32) -> f32 {
    let alpha_g = sheen_roughness * sheen_roughness;
    let G = 1.0 / (1.0 + lambda_sheen(NoV, alpha_g) + lambda_sheen(NoL, alpha_g));
    return G / (4.0 * NoV * NoL);
}

// KHR_materials_sheen: sheen_brdf = sheen_color D V
fn brdf_sheen(sheen_color: vec3f, sheen_roughness: f32, NoV: f32, NoL: f32, NoH: f32) -> vec3f {
    return sheen_color * D_Charlie(NoH, sheen_roughness) * V_Charlie(NoV, NoL, sheen_roughness);
}

// KHR_materials_sheen, "Albedo-scaling technique": the base is scaled by
// min(1 - max(sheen_color) E(NoV), 1 - max(sheen_color) E(NoL)), E the sheen's albedo.
fn sheen_albedo_scaling(sheen_color: vec3f, E_V: f32, E_L: f32) -> f32 {
    let c = max3(sheen_color);
    return min(1.0 - c * E_V, 1.0 - c * E_L);
}

// Directional albedo E(NoV) of a white sheen lobe, int D V NoL dL over the hemisphere, by the
// midpoint rule on an n x n grid of (cos theta_L, phi) (what a sheen LUT texel holds).
fn sheen_directional_albedo(NoV: f32, sheen_roughness: f32, n: u32) -> f32 {
    let V = vec3f(sqrt(max(1.0 - NoV * NoV, 0.0)), 0.0, NoV);
    var sum = 0.0;
    for (var i = 0u; i < n; i++) {
        let NoL = (f32(i) + 0.5) / f32(n);
        let s = sqrt(1.0 - NoL * NoL);
        for (var j = 0u; j < n; j++) {
            let phi = TWO_PI * (f32(j) + 0.5) / f32(n);
            let L = vec3f(s * cos(phi), s * sin(phi), NoL);
            let NoH = normalize(V + L).z;
            sum += D_Charlie(NoH, sheen_roughness) * V_Charlie(NoV, NoL, sheen_roughness) * NoL;
        }
    }
    return sum * TWO_PI / f32(n * n);
}

// --- KHR_materials_clearcoat -----------------------------------------------------------------

// KHR_materials_clearcoat, fresnel_coat: fr = F0 + (1 - F0)(1 - |NoV|)^5, F0 = 0.04 (IOR 1.5),
// with the clearcoat normal's NoV.
fn clearcoat_fresnel(NoV: f32) -> f32 {
    let f0 = F0_from_ior(1.5, 1.0);
    return f0 + (1.0 - f0) * pow5(1.0 - abs(NoV));
}

// KHR_materials_clearcoat: the coat's specular_brdf, GGX D V without Fresnel, a = roughness^2
fn brdf_clearcoat(NoV: f32, NoL: f32, NoH: f32, clearcoat_roughness: f32) -> f32 {
    let a = clearcoat_roughness * clearcoat_roughness;
    return D_GGX(NoH, a) * V_SmithGGXCorrelated(NoV, NoL, a);
}

// KHR_materials_clearcoat, fresnel_coat: mix(base, layer, clearcoat fr)
fn fresnel_coat(NoV: f32, clearcoat: f32, base: vec3f, layer: f32) -> vec3f {
    return mix(base, vec3f(layer), clearcoat * clearcoat_fresnel(NoV));
}

// --- KHR_materials_anisotropy ----------------------------------------------------------------

// KHR_materials_anisotropy: alpha_t = mix(a, 1, strength^2) along the direction, alpha_b = a
fn anisotropic_alphas(a: f32, strength: f32) -> vec2f {
    return vec2f(mix(a, 1.0, strength * strength), a);
}

// KHR_materials_anisotropy: the direction in tangent space, the texel's rg in [-1, 1] turned
// counter-clockwise by rotation (texel (1, 0.5) is the tangent), then to world space.
fn anisotropic_direction(T: vec3f, B: vec3f, rotation: f32, texel_rg: vec2f) -> vec3f {
    let d = texel_rg * 2.0 - vec2f(1.0);
    let c = cos(rotation);
    let s = sin(rotation);
    let r = vec2f(c * d.x - s * d.y, s * d.x + c * d.y);
    return normalize(T * r.x + B * r.y);
}

// Burley 2012 / KHR_materials_anisotropy: anisotropic GGX, with w2 = a2 / |(ab ToH, at BoH, a2 NoH)|^2,
// D = a2 w2^2 / pi (a2 = at ab); the same as 1 / (pi at ab (ToH^2/at^2 + BoH^2/ab^2 + NoH^2)^2).
fn D_GGX_anisotropic(NoH: f32, ToH: f32, BoH: f32, at: f32, ab: f32) -> f32 {
    let a2 = at * ab;
    let f = vec3f(ab * ToH, at * BoH, a2 * NoH);
    let w2 = a2 / dot(f, f);
    return a2 * w2 * w2 * INV_PI;
}

// Heitz 2014, eq. 99 with the anisotropic Lambda (Kulla & Conty 2017): height-correlated
// V = 0.5 / (NoL |(at ToV, ab BoV, NoV)| + NoV |(at ToL, ab BoL, NoL)|)
fn V_GGX_anisotropic(NoV: f32, NoL: f32, ToV: f32, BoV: f32, ToL: f32, BoL: f32,
                     at: f32, ab: f32) -> f32 {
    let GGXV = NoL * length(vec3f(at * ToV, ab * BoV, NoV));
    let GGXL = NoV * length(vec3f(at * ToL, ab * BoL, NoL));
    return 0.5 / (GGXV + GGXL);
}

// --- KHR_materials_iridescence -----------------------------------------------------------------

// KHR_materials_iridescence: F0 of an interface from transmitted to incident IOR, per channel
fn ior_to_fresnel0(transmitted_ior: vec3f, incident_ior: f32) -> vec3f {
    let r = (transmitted_ior - vec3f(incident_ior)) / (transmitted_ior + vec3f(incident_ior));
    return r * r;
}

// KHR_materials_iridescence: the IOR whose F0 (against air) is fresnel0
fn fresnel0_to_ior(fresnel0: vec3f) -> vec3f {
    let s = sqrt(fresnel0);
    return (vec3f(1.0) + s) / (vec3f(1.0) - s);
}

// Belcour & Barla 2017, "A Practical Extension to Microfacet Theory for the Modeling of Varying
// Iridescence", eq. 11 / supplemental: Fourier transform of the CIE XYZ sensitivity (Gaussian
// fit) at optical path difference OPD (nm), to linear Rec.709.
fn eval_sensitivity(OPD: f32, shift: vec3f) -> vec3f {
    let phase = TWO_PI * OPD * 1.0e-9;
    let val = vec3f(5.4856e-13, 4.4201e-13, 5.2481e-13);
    let pos = vec3f(1.6810e+06, 1.7953e+06, 2.2084e+06);
    let var_ = vec3f(4.3278e+09, 9.3046e+09, 6.6121e+09);
    var xyz = val * sqrt(TWO_PI * var_) * cos(pos * phase + shift) * exp(-(phase * phase) * var_);
    xyz.x += 9.7470e-14 * sqrt(TWO_PI * 4.5282e+09) * cos(2.2399e+06 * phase + shift.x)
        * exp(-4.5282e+09 * phase * phase);
    xyz /= 1.0685e-7;
    let XYZ_TO_REC709 = mat3x3f(
        vec3f(3.2404542, -0.9692660, 0.0556434),
        vec3f(-1.5371385, 1.8760108, -0.2040259),
        vec3f(-0.4985314, 0.0415560, 1.0572252),
    );
    return XYZ_TO_REC709 * xyz;
}

// Belcour & Barla 2017, sec. 4 as KHR_materials_iridescence specifies it: the Fresnel of a thin
// film (IOR eta2, thickness in nm) over a base of reflectance base_F0, seen at cos_theta1 from a
// medium of outside_ior; Airy summation to second order with the spectral integral analytic.
fn eval_iridescence(outside_ior: f32, eta2: f32, cos_theta1: f32, thickness: f32,
                    base_F0: vec3f) -> vec3f {
    // The film vanishes smoothly as its thickness goes to 0.
    let film_ior = mix(outside_ior, eta2, smoothstep(0.0, 0.03, thickness));
    let ratio = outside_ior / film_ior;
    let sin2_theta2 = ratio * ratio * (1.0 - cos_theta1 * cos_theta1);
    let cos2_theta2 = 1.0 - sin2_theta2;
    if (cos2_theta2 < 0.0) {
        return vec3f(1.0);  // total internal reflection
    }
    let cos_theta2 = sqrt(cos2_theta2);
    // First interface (outside -> film).
    let R0 = F0_from_ior(film_ior, outside_ior);
    let R12 = R0 + (1.0 - R0) * pow5(1.0 - cos_theta1);
    let T121 = 1.0 - R12;
    let phi12 = select(0.0, PI, film_ior < outside_ior);
    let phi21 = PI - phi12;
    // Second interface (film -> base).
    let base_ior = fresnel0_to_ior(clamp(base_F0, vec3f(0.0), vec3f(0.9999)));
    let R1 = ior_to_fresnel0(base_ior, film_ior);
    let R23 = R1 + (vec3f(1.0) - R1) * pow5(1.0 - cos_theta2);
    let phi23 = select(vec3f(0.0), vec3f(PI), base_ior < vec3f(film_ior));
    // Phase shift and compound terms.
    let OPD = 2.0 * film_ior * thickness * cos_theta2;
    let phi = vec3f(phi21) + phi23;
    let R123 = clamp(R12 * R23, vec3f(1e-5), vec3f(0.9999));
    let r123 = sqrt(R123);
    let Rs = T121 * T121 * R23 / (vec3f(1.0) - R123);
    var I = R12 + Rs;
    var Cm = Rs - vec3f(T121);
    for (var m = 1; m <= 2; m++) {
        Cm *= r123;
        I += Cm * 2.0 * eval_sensitivity(f32(m) * OPD, f32(m) * phi);
    }
    return max(I, vec3f(0.0));  // out-of-gamut colours are clamped to 0
}

// --- the layered material ----------------------------------------------------------------------

// The parameters of one shaded point after textures. A lobe is off at its neutral value:
// sheen_color 0, clearcoat 0, anisotropy 0, iridescence 0; f0 0.04 with specular 1 is the core
// glTF dielectric (IOR 1.5).
struct LayeredMaterial {
    base_color: vec3f,
    metallic: f32,
    roughness: f32,             // perceptual, clamped to MIN_PERCEPTUAL_ROUGHNESS
    f0: vec3f,                  // min(F0_from_ior(ior) specular_color, 1)
    specular: f32,              // KHR_materials_specular weight: F = specular Schlick(f0, 1)
    transmission: f32,          // the diffuse lobe is 1 - transmission of the base's
    sheen_color: vec3f,
    sheen_roughness: f32,       // clamped to MIN_PERCEPTUAL_ROUGHNESS
    clearcoat: f32,
    clearcoat_roughness: f32,   // perceptual, clamped to MIN_PERCEPTUAL_ROUGHNESS
    anisotropy: f32,            // strength; the direction is the T given to shade_layered
    iridescence: f32,
    iridescence_ior: f32,
    iridescence_thickness: f32, // nm
}

// The glTF material extensions layered as they specify (docs/shading.md, [layered]): f(V, L) NoL
// per unit illuminance. T is the anisotropy direction (perpendicular to N), Nc the clearcoat
// normal; E_ss the base GGX lobe's directional albedo (energy compensation of gltf-ms), E_sheen_V
// and E_sheen_L the sheen LUT at NoV and NoL.
fn shade_layered(m: LayeredMaterial, N: vec3f, V: vec3f, L: vec3f, T: vec3f, Nc: vec3f,
                 E_ss: f32, E_sheen_V: f32, E_sheen_L: f32) -> vec3f {
    let H = normalize(V + L);
    let NoV = clamp(dot(N, V), 1e-4, 1.0);
    let NoL = saturate(dot(N, L));
    let safe_NoL = max(NoL, 1e-6);
    let NoH = saturate(dot(N, H));
    let VoH = saturate(dot(V, H));
    let a = m.roughness * m.roughness;
    var lobe: f32;
    if (m.anisotropy > 0.0) {
        let B = cross(N, T);
        let alphas = anisotropic_alphas(a, m.anisotropy);
        lobe = D_GGX_anisotropic(NoH, dot(T, H), dot(B, H), alphas.x, alphas.y)
            * V_GGX_anisotropic(NoV, safe_NoL, dot(T, V), dot(B, V), dot(T, L), dot(B, L),
                                alphas.x, alphas.y);
    } else {
        lobe = D_GGX(NoH, a) * V_SmithGGXCorrelated(NoV, safe_NoL, a);
    }
    let F0_d = m.f0 * m.specular;
    var F_d = F_Schlick_F90(VoH, F0_d, m.specular);
    var F_m = F_Schlick(VoH, m.base_color);
    if (m.iridescence > 0.0) {
        let I_d = eval_iridescence(1.0, m.iridescence_ior, VoH, m.iridescence_thickness, m.f0);
        let I_m = eval_iridescence(1.0, m.iridescence_ior, VoH, m.iridescence_thickness,
                                   m.base_color);
        F_d = mix(F_d, m.specular * I_d, m.iridescence);
        F_m = mix(F_m, I_m, m.iridescence);
    }
    let diffuse_brdf = m.base_color
        * (diffuse(NoV, safe_NoL, VoH, m.roughness) * (1.0 - m.transmission));
    var f = fresnel_mix_metal(diffuse_brdf, lobe, F_d, F_m, m.metallic,
                              energy_compensation(F0_d, E_ss),
                              energy_compensation(m.base_color, E_ss));
    if (max3(m.sheen_color) > 0.0) {
        f = brdf_sheen(m.sheen_color, m.sheen_roughness, NoV, safe_NoL, NoH)
            + f * sheen_albedo_scaling(m.sheen_color, E_sheen_V, E_sheen_L);
    }
    var radiance = f * NoL;
    if (m.clearcoat > 0.0) {
        let NcoV = clamp(dot(Nc, V), 1e-4, 1.0);
        let NcoL = saturate(dot(Nc, L));
        let NcoH = saturate(dot(Nc, H));
        let coat = brdf_clearcoat(NcoV, max(NcoL, 1e-6), NcoH, m.clearcoat_roughness) * NcoL;
        radiance = fresnel_coat(NcoV, m.clearcoat, radiance, coat);
    }
    return radiance;
}

// Khronos Sample Renderer, getIBLRadianceAnisotropy (after McAuley 2015 and Filament): image-
// based light for an anisotropic lobe looks up the prefiltered environment about a normal bent
// away from N, towards the plane of the stretched direction: mix(N_a, N, (1 - strength (1 - r))^4)
// with N_a = cross(cross(B, V), B), B = cross(N, T) the direction across the stretch.
fn anisotropic_bent_normal(N: vec3f, V: vec3f, T: vec3f, anisotropy: f32,
                           perceptual_roughness: f32) -> vec3f {
    let B = cross(N, T);
    let anisotropic_normal = cross(cross(B, V), B);
    let bend = 1.0 - anisotropy * (1.0 - perceptual_roughness);
    let bend2 = bend * bend;
    return normalize(mix(anisotropic_normal, N, bend2 * bend2));
}

// --- KHR_materials_transmission, KHR_materials_volume ----------------------------------------
// As the Khronos glTF Sample Renderer computes them (source/Renderer/shaders/ibl.glsl,
// punctual.glsl); docs/transparency.md, "Transmission".

// Khronos Sample Renderer, applyIorToRoughness: microfacet refraction blurs nothing at IOR 1
// and by the full roughness from IOR 1.5 up.
fn transmission_roughness(roughness: f32, ior: f32) -> f32 {
    return roughness * saturate(ior * 2.0 - 2.0);
}

// Khronos Sample Renderer, getTransmissionSample: the mip of the opaque frame a refracted ray
// samples. The renderer samples its 1024-texel-wide buffer at LOD 10 r_t (r_t the IOR-scaled
// roughness), a blur 1024^r_t texels wide; froxel blurs the same fraction of a frame `width`
// pixels wide, 1 + (width - 1)(1024^r_t - 1) / 1023 of its texels (the renderer's LOD at width
// 1024, one texel at r_t = 0, the whole frame at 1). Roughness is the material's own (only
// punctual lights clamp it), so smooth glass is sharp.
fn transmission_lod(perceptual_roughness: f32, ior: f32, width: f32) -> f32 {
    let spread = (exp2(10.0 * transmission_roughness(perceptual_roughness, ior)) - 1.0) / 1023.0;
    return log2(1.0 + (width - 1.0) * spread);
}

// Khronos Sample Renderer, getVolumeTransmissionRay: the view ray refracted into the surface
// (Snell, 1 / ior) and carried through the volume's thickness, given along the object's axes in
// world units (thickness x the transform's column lengths). An IOR below 1 (KHR_materials_ior
// allows 0) passes straight.
fn volume_transmission_ray(N: vec3f, V: vec3f, thickness: vec3f, ior: f32) -> vec3f {
    var d = -V;
    if (ior >= 1.0) {
        d = refract(-V, N, 1.0 / ior);
    }
    return normalize(d) * thickness;
}

// KHR_materials_volume, "Attenuation" (Beer-Lambert): transmittance after `distance` is
// attenuation_color^(distance / attenuation_distance); attenuation_distance 0 is infinite.
fn volume_transmittance(distance: f32, attenuation_color: vec3f,
                        attenuation_distance: f32) -> vec3f {
    if (attenuation_distance <= 0.0) {
        return vec3f(1.0);
    }
    return pow(attenuation_color, vec3f(distance / attenuation_distance));
}

// KHR_materials_dispersion as the Khronos Sample Renderer approximates it: red and blue refract
// with IORs this far below and above the material's (green keeps it); 0 without dispersion.
fn dispersion_ior_spread(ior: f32, dispersion: f32) -> f32 {
    return (ior - 1.0) * 0.025 * dispersion;
}

// Khronos Sample Renderer, getPunctualRadianceTransmission: the BTDF of a punctual light at L,
// a GGX lobe around L mirrored through the surface with the IOR-scaled alpha (floored at the
// reflection lobe's minimum so it stays finite), times the base colour:
// f_t = base_color D(N.H) V(N.Lm, N.V), Lm = reflect(L, N), H = normalize(Lm + V).
fn btdf_transmission(N: vec3f, V: vec3f, L: vec3f, perceptual_roughness: f32, ior: f32,
                     base_color: vec3f) -> vec3f {
    let a_min = MIN_PERCEPTUAL_ROUGHNESS * MIN_PERCEPTUAL_ROUGHNESS;
    let a = max(transmission_roughness(perceptual_roughness * perceptual_roughness, ior), a_min);
    let Lm = reflect(L, N);
    let H = normalize(Lm + V);
    let NoH = saturate(dot(N, H));
    let NoLm = saturate(dot(N, Lm));
    let NoV = saturate(dot(N, V));
    return base_color * (D_GGX(NoH, a) * V_SmithGGXCorrelated(max(NoLm, 1e-4), max(NoV, 1e-4), a));
}
