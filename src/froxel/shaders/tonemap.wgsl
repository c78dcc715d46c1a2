// Tone mapping operators: pre-exposed HDR radiance -> display-referred sRGB.
//   TONEMAP 0: none (clamp), 1: ACES fitted, 2: Khronos PBR Neutral

override TONEMAP: u32 = 1u;


// Hill 2016, "ACES fitted" (BakingLab ACES.hlsl): sRGB -> ACES AP1-ish RRT+ODT fit -> sRGB.
fn tonemap_aces_fitted(color: vec3f) -> vec3f {
    // WGSL matrices are column-major: these are the transposes of Hill's row-major tables.
    let aces_input = mat3x3f(
        vec3f(0.59719, 0.07600, 0.02840),
        vec3f(0.35458, 0.90834, 0.13383),
        vec3f(0.04823, 0.01566, 0.83777));
    let aces_output = mat3x3f(
        vec3f(1.60475, -0.10208, -0.00327),
        vec3f(-0.53108, 1.10813, -0.07276),
        vec3f(-0.07367, -0.00605, 1.07602));
    let v = aces_input * color;
    let a = v * (v + 0.0245786) - 0.000090537;
    let b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return saturate3(aces_output * (a / b));
}

// Khronos PBR Neutral tone mapper (Khronos 3D Commerce, 2024 reference implementation).
fn tonemap_pbr_neutral(color_in: vec3f) -> vec3f {
    let start_compression = 0.8 - 0.04;
    let desaturation = 0.15;
    var color = color_in;
    let x = min(color.r, min(color.g, color.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    color -= offset;
    let peak = max3(color);
    if (peak < start_compression) {
        return color;
    }
    let d = 1.0 - start_compression;
    let new_peak = 1.0 - d * d / (peak + d - start_compression);
    color *= new_peak / peak;
    let g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(color, vec3f(new_peak), g);
}


fn tonemap(color: vec3f) -> vec3f {
    if (TONEMAP == 1u) {
        return tonemap_aces_fitted(color);
    }
    if (TONEMAP == 2u) {
        return tonemap_pbr_neutral(color);
    }
    return saturate3(color);
}
