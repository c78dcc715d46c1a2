// Direct lighting of a surface point: the BRDF of brdf.wgsl times the light's illuminance.

struct Surface {
    P: vec3f,                  // world position
    N: vec3f,                  // world shading normal (after normal mapping, facing the viewer side)
    V: vec3f,                  // unit vector towards the eye
    base_color: vec3f,         // linear
    alpha: f32,
    metallic: f32,
    perceptual_roughness: f32, // as the material gives it (lights clamp it: analytic_roughness)
    occlusion: f32,
    emissive: vec3f,           // emitted radiance
    receives_shadows: bool,    // INSTANCE_RECEIVES_SHADOWS of the surface's instance
    // The dielectric's Fresnel is specular x Schlick(f0, 1) (KHR_materials_ior, _specular):
    f0: vec3f,                 // min(F0(ior) specular colour, 1); 0.04 at the core's IOR 1.5
    specular: f32,             // specularFactor (1 without KHR_materials_specular)
    // KHR_materials_transmission, _volume and _ior (transmission 0: an opaque surface).
    transmission: f32,
    ior: f32,
    thickness: vec3f,          // volume thickness along the object's axes, world units
    attenuation_color: vec3f,
    attenuation_distance: f32, // 0 = infinite
    // The layered lobes (docs/shading.md, "Material extensions"); each is off at 0 and read
    // only where `lobes` has its MATERIAL_LOBE_* bit.
    lobes: u32,
    clearcoat: f32,
    clearcoat_roughness: f32,  // perceptual
    clearcoat_N: vec3f,        // the coat's normal (facing the viewer side, like N)
    sheen_color: vec3f,
    sheen_roughness: f32,
    anisotropy: f32,           // strength
    anisotropy_T: vec3f,       // the direction the lobe stretches along, perpendicular to N
    iridescence: f32,
    iridescence_ior: f32,
    iridescence_thickness: f32, // nm
    dispersion: f32,           // KHR_materials_dispersion (refraction through a volume)
}

// Per-pixel terms that do not depend on the light.
struct ShadingContext {
    NoV: f32,
    roughness: f32,  // perceptual roughness of the analytic lights' lobe (analytic_roughness)
    E_ss: f32,  // directional albedo of that single-scattering GGX lobe (split-sum LUT A + B)
    E_sheen: f32,  // directional albedo at NoV of a white sheen (sheen LUT; 0 without sheen)
}

fn has_lobe(s: Surface, lobe: u32) -> bool {
    return (s.lobes & lobe) != 0u;
}

// Split-sum LUT (docs/shading.md): rg = glTF (height-correlated Smith) scale and bias,
// ba = seed (separable Smith, k = a / 2). Texel centres sit at (NoV, perceptual roughness).
fn dfg_lookup(NoV: f32, perceptual_roughness: f32) -> vec4f {
    return textureSampleLevel(dfg_lut, clamp_sampler, vec2f(NoV, perceptual_roughness), 0.0);
}

// Punctual lights see roughness clamped to MIN_PERCEPTUAL_ROUGHNESS (a delta light on a
// perfect mirror has no finite GGX lobe in f32); image-based light uses the material's own
// roughness, so a mirror reflects the environment's sharpest mip.
fn analytic_roughness(perceptual_roughness: f32) -> f32 {
    return max(perceptual_roughness, MIN_PERCEPTUAL_ROUGHNESS);
}

// Sheen LUT (render/passes/sheen_lut.py): r = E(NoX, sheen roughness) of a white Charlie lobe,
// texel centres at (NoX, roughness) as the split-sum LUT's.
fn sheen_albedo(NoX: f32, sheen_roughness: f32) -> f32 {
    return textureSampleLevel(sheen_lut, clamp_sampler, vec2f(NoX, sheen_roughness), 0.0).r;
}

fn shading_context(s: Surface) -> ShadingContext {
    var c: ShadingContext;
    c.NoV = max(dot(s.N, s.V), 1e-4);
    c.roughness = analytic_roughness(s.perceptual_roughness);
    let dfg = dfg_lookup(c.NoV, c.roughness);
    c.E_ss = max(dfg.x + dfg.y, 1e-4);
    if (has_lobe(s, MATERIAL_LOBE_SHEEN)) {
        c.E_sheen = sheen_albedo(c.NoV, analytic_roughness(s.sheen_roughness));
    }
    return c;
}

// The layered material of a surface for punctual lights (roughnesses clamped as
// analytic_roughness clamps the base's).
fn layered_material(s: Surface, c: ShadingContext) -> LayeredMaterial {
    var m: LayeredMaterial;
    m.base_color = s.base_color;
    m.metallic = s.metallic;
    m.roughness = c.roughness;
    m.f0 = s.f0;
    m.specular = s.specular;
    m.transmission = s.transmission;
    m.sheen_color = s.sheen_color;
    m.sheen_roughness = analytic_roughness(s.sheen_roughness);
    m.clearcoat = s.clearcoat;
    m.clearcoat_roughness = analytic_roughness(s.clearcoat_roughness);
    m.anisotropy = s.anisotropy;
    m.iridescence = s.iridescence;
    m.iridescence_ior = s.iridescence_ior;
    m.iridescence_thickness = s.iridescence_thickness;
    return m;
}

