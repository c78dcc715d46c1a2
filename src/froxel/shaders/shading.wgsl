// Direct lighting of a surface point: the BRDF of brdf.wgsl times the light's illuminance.

struct Surface {
    P: vec3f,                  // world position
    N: vec3f,                  // world shading normal (after normal mapping, facing the viewer side)
    V: vec3f,                  // unit vector towards the eye
    base_color: vec3f,         // linear
    alpha: f32,
    metallic: f32,
    specular: f32,             // KHR_materials_specular specularFactor (dielectric F0 = 0.04 s)
    perceptual_roughness: f32, // clamped to MIN_PERCEPTUAL_ROUGHNESS
    occlusion: f32,
    emissive: vec3f,           // emitted radiance
}

// Per-pixel terms that do not depend on the light.
struct ShadingContext {
    NoV: f32,
    E_ss: f32,  // directional albedo of the single-scattering GGX lobe (split-sum LUT A + B)
}

// Split-sum LUT (docs/shading.md): rg = glTF (height-correlated Smith) scale and bias,
// ba = seed (separable Smith, k = a / 2). Texel centres sit at (NoV, perceptual roughness).
fn dfg_lookup(NoV: f32, perceptual_roughness: f32) -> vec4f {
    return textureSampleLevel(dfg_lut, clamp_sampler, vec2f(NoV, perceptual_roughness), 0.0);
}

fn shading_context(s: Surface) -> ShadingContext {
    var c: ShadingContext;
    c.NoV = max(dot(s.N, s.V), 1e-4);
    let dfg = dfg_lookup(c.NoV, s.perceptual_roughness);
    c.E_ss = max(dfg.x + dfg.y, 1e-4);
    return c;
}

// The BRDF times the cosine, f(V, L) cos(theta_L), towards unit direction L (0 below the
// surface).
fn brdf_cosine(s: Surface, c: ShadingContext, L: vec3f) -> vec3f {
    let NoL = dot(s.N, L);
    if (NoL <= 0.0) {
        return vec3f(0.0);
    }
    let H = normalize(s.V + L);
    let NoH = saturate(dot(s.N, H));
    let VoH = saturate(dot(s.V, H));
    let f = brdf(s.base_color, s.metallic, s.specular, s.perceptual_roughness, c.NoV, NoL, NoH,
                 VoH, VoH, c.E_ss);
    return f * NoL;
}

// Exitant radiance from one light: f(V, L) E cos(theta_L) (rendering equation for a delta light).
fn shade_light(s: Surface, c: ShadingContext, light: Light) -> vec3f {
    let ls = sample_light(light, s.P);
    if (max3(ls.illuminance) <= 0.0) {
        return vec3f(0.0);
    }
    return brdf_cosine(s, c, ls.L) * ls.illuminance;
}

// shade_light times the light's visibility (shadows.wgsl), for light `index` of the lights.
fn shade_light_shadowed(s: Surface, c: ShadingContext, index: u32) -> vec3f {
    let radiance = shade_light(s, c, lights[index]);
    if (max3(radiance) <= 0.0) {
        return radiance;
    }
    return radiance * shadow_visibility(index, s.P, s.N);
}

