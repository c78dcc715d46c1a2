// Tone mapping operators: pre-exposed HDR radiance -> display-referred linear sRGB.
//   TONEMAP 0: none (clamp), 1: ACES fitted, 2: Khronos PBR Neutral, 3: AgX
//   AGX_LOOK (AgX only) 0: base, 1: punchy, 2: golden

override TONEMAP: u32 = 1u;
override AGX_LOOK: u32 = 0u;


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


// AgX (Sobotka 2023) as fitted by Wrensch 2023, "Minimal AgX Implementation": the inset
// matrix, a log2 encoding over [-12.47393, 4.026069] EV and a 6th-order polynomial of AgX's
// default contrast sigmoid. The result is display-encoded (2.2 gamma), like the sigmoid's.
fn agx_contrast(x: vec3f) -> vec3f {
    let x2 = x * x;
    let x4 = x2 * x2;
    return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2
         + 0.1191 * x - 0.00232;
}

fn agx_encode(color: vec3f) -> vec3f {
    let inset = mat3x3f(
        vec3f(0.842479062253094, 0.0423282422610123, 0.0423756549057051),
        vec3f(0.0784335999999992, 0.878468636469772, 0.0784336),
        vec3f(0.0792237451477643, 0.0791661274605434, 0.879142973793104));
    let min_ev = -12.47393;
    let max_ev = 4.026069;
    let v = clamp(log2(max(inset * color, vec3f(1e-10))), vec3f(min_ev), vec3f(max_ev));
    return agx_contrast((v - min_ev) / (max_ev - min_ev));
}

// AgX looks as ASC CDL on the display-encoded signal (Wrensch 2023, after Blender's AgX):
// punchy raises contrast and saturation, golden warms and desaturates.
fn agx_look(v: vec3f) -> vec3f {
    var slope = vec3f(1.0);
    var power = vec3f(1.0);
    var saturation = 1.0;
    if (AGX_LOOK == 1u) {
        power = vec3f(1.35);
        saturation = 1.4;
    } else if (AGX_LOOK == 2u) {
        slope = vec3f(1.0, 0.9, 0.5);
        power = vec3f(0.8);
        saturation = 0.8;
    }
    let luma = dot(v, vec3f(0.2126, 0.7152, 0.0722));
    let graded = pow(max(v * slope, vec3f(0.0)), power);
    return luma + saturation * (graded - luma);
}

// The outset matrix and the 2.2 display EOTF back to linear display values.
fn agx_decode(v: vec3f) -> vec3f {
    let outset = mat3x3f(
        vec3f(1.19687900512017, -0.0528968517574562, -0.0529716355144438),
        vec3f(-0.0980208811401368, 1.15190312990417, -0.0980434501171241),
        vec3f(-0.0990297440797205, -0.0989611768448433, 1.15107367264116));
    return pow(max(outset * v, vec3f(0.0)), vec3f(2.2));
}

fn tonemap_agx(color: vec3f) -> vec3f {
    return saturate3(agx_decode(agx_look(agx_encode(color))));
}


fn tonemap(color: vec3f) -> vec3f {
    if (TONEMAP == 1u) {
        return tonemap_aces_fitted(color);
    }
    if (TONEMAP == 2u) {
        return tonemap_pbr_neutral(color);
    }
    if (TONEMAP == 3u) {
        return tonemap_agx(color);
    }
    return saturate3(color);
}