// What the sheen and the clearcoat let through to the base below them, seen from V: the
// albedo scaling 1 - max(sheen colour) E_sheen(NoV) times 1 - clearcoat fresnel_coat(NcoV)
// (the view-dependent part of KHR_materials_sheen's and _clearcoat's layering; 1 without).
fn layer_transmittance(s: Surface, c: ShadingContext) -> f32 {
    var t = 1.0;
    if (has_lobe(s, MATERIAL_LOBE_SHEEN)) {
        t = 1.0 - max3(s.sheen_color) * c.E_sheen;
    }
    if (has_lobe(s, MATERIAL_LOBE_CLEARCOAT)) {
        t *= 1.0 - s.clearcoat * clearcoat_fresnel(max(dot(s.clearcoat_N, s.V), 1e-4));
    }
    return t;
}

// The dielectric's F0 after KHR_materials_specular's weight (F90 is the weight itself).
fn dielectric_f0(s: Surface) -> vec3f {
    return s.f0 * s.specular;
}

// The BRDF times the cosine, f(V, L) cos(theta_L), towards unit direction L (0 below the
// surface): reflection only (a transmissive surface's diffuse lobe is 1 - transmission of it).
fn brdf_cosine(s: Surface, c: ShadingContext, L: vec3f) -> vec3f {
    if ((s.lobes & MATERIAL_LOBES_LAYERED) != 0u) {
        var E_sheen_L = 0.0;
        if (has_lobe(s, MATERIAL_LOBE_SHEEN)) {
            E_sheen_L = sheen_albedo(saturate(dot(s.N, L)), analytic_roughness(s.sheen_roughness));
        }
        return shade_layered(layered_material(s, c), s.N, s.V, L, s.anisotropy_T, s.clearcoat_N,
                             c.E_ss, c.E_sheen, E_sheen_L);
    }
    let NoL = dot(s.N, L);
    if (NoL <= 0.0) {
        return vec3f(0.0);
    }
    let H = normalize(s.V + L);
    let NoH = saturate(dot(s.N, H));
    let VoH = saturate(dot(s.V, H));
    let f = brdf(s.base_color, s.metallic, c.roughness, c.NoV, NoL, NoH, VoH, VoH, c.E_ss,
                 dielectric_f0(s), s.specular, 1.0 - s.transmission);
    return f * NoL;
}

// Exitant radiance from one light: f(V, L) E cos(theta_L) (rendering equation for a delta
// light), plus the light a transmissive surface lets through.
fn shade_light(s: Surface, c: ShadingContext, light: Light) -> vec3f {
    var radiance = vec3f(0.0);
    if (s.transmission > 0.0) {
        radiance = shade_light_transmitted(s, c, light);
    }
    let ls = sample_light(light, s.P);
    if (max3(ls.illuminance) <= 0.0) {
        return radiance;
    }
    return radiance + brdf_cosine(s, c, ls.L) * ls.illuminance;
}

// KHR_materials_transmission for a punctual light, as the Khronos Sample Renderer mixes it into
// the diffuse lobe it replaces: the light as seen from where the refracted view ray leaves the
// volume, through btdf_transmission (with the rendering equation's cosine), weighted by
// transmission (1 - max(F(VoH))) (1 - metallic), the volume's transmittance and what a sheen
// or clearcoat over it lets through.
fn shade_light_transmitted(s: Surface, c: ShadingContext, light: Light) -> vec3f {
    let ray = volume_transmission_ray(s.N, s.V, s.thickness, s.ior);
    let ls = sample_light(light, s.P + ray);
    let NoLm = saturate(-dot(s.N, ls.L));
    if (NoLm <= 0.0 || max3(ls.illuminance) <= 0.0) {
        return vec3f(0.0);
    }
    let VoH = abs(dot(s.V, normalize(s.V + ls.L)));
    let weight = s.transmission * (1.0 - s.metallic)
        * (1.0 - max3(F_Schlick_F90(VoH, dielectric_f0(s), s.specular)))
        * volume_transmittance(length(ray), s.attenuation_color, s.attenuation_distance);
    let r = analytic_roughness(s.perceptual_roughness);
    let f = btdf_transmission(s.N, s.V, ls.L, r, s.ior, s.base_color);
    return weight * f * ls.illuminance * NoLm * layer_transmittance(s, c);
}

// shade_light times the light's visibility (shadows.wgsl), for light `index` of the lights,
// where the surface receives shadows. Every technique's light loop and the transparent
// surfaces reach the lights through it.
fn shade_light_shadowed(s: Surface, c: ShadingContext, index: u32) -> vec3f {
    let radiance = shade_light(s, c, lights[index]);
    if (!s.receives_shadows || max3(radiance) <= 0.0) {
        return radiance;
    }
    return radiance * shadow_visibility(index, s.P, s.N);
}
