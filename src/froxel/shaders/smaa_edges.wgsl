// SMAA 1st pass (compute): luma edge detection with local contrast adaptation (Jimenez et al.
// 2012, SMAA.hlsl SMAALumaEdgeDetectionPS), on the sRGB-encoded image as SMAA asks. r: an edge
// between this pixel and the one on its left, g: with the one above.

const SMAA_THRESHOLD: f32 = 0.1;
const SMAA_LOCAL_CONTRAST_ADAPTATION_FACTOR: f32 = 2.0;

fn smaa_luma(p: vec2i) -> f32 {
    let size = vec2i(textureDimensions(image));
    let c = textureLoad(image, clamp(p, vec2i(0), size - 1), 0).rgb;
    return dot(c, vec3f(0.2126, 0.7152, 0.0722));
}

@compute @workgroup_size(8, 8)
fn cs_smaa_edges(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2i(textureDimensions(edges));
    let p = vec2i(id.xy);
    if (any(p >= size)) {
        return;
    }
    let L = smaa_luma(p);
    let L_left = smaa_luma(p - vec2i(1, 0));
    let L_top = smaa_luma(p - vec2i(0, 1));
    let delta = abs(L - vec2f(L_left, L_top));
    // The image's first column and row have no neighbour to be an edge with.
    var e = step(vec2f(SMAA_THRESHOLD), delta) * vec2f(f32(p.x > 0), f32(p.y > 0));
    if (e.x + e.y == 0.0) {
        textureStore(edges, p, vec4f(0.0));
        return;
    }
    let L_right = smaa_luma(p + vec2i(1, 0));
    let L_bottom = smaa_luma(p + vec2i(0, 1));
    var max_delta = max(delta, abs(L - vec2f(L_right, L_bottom)));
    let L_left_left = smaa_luma(p - vec2i(2, 0));
    let L_top_top = smaa_luma(p - vec2i(0, 2));
    max_delta = max(max_delta, abs(vec2f(L_left, L_top) - vec2f(L_left_left, L_top_top)));
    let final_delta = max(max_delta.x, max_delta.y);
    // An edge much weaker than its neighbourhood's strongest is dropped.
    e *= step(vec2f(final_delta), SMAA_LOCAL_CONTRAST_ADAPTATION_FACTOR * delta);
    textureStore(edges, p, vec4f(e, 0.0, 0.0));
}
