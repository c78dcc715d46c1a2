// Low-discrepancy sequences and microfacet importance sampling for precomputation.

// Hammersley point i of n (Van der Corput radical inverse in base 2).
fn hammersley(i: u32, n: u32) -> vec2f {
    return vec2f(f32(i) / f32(n), f32(reverseBits(i)) * 2.3283064365386963e-10);
}

// Walter et al. 2007, eq. 35-36: a GGX-distributed half vector around +Z (pdf D(H) NoH).
fn importance_sample_ggx(xi: vec2f, a: f32) -> vec3f {
    let phi = TWO_PI * xi.x;
    let cos_theta = sqrt((1.0 - xi.y) / (1.0 + (a * a - 1.0) * xi.y));
    let sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    return vec3f(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
}
