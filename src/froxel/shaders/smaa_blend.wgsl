// SMAA 3rd pass (compute): neighbourhood blending (SMAA.hlsl SMAANeighborhoodBlendingPS). Each
// pixel mixes with the neighbours across its edges by their weights: this pixel's own top
// (r) and left (b) weights and its right and bottom neighbours' (a, g), along the dominant
// direction. SMAA mixes with bilinear fetches; here the same mix is done in linear light.

fn smaa_pixel(p: vec2i) -> vec4f {
    let size = vec2i(textureDimensions(image));
    return textureLoad(image, clamp(p, vec2i(0), size - 1), 0);
}

fn smaa_weight(p: vec2i) -> vec4f {
    let size = vec2i(textureDimensions(weights));
    if (any(p >= size)) {
        return vec4f(0.0);
    }
    return textureLoad(weights, p, 0);
}

// (1 - t) a + t b of two sRGB-encoded colours, in linear light.
fn mix_linear(a: vec3f, b: vec3f, t: f32) -> vec3f {
    return mix(srgb_to_linear(a), srgb_to_linear(b), t);
}

@compute @workgroup_size(8, 8)
fn cs_smaa_blend(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2i(textureDimensions(ldr));
    let p = vec2i(id.xy);
    if (any(p >= size)) {
        return;
    }
    let c = smaa_pixel(p);
    let own = smaa_weight(p);
    // right, bottom, left, top: the weight towards each neighbour
    let a = vec4f(smaa_weight(p + vec2i(1, 0)).a, smaa_weight(p + vec2i(0, 1)).g, own.b, own.r);
    if (dot(a, vec4f(1.0)) < 1e-5) {
        textureStore(ldr, p, c);
        return;
    }
    var linear: vec3f;
    if (max(a.x, a.z) > max(a.y, a.w)) {
        let w = a.xz / (a.x + a.z);
        linear = w.x * mix_linear(c.rgb, smaa_pixel(p + vec2i(1, 0)).rgb, a.x)
               + w.y * mix_linear(c.rgb, smaa_pixel(p - vec2i(1, 0)).rgb, a.z);
    } else {
        let w = a.yw / (a.y + a.w);
        linear = w.x * mix_linear(c.rgb, smaa_pixel(p + vec2i(0, 1)).rgb, a.y)
               + w.y * mix_linear(c.rgb, smaa_pixel(p - vec2i(0, 1)).rgb, a.w);
    }
    textureStore(ldr, p, vec4f(linear_to_srgb(saturate3(linear)), c.a));
}
