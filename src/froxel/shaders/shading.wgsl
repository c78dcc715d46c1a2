// Direct lighting of a surface point: the BRDF of brdf.wgsl times the light's illuminance.

struct Surface {
    P: vec3f,                  // world position
    N: vec3f,                  // world shading normal (after normal mapping, facing the viewer side)
    V: vec3f,                  // unit vector towards the eye
    base_color: vec3f,         // linear
    alpha: f32,
    metallic: f32,
    specular: f32,             // KHR_materials_specular specularFactor (dielectric F0 = f0 s)
    perceptual_roughness: f32, // as the material gives it (lights clamp it: analytic_roughness)
    occlusion: f32,
    emissive: vec3f,           // emitted radiance
    receives_shadows: bool,    // INSTANCE_RECEIVES_SHADOWS of the surface's instance
    f0: f32,                   // dielectric reflectance at normal incidence (KHR_materials_ior)
    // KHR_materials_transmission, _volume and _ior (transmission 0: an opaque surface).
    transmission: f32,
    ior: f32,
    thickness: vec3f,          // volume thickness along the object's axes, world units
    attenuation_color: vec3f,
    attenuation_distance: f32, // 0 = infinite
}

// Per-pixel terms that do not depend on the light.
struct ShadingContext {
    NoV: f32,
    roughness: f32,  // perceptual roughness of the analytic lights' lobe (analytic_roughness)
    E_ss: f32,  // directional albedo of that single-scattering GGX lobe (split-sum LUT A + B)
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

fn shading_context(s: Surface) -> ShadingContext {
    var c: ShadingContext;
    c.NoV = max(dot(s.N, s.V), 1e-4);
    c.roughness = analytic_roughness(s.perceptual_roughness);
    let dfg = dfg_lookup(c.NoV, c.roughness);
    c.E_ss = max(dfg.x + dfg.y, 1e-4);
    return c;
}

// The BRDF times the cosine, f(V, L) cos(theta_L), towards unit direction L (0 below the
// surface), with the punctual lights' roughness (c.roughness).
fn brdf_cosine(s: Surface, c: ShadingContext, L: vec3f) -> vec3f {
    let NoL = dot(s.N, L);
    if (NoL <= 0.0) {
        return vec3f(0.0);
    }
    let H = normalize(s.V + L);
    let NoH = saturate(dot(s.N, H));
    let VoH = saturate(dot(s.V, H));
    let f = brdf(s.base_color, s.metallic, s.specular, c.roughness, c.NoV, NoL, NoH, VoH, VoH,
                 c.E_ss, s.f0, 1.0 - s.transmission);
    return f * NoL;
}

// Exitant radiance from one light: f(V, L) E cos(theta_L) (rendering equation for a delta
// light), plus the light a transmissive surface lets through.
fn shade_light(s: Surface, c: ShadingContext, light: Light) -> vec3f {
    var radiance = vec3f(0.0);
    if (s.transmission > 0.0) {
        radiance = shade_light_transmitted(s, light);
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
// transmission (1 - F(VoH)) (1 - metallic) and the volume's transmittance.
fn shade_light_transmitted(s: Surface, light: Light) -> vec3f {
    let ray = volume_transmission_ray(s.N, s.V, s.thickness, s.ior);
    let ls = sample_light(light, s.P + ray);
    let NoLm = saturate(-dot(s.N, ls.L));
    if (NoLm <= 0.0 || max3(ls.illuminance) <= 0.0) {
        return vec3f(0.0);
    }
    let VoH = abs(dot(s.V, normalize(s.V + ls.L)));
    let weight = s.transmission * (1.0 - s.metallic)
        * (vec3f(1.0) - F_Schlick(VoH, vec3f(s.f0)))
        * volume_transmittance(length(ray), s.attenuation_color, s.attenuation_distance);
    let r = analytic_roughness(s.perceptual_roughness);
    let f = btdf_transmission(s.N, s.V, ls.L, r, s.ior, s.base_color);
    return weight * f * ls.illuminance * NoLm;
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

