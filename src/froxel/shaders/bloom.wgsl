// Energy-conserving bloom (render/passes/bloom.py; Jimenez 2014, "Next Generation Post
// Processing in Call of Duty: Advanced Warfare", slides 146-161). Every filter's weights sum to
// 1, so each mip keeps the mean of the image, and so does the final mix.

// Bilinear sample of t at texel coordinates p (texel centres at + 0.5).
fn bloom_tap(t: texture_2d<f32>, s: sampler, p: vec2f, size: vec2f) -> vec4f {
    return textureSampleLevel(t, s, p / size, 0.0);
}

// The 13-tap downsample around point p of the source (in its texels): a box of 4 bilinear taps
// at +-1 (weight 0.5) and four overlapping boxes at +-2 (0.125 each), so every source texel of
// the 6x6 footprint is weighted smoothly and the sum of weights is 1.
fn downsample13(t: texture_2d<f32>, s: sampler, p: vec2f, size: vec2f) -> vec4f {
    let a = bloom_tap(t, s, p + vec2f(-2.0, -2.0), size);
    let b = bloom_tap(t, s, p + vec2f(0.0, -2.0), size);
    let c = bloom_tap(t, s, p + vec2f(2.0, -2.0), size);
    let d = bloom_tap(t, s, p + vec2f(-1.0, -1.0), size);
    let e = bloom_tap(t, s, p + vec2f(1.0, -1.0), size);
    let f = bloom_tap(t, s, p + vec2f(-2.0, 0.0), size);
    let g = bloom_tap(t, s, p, size);
    let h = bloom_tap(t, s, p + vec2f(2.0, 0.0), size);
    let i = bloom_tap(t, s, p + vec2f(-1.0, 1.0), size);
    let j = bloom_tap(t, s, p + vec2f(1.0, 1.0), size);
    let k = bloom_tap(t, s, p + vec2f(-2.0, 2.0), size);
    let l = bloom_tap(t, s, p + vec2f(0.0, 2.0), size);
    let m = bloom_tap(t, s, p + vec2f(2.0, 2.0), size);
    return (d + e + i + j) * 0.125 + (a + c + k + m) * 0.03125 + (b + f + h + l) * 0.0625
         + g * 0.125;
}

// 3x3 tent (weights 1 2 1 / 2 4 2 / 1 2 1, over 16) of t, one texel of it apart, at uv.
fn tent(t: texture_2d<f32>, s: sampler, uv: vec2f) -> vec3f {
    let d = 1.0 / vec2f(textureDimensions(t));
    var sum = textureSampleLevel(t, s, uv, 0.0).rgb * 4.0;
    sum += (textureSampleLevel(t, s, uv + vec2f(d.x, 0.0), 0.0).rgb
          + textureSampleLevel(t, s, uv - vec2f(d.x, 0.0), 0.0).rgb
          + textureSampleLevel(t, s, uv + vec2f(0.0, d.y), 0.0).rgb
          + textureSampleLevel(t, s, uv - vec2f(0.0, d.y), 0.0).rgb) * 2.0;
    sum += textureSampleLevel(t, s, uv + d, 0.0).rgb
         + textureSampleLevel(t, s, uv - d, 0.0).rgb
         + textureSampleLevel(t, s, uv + vec2f(d.x, -d.y), 0.0).rgb
         + textureSampleLevel(t, s, uv + vec2f(-d.x, d.y), 0.0).rgb;
    return sum / 16.0;
}
