// Temporal antialiasing (compute; Karis 2014, "High Quality Temporal Supersampling"; Pedersen
// 2016, "Temporal Reprojection Anti-Aliasing in INSIDE"). Per pixel:
//   1. the velocity of the nearest surface of the 3x3 neighbourhood (edges keep the motion of
//      the object in front, not of the background behind it);
//   2. last frame's resolved image at the reprojected position (Catmull-Rom, 5 bilinear taps);
//   3. that history clipped towards the centre of the AABB of the current 3x3 neighbourhood in
//      YCoCg: colours the neighbourhood cannot produce (disocclusions, changed shading) go;
//   4. the history dropped where the position left the screen or the view depth there differs
//      from the one it was accumulated at (disocclusion), or the history is not valid.
//      Clipping and the depth test apply where something moves (from a hundredth of a pixel
//      per frame, fully from a quarter, now or in the history): where nothing does, the jitter alone makes edge
//      pixels flip between surface and background and their sub-pixel coverage lies outside
//      what one frame's neighbourhood shows; testing them would undo the convergence. (A
//      still view keeps changes of lighting for about max_samples frames.)
//   5. blended with weight 1/n, n = samples so far + 1 up to max_samples: a static view gets
//      the exact mean of its first max_samples jittered frames.

fn rgb_to_ycocg(c: vec3f) -> vec3f {
    return vec3f(dot(c, vec3f(0.25, 0.5, 0.25)), dot(c, vec3f(0.5, 0.0, -0.5)),
                 dot(c, vec3f(-0.25, 0.5, -0.25)));
}

fn ycocg_to_rgb(c: vec3f) -> vec3f {
    return vec3f(c.x + c.y - c.z, c.x + c.z, c.x - c.y - c.z);
}

// Clip a point towards the centre of an AABB (Pedersen 2016): the box's point on the segment
// from its centre to p, or p itself when inside.
fn clip_aabb(lo: vec3f, hi: vec3f, p: vec3f) -> vec3f {
    let center = 0.5 * (hi + lo);
    let extent = max(0.5 * (hi - lo), vec3f(1e-7));
    let v = p - center;
    let units = abs(v / extent);
    let m = max3(units);
    return select(p, center + v / m, m > 1.0);
}

// Catmull-Rom filtered history at uv with 5 bilinear taps (the corners of the 4x4 footprint,
// whose weights are small, dropped and the rest renormalised).
fn sample_history(uv: vec2f, size: vec2f) -> vec4f {
    let p = uv * size;
    let p1 = floor(p - 0.5) + 0.5;
    let f = p - p1;
    let w0 = f * (-0.5 + f * (1.0 - 0.5 * f));
    let w1 = 1.0 + f * f * (-2.5 + 1.5 * f);
    let w2 = f * (0.5 + f * (2.0 - 1.5 * f));
    let w3 = f * f * (-0.5 + 0.5 * f);
    let w12 = w1 + w2;
    let p0 = (p1 - 1.0) / size;
    let p3 = (p1 + 2.0) / size;
    let p12 = (p1 + w2 / w12) / size;
    var sum = textureSampleLevel(history, history_sampler, vec2f(p12.x, p0.y), 0.0) * w12.x * w0.y;
    sum += textureSampleLevel(history, history_sampler, vec2f(p0.x, p12.y), 0.0) * w0.x * w12.y;
    sum += textureSampleLevel(history, history_sampler, p12, 0.0) * w12.x * w12.y;
    sum += textureSampleLevel(history, history_sampler, vec2f(p3.x, p12.y), 0.0) * w3.x * w12.y;
    sum += textureSampleLevel(history, history_sampler, vec2f(p12.x, p3.y), 0.0) * w12.x * w3.y;
    let weight = w12.x * w0.y + w0.x * w12.y + w12.x * w12.y + w3.x * w12.y + w12.x * w3.y;
    return sum / weight;
}

// View-space distance of a pixel's depth (0 for the background).
fn pixel_view_depth(depth: f32, uv: vec2f) -> f32 {
    return select(view_depth(depth, uv), 0.0, depth <= 0.0);
}

@compute @workgroup_size(8, 8)
fn cs_taa(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2i(textureDimensions(resolved));
    let p = vec2i(id.xy);
    if (any(p >= size)) {
        return;
    }
    let current = textureLoad(radiance, p, 0);
    var lo = vec3f(1e30);
    var hi = vec3f(-1e30);
    var nearest = p;
    var nearest_depth = -1.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let q = clamp(p + vec2i(dx, dy), vec2i(0), size - 1);
            let c = rgb_to_ycocg(textureLoad(radiance, q, 0).rgb);
            lo = min(lo, c);
            hi = max(hi, c);
            let d = textureLoad(depth_texture, q, 0);
            if (d > nearest_depth) {  // reversed Z: larger is nearer
                nearest_depth = d;
                nearest = q;
            }
        }
    }
    let sizef = vec2f(size);
    let uv = (vec2f(p) + 0.5) / sizef;
    let depth = textureLoad(depth_texture, p, 0);
    let view_z = pixel_view_depth(depth, uv);
    let motion = textureLoad(velocity, nearest, 0).xy;
    let previous_uv = uv - motion / sizef;
    var samples = 0.0;
    var history_value = current;
    let on_screen = all(previous_uv >= vec2f(0.0)) && all(previous_uv <= vec2f(1.0));
    let moved = length(motion);
    if (params.history_valid != 0u && on_screen) {
        let texel = clamp(vec2i(previous_uv * sizef), vec2i(0), size - 1);
        let before = textureLoad(history_state, texel, 0).xyz;
        // 0 below a hundredth of a pixel (the reprojection's float noise), 1 from a quarter.
        let moving = saturate((max(moved, before.z) - 0.01) / 0.24);
        // The surface seen now was at about the same depth when the history saw this place.
        let tolerance = params.disocclusion * max(view_z, before.y);
        if (moving == 0.0 || abs(before.y - view_z) <= tolerance) {
            samples = before.x;
            let h = sample_history(previous_uv, sizef);
            let clipped = ycocg_to_rgb(clip_aabb(lo, hi, rgb_to_ycocg(h.rgb)));
            history_value = vec4f(mix(h.rgb, clipped, moving), saturate(h.a));
        }
    }
    let n = min(samples + 1.0, params.max_samples);
    let blend = 1.0 / n;
    let out = mix(history_value, current, blend);
    textureStore(resolved, p, vec4f(max(out.rgb, vec3f(0.0)), out.a));
    textureStore(state, p, vec4f(n, view_z, moved, 0.0));
}
