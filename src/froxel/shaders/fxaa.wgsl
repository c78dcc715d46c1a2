// FXAA (compute): Lottes 2011, "FXAA 3.11", quality preset 12, in the structure of Rodriguez
// 2016, "Implementing FXAA". On the sRGB-encoded display image (luma is perceptual there):
//   1. skip pixels whose 3x3 cross has less luma contrast than the thresholds;
//   2. the edge's orientation from the 3x3 second differences, and its side (the steeper of
//      the two neighbours across it);
//   3. walk along the edge both ways, half a pixel towards that side, until the luma leaves
//      the edge's average (steps grow along QUALITY);
//   4. move the lookup across the edge by how near this pixel is to the nearer end (a
//      triangle's area), or by the sub-pixel blend of single-pixel features, whichever is more.
//      FXAA's bilinear fetch there mixes the encoded colours; this mixes the pixel and its
//      neighbour across the edge in linear light (coverage adds up in light, not in sRGB).

const EDGE_THRESHOLD_MIN: f32 = 0.0312;
const EDGE_THRESHOLD_MAX: f32 = 0.125;
const SUBPIXEL_QUALITY: f32 = 0.75;
const ITERATIONS: u32 = 12u;

fn fxaa_step(i: u32) -> f32 {
    let steps = array<f32, 12>(1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);
    return steps[i];
}

fn fxaa_luma(c: vec3f) -> f32 {
    return dot(c, vec3f(0.299, 0.587, 0.114));
}

fn sample_luma(uv: vec2f) -> f32 {
    return fxaa_luma(textureSampleLevel(image, image_sampler, uv, 0.0).rgb);
}

fn load_luma(p: vec2i, size: vec2i) -> f32 {
    return fxaa_luma(textureLoad(image, clamp(p, vec2i(0), size - 1), 0).rgb);
}

fn fxaa(p: vec2i, size: vec2i) -> vec4f {
    let inv = 1.0 / vec2f(size);
    let uv = (vec2f(p) + 0.5) * inv;
    let centre = textureLoad(image, p, 0);
    let luma_c = fxaa_luma(centre.rgb);
    let luma_d = load_luma(p + vec2i(0, 1), size);
    let luma_u = load_luma(p + vec2i(0, -1), size);
    let luma_l = load_luma(p + vec2i(-1, 0), size);
    let luma_r = load_luma(p + vec2i(1, 0), size);
    let luma_min = min(luma_c, min(min(luma_d, luma_u), min(luma_l, luma_r)));
    let luma_max = max(luma_c, max(max(luma_d, luma_u), max(luma_l, luma_r)));
    let range = luma_max - luma_min;
    if (range < max(EDGE_THRESHOLD_MIN, luma_max * EDGE_THRESHOLD_MAX)) {
        return centre;
    }
    let luma_dl = load_luma(p + vec2i(-1, 1), size);
    let luma_ur = load_luma(p + vec2i(1, -1), size);
    let luma_ul = load_luma(p + vec2i(-1, -1), size);
    let luma_dr = load_luma(p + vec2i(1, 1), size);
    let down_up = luma_d + luma_u;
    let left_right = luma_l + luma_r;
    let left_corners = luma_dl + luma_ul;
    let down_corners = luma_dl + luma_dr;
    let right_corners = luma_dr + luma_ur;
    let up_corners = luma_ur + luma_ul;
    let edge_h = abs(-2.0 * luma_l + left_corners) + 2.0 * abs(-2.0 * luma_c + down_up)
               + abs(-2.0 * luma_r + right_corners);
    let edge_v = abs(-2.0 * luma_u + up_corners) + 2.0 * abs(-2.0 * luma_c + left_right)
               + abs(-2.0 * luma_d + down_corners);
    let horizontal = edge_h >= edge_v;
    // The two neighbours across the edge: below/above (horizontal edge) or left/right.
    let luma_1 = select(luma_l, luma_d, horizontal);
    let luma_2 = select(luma_r, luma_u, horizontal);
    let gradient_1 = luma_1 - luma_c;
    let gradient_2 = luma_2 - luma_c;
    let steepest_1 = abs(gradient_1) >= abs(gradient_2);
    let gradient_scaled = 0.25 * max(abs(gradient_1), abs(gradient_2));
    // A step across the edge towards its steeper side: luma_2 lies at +x (right) or -y (up,
    // texture rows grow downwards), luma_1 opposite.
    var step_length = select(inv.x, -inv.y, horizontal);
    var luma_local = 0.5 * (luma_2 + luma_c);
    if (steepest_1) {
        step_length = -step_length;
        luma_local = 0.5 * (luma_1 + luma_c);
    }
    var current = uv;
    if (horizontal) {
        current.y += step_length * 0.5;
    } else {
        current.x += step_length * 0.5;
    }
    let offset = select(vec2f(0.0, inv.y), vec2f(inv.x, 0.0), horizontal);
    var uv1 = current - offset;
    var uv2 = current + offset;
    var end_1 = sample_luma(uv1) - luma_local;
    var end_2 = sample_luma(uv2) - luma_local;
    var reached_1 = abs(end_1) >= gradient_scaled;
    var reached_2 = abs(end_2) >= gradient_scaled;
    if (!reached_1) {
        uv1 -= offset;
    }
    if (!reached_2) {
        uv2 += offset;
    }
    for (var i = 2u; i < ITERATIONS && !(reached_1 && reached_2); i++) {
        if (!reached_1) {
            end_1 = sample_luma(uv1) - luma_local;
            reached_1 = abs(end_1) >= gradient_scaled;
        }
        if (!reached_2) {
            end_2 = sample_luma(uv2) - luma_local;
            reached_2 = abs(end_2) >= gradient_scaled;
        }
        if (!reached_1) {
            uv1 -= offset * fxaa_step(i);
        }
        if (!reached_2) {
            uv2 += offset * fxaa_step(i);
        }
    }
    let distance_1 = select(uv.y - uv1.y, uv.x - uv1.x, horizontal);
    let distance_2 = select(uv2.y - uv.y, uv2.x - uv.x, horizontal);
    let direction_1 = distance_1 < distance_2;
    let distance = min(distance_1, distance_2);
    let thickness = distance_1 + distance_2;
    let pixel_offset = -distance / thickness + 0.5;
    // Only move if the end that is nearer lies on the other side of the local average.
    let centre_smaller = luma_c < luma_local;
    let correct = (select(end_2, end_1, direction_1) < 0.0) != centre_smaller;
    var final_offset = select(0.0, pixel_offset, correct);
    let luma_average = (2.0 * (down_up + left_right) + left_corners + right_corners) / 12.0;
    let sub_1 = saturate(abs(luma_average - luma_c) / range);
    let sub_2 = (-2.0 * sub_1 + 3.0) * sub_1 * sub_1;
    final_offset = max(final_offset, sub_2 * sub_2 * SUBPIXEL_QUALITY);
    let step = select(vec2i(i32(sign(step_length)), 0), vec2i(0, i32(sign(step_length))),
                      horizontal);
    let across = textureLoad(image, clamp(p + step, vec2i(0), size - 1), 0).rgb;
    let mixed = mix(srgb_to_linear(centre.rgb), srgb_to_linear(across), final_offset);
    return vec4f(linear_to_srgb(mixed), centre.a);
}

@compute @workgroup_size(8, 8)
fn cs_fxaa(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2i(textureDimensions(ldr));
    let p = vec2i(id.xy);
    if (any(p >= size)) {
        return;
    }
    textureStore(ldr, p, fxaa(p, size));
}
