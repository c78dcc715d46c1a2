// GTAO denoise (compute): the mean of the 4x4 block around the pixel (every rotation of the
// slice pattern once), over the pixels whose position lies on this pixel's plane (edges keep
// their side); bent normals are averaged the same way.

@compute @workgroup_size(8, 8)
fn cs_gtao_denoise(@builtin(global_invocation_id) id: vec3u) {
    let sizeu = textureDimensions(ao);
    let p = vec2i(id.xy);
    if (any(id.xy >= sizeu)) {
        return;
    }
    let centre = textureLoad(noisy, p, 0);
    if (textureLoad(depth_texture, p, 0) <= 0.0) {
        textureStore(ao, p, centre);
        return;
    }
    let size = vec2f(sizeu);
    let P = gtao_view_position(p, size);
    let N = gtao_normal(p, P, size);
    var sum = vec4f(0.0);
    var weight = 0.0;
    for (var dy = -2; dy <= 1; dy++) {
        for (var dx = -2; dx <= 1; dx++) {
            let q = p + vec2i(dx, dy);
            if (any(q < vec2i(0)) || any(q >= vec2i(sizeu))
                || textureLoad(depth_texture, q, 0) <= 0.0) {
                continue;
            }
            let Q = gtao_view_position(q, size);
            // Distance from this pixel's tangent plane, relative to the pixel's depth.
            let off_plane = abs(dot(Q - P, N)) / max(length(P), 1e-6);
            let w = select(0.0, 1.0, off_plane < 0.02);
            sum += textureLoad(noisy, q, 0) * w;
            weight += w;
        }
    }
    textureStore(ao, p, select(centre, sum / weight, weight > 0.0));
}
