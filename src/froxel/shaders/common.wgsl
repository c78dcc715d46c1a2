// Constants and small helpers shared by every shader.

const PI: f32 = 3.14159265358979;
const INV_PI: f32 = 0.318309886183791;
const TWO_PI: f32 = 6.28318530717959;

// Perceptual roughness is clamped here so the GGX lobe of a point light stays finite in f32
// (Filament's MIN_PERCEPTUAL_ROUGHNESS); reference twins apply the same clamp.
const MIN_PERCEPTUAL_ROUGHNESS: f32 = 0.045;

fn saturate(x: f32) -> f32 {
    return clamp(x, 0.0, 1.0);
}

fn saturate3(c: vec3f) -> vec3f {
    return clamp(c, vec3f(0.0), vec3f(1.0));
}

fn pow5(x: f32) -> f32 {
    let x2 = x * x;
    return x2 * x2 * x;
}

fn max3(v: vec3f) -> f32 {
    return max(v.x, max(v.y, v.z));
}

// IEC 61966-2-1 sRGB transfer functions.
fn srgb_to_linear(c: vec3f) -> vec3f {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3f(2.4));
    return select(hi, lo, c <= vec3f(0.04045));
}

fn linear_to_srgb(c: vec3f) -> vec3f {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3f(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3f(0.0031308));
}

// Three floats of a vertex stream (gpu/layouts.py VERTEX_STREAMS) as a vector.
fn vec3_of(a: array<f32, 3>) -> vec3f {
    return vec3f(a[0], a[1], a[2]);
}
