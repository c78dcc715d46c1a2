// One a-trous iteration of the denoiser (denoise.wgsl).

@compute @workgroup_size(8, 8)
fn cs_atrous(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2i(view.viewport.xy);
    let p = vec2i(id.xy);
    if (any(p >= size)) {
        return;
    }
    let centre = textureLoad(source, p, 0);
    let depth = textureLoad(depth_texture, p, 0);
    if (depth <= 0.0) {
        textureStore(filtered, p, centre);
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) * view.viewport.zw;
    let z = view_depth(depth, uv);
    let N = pixel_normal(p);
    var kernel = array<f32, 3>(3.0 / 8.0, 1.0 / 4.0, 1.0 / 16.0);
    var sum = vec3f(0.0);
    var total = 0.0;
    for (var dy = -2; dy <= 2; dy++) {
        for (var dx = -2; dx <= 2; dx++) {
            let q = p + vec2i(dx, dy) * i32(params.step);
            if (any(q < vec2i(0)) || any(q >= size)) {
                continue;
            }
            let dq = textureLoad(depth_texture, q, 0);
            if (dq <= 0.0) {
                continue;
            }
            let zq = view_depth(dq, (vec2f(q) + 0.5) * view.viewport.zw);
            let w_n = pow(max(dot(N, pixel_normal(q)), 0.0), 32.0);
            let w_z = exp(-abs(zq - z) / (0.02 * z * f32(params.step) + 1e-6));
            let w = kernel[abs(dx)] * kernel[abs(dy)] * w_n * w_z;
            sum += textureLoad(source, q, 0).rgb * w;
            total += w;
        }
    }
    textureStore(filtered, p, vec4f(sum / max(total, 1e-12), centre.a));
}
