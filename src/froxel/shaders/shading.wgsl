// Direct lighting of a surface point: the BRDF of brdf.wgsl times the light's illuminance.

struct Surface {
    P: vec3f,                  // world position
    N: vec3f,                  // world shading normal (after normal mapping, facing the viewer side)
    V: vec3f,                  // unit vector towards the eye
    base_color: vec3f,         // linear
    alpha: f32,
    metallic: f32,
    perceptual_roughness: f32, // clamped to MIN_PERCEPTUAL_ROUGHNESS
    occlusion: f32,
    emissive: vec3f,           // emitted radiance
    receives_shadows: bool,    // INSTANCE_RECEIVES_SHADOWS of the surface's instance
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

// Exitant radiance from light `light_index`: f(V, L) E cos(theta_L) times the light's
// visibility (rendering equation for a delta light; shadows.wgsl).
fn shade_light(s: Surface, c: ShadingContext, light_index: u32) -> vec3f {
    let ls = sample_light(lights[light_index], s.P);
    let NoL = dot(s.N, ls.L);
    if (NoL <= 0.0 || max3(ls.illuminance) <= 0.0) {
        return vec3f(0.0);
    }
    var visibility = 1.0;
    if (s.receives_shadows) {
        visibility = shadow_visibility(light_index, s.P, s.N);
        if (visibility <= 0.0) {
            return vec3f(0.0);
        }
    }
    let H = normalize(s.V + ls.L);
    let NoH = saturate(dot(s.N, H));
    let VoH = saturate(dot(s.V, H));
    let f = brdf(s.base_color, s.metallic, s.perceptual_roughness, c.NoV, NoL, NoH, VoH, VoH,
                 c.E_ss);
    return f * ls.illuminance * (NoL * visibility);
}

// Radiance that does not come from punctual lights: emission and image-based lighting
// (ibl.wgsl). Every technique adds it once per pixel.
fn unlit_radiance(s: Surface, c: ShadingContext) -> vec3f {
    return s.emissive + ibl_radiance(s, c);
}
