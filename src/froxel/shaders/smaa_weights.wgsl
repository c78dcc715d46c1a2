// SMAA 2nd pass (compute): blending weights of the orthogonal patterns (Jimenez et al. 2012,
// SMAA.hlsl SMAABlendingWeightCalculationPS, without diagonal and corner detection). For an
// edge on top of this pixel (and likewise on its left): the line's extent along the edge to
// both sides, each end's crossing edges (above / below the line), and the area the
// revectorised line covers in this pixel and the one across. SMAA reads that area from a
// texture made by Scripts/AreaTex.py; here the same function (areaortho) is evaluated exactly,
// and the line's ends are found by loading edge pixels one by one instead of decoding
// bilinear fetches with its search texture.

const SMAA_MAX_SEARCH: i32 = 32;  // pixels to each side (SMAA_MAX_SEARCH_STEPS 16, 2 px each)
const SMOOTH_MAX_DISTANCE: f32 = 32.0;

fn edge_at(p: vec2i) -> vec2f {
    let size = vec2i(textureDimensions(edges));
    if (any(p < vec2i(0)) || any(p >= size)) {
        return vec2f(0.0);
    }
    return textureLoad(edges, p, 0).rg;
}

// AreaTex.py `area`: the area between the line p1 -> p2 and the edge (y = 0) over the pixel
// x..x+1, as (below, above).
fn smaa_segment_area(p1: vec2f, p2: vec2f, x: f32) -> vec2f {
    let d = p2 - p1;
    let x1 = x;
    let x2 = x + 1.0;
    let y1 = p1.y + d.y * (x1 - p1.x) / d.x;
    let y2 = p1.y + d.y * (x2 - p1.x) / d.x;
    let inside = (x1 >= p1.x && x1 < p2.x) || (x2 > p1.x && x2 <= p2.x);
    if (!inside) {
        return vec2f(0.0);
    }
    let trapezoid = (y1 >= 0.0) == (y2 >= 0.0) || abs(y1) < 1e-4 || abs(y2) < 1e-4;
    if (trapezoid) {
        let a = (y1 + y2) / 2.0;
        return select(vec2f(0.0, abs(a)), vec2f(abs(a), 0.0), a < 0.0);
    }
    // The line crosses the edge inside the pixel: two triangles.
    let xc = -p1.y * d.x / d.y + p1.x;
    let f = xc - trunc(xc);
    let a1 = select(0.0, y1 * f / 2.0, xc > p1.x);
    let a2 = select(0.0, y2 * (1.0 - f) / 2.0, xc < p2.x);
    let a = select(-a2, a1, abs(a1) > abs(a2));
    return select(vec2f(abs(a2), abs(a1)), vec2f(abs(a1), abs(a2)), a < 0.0);
}

// AreaTex.py `smootharea`: short U shapes are rounded towards a square root.
fn smaa_smooth(d: f32, a: vec2f) -> vec2f {
    return mix(sqrt(a * 2.0) * 0.5, a, saturate(d / SMOOTH_MAX_DISTANCE));
}

// AreaTex.py `areaortho` at subsample offset 0: pattern bits 1 / 4 = a crossing edge below /
// above the line at its left end, 2 / 8 the same at its right end.
fn smaa_area(pattern: u32, left: f32, right: f32) -> vec2f {
    let d = left + right + 1.0;
    let o1 = 0.5;
    let o2 = -0.5;
    let m = d / 2.0;
    switch pattern {
        case 1u: {
            return select(vec2f(0.0), smaa_segment_area(vec2f(0.0, o2), vec2f(m, 0.0), left),
                          left <= right);
        }
        case 2u: {
            return select(vec2f(0.0), smaa_segment_area(vec2f(m, 0.0), vec2f(d, o2), left),
                          left >= right);
        }
        case 3u: {
            let a1 = smaa_smooth(d, smaa_segment_area(vec2f(0.0, o2), vec2f(m, 0.0), left));
            let a2 = smaa_smooth(d, smaa_segment_area(vec2f(m, 0.0), vec2f(d, o2), left));
            return a1 + a2;
        }
        case 4u: {
            return select(vec2f(0.0), smaa_segment_area(vec2f(0.0, o1), vec2f(m, 0.0), left),
                          left <= right);
        }
        case 6u, 7u, 14u: {
            return smaa_segment_area(vec2f(0.0, o1), vec2f(d, o2), left);
        }
        case 8u: {
            return select(vec2f(0.0), smaa_segment_area(vec2f(m, 0.0), vec2f(d, o1), left),
                          left >= right);
        }
        case 9u, 11u, 13u: {
            return smaa_segment_area(vec2f(0.0, o2), vec2f(d, o1), left);
        }
        case 12u: {
            let a1 = smaa_smooth(d, smaa_segment_area(vec2f(0.0, o1), vec2f(m, 0.0), left));
            let a2 = smaa_smooth(d, smaa_segment_area(vec2f(m, 0.0), vec2f(d, o1), left));
            return a1 + a2;
        }
        default: {
            return vec2f(0.0);  // 0, 5, 10, 15: no pattern, or crossings on both sides
        }
    }
}

fn smaa_pattern(left_below: bool, right_below: bool, left_above: bool, right_above: bool) -> u32 {
    return u32(left_below) | (u32(right_below) << 1u) | (u32(left_above) << 2u)
         | (u32(right_above) << 3u);
}

// The edge on top of p: a horizontal line between rows y - 1 and y.
fn top_edge_weights(p: vec2i) -> vec2f {
    // Walk left while the line goes on and no vertical edge crosses it.
    var left = 0;
    loop {
        let x = p.x - left;
        if (edge_at(vec2i(x, p.y)).x + edge_at(vec2i(x, p.y - 1)).x > 0.0
            || left >= SMAA_MAX_SEARCH || edge_at(vec2i(x - 1, p.y)).y == 0.0) {
            break;
        }
        left++;
    }
    var right = 0;
    loop {
        let x = p.x + right;
        if (edge_at(vec2i(x + 1, p.y)).x + edge_at(vec2i(x + 1, p.y - 1)).x > 0.0
            || right >= SMAA_MAX_SEARCH || edge_at(vec2i(x + 1, p.y)).y == 0.0) {
            break;
        }
        right++;
    }
    let xl = p.x - left;
    let xr = p.x + right + 1;
    let pattern = smaa_pattern(edge_at(vec2i(xl, p.y)).x > 0.0, edge_at(vec2i(xr, p.y)).x > 0.0,
                               edge_at(vec2i(xl, p.y - 1)).x > 0.0,
                               edge_at(vec2i(xr, p.y - 1)).x > 0.0);
    return smaa_area(pattern, f32(left), f32(right));
}

// The edge on the left of p: a vertical line between columns x - 1 and x ("above" the line is
// the left column, as SMAA's crossing-edge fetch weighs it).
fn left_edge_weights(p: vec2i) -> vec2f {
    var up = 0;
    loop {
        let y = p.y - up;
        if (edge_at(vec2i(p.x, y)).y + edge_at(vec2i(p.x - 1, y)).y > 0.0
            || up >= SMAA_MAX_SEARCH || edge_at(vec2i(p.x, y - 1)).x == 0.0) {
            break;
        }
        up++;
    }
    var down = 0;
    loop {
        let y = p.y + down;
        if (edge_at(vec2i(p.x, y + 1)).y + edge_at(vec2i(p.x - 1, y + 1)).y > 0.0
            || down >= SMAA_MAX_SEARCH || edge_at(vec2i(p.x, y + 1)).x == 0.0) {
            break;
        }
        down++;
    }
    let yt = p.y - up;
    let yb = p.y + down + 1;
    let pattern = smaa_pattern(edge_at(vec2i(p.x, yt)).y > 0.0, edge_at(vec2i(p.x, yb)).y > 0.0,
                               edge_at(vec2i(p.x - 1, yt)).y > 0.0,
                               edge_at(vec2i(p.x - 1, yb)).y > 0.0);
    return smaa_area(pattern, f32(up), f32(down));
}

@compute @workgroup_size(8, 8)
fn cs_smaa_weights(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2i(textureDimensions(weights));
    let p = vec2i(id.xy);
    if (any(p >= size)) {
        return;
    }
    let e = edge_at(p);
    var w = vec4f(0.0);
    if (e.y > 0.0) {
        w = vec4f(top_edge_weights(p), w.zw);
    }
    if (e.x > 0.0) {
        w = vec4f(w.xy, left_edge_weights(p));
    }
    textureStore(weights, p, w);
}
