// Temporal accumulation of the denoiser (denoise.wgsl).

const MAX_HISTORY: f32 = 64.0;

@compute @workgroup_size(8, 8)
fn cs_temporal(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2u(view.viewport.xy);
    if (any(id.xy >= size)) {
        return;
    }
    let p = vec2i(id.xy);
    let current = textureLoad(noisy, p, 0);
    let depth = textureLoad(depth_texture, p, 0);
    if (depth <= 0.0) {
        textureStore(value, p, current);
        textureStore(guide, p, vec4f(0.0));
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) * view.viewport.zw;
    let P = world_from_depth(depth, uv);
    let N = pixel_normal(p);
    let clip_w = (view.view_proj * vec4f(P, 1.0)).w;
    let prev = view.previous_view_proj * vec4f(P, 1.0);
    let prev_uv = vec2f(prev.x / prev.w * 0.5 + 0.5, 0.5 - prev.y / prev.w * 0.5);
    let q = vec2i(floor(prev_uv * view.viewport.xy));
    var count = 0.0;
    var history = current.rgb;
    if (params.reset == 0u && all(q >= vec2i(0)) && all(q < vec2i(size))) {
        let g = textureLoad(guide_prev, q, 0);
        let same_depth = abs(g.y - prev.w) <= 0.05 * prev.w;
        let same_normal = dot(oct_decode(g.zw), N) > 0.9;
        if (g.x > 0.0 && same_depth && same_normal) {
            count = g.x;
            history = textureLoad(value_prev, q, 0).rgb;
        }
    }
    let n = min(count + 1.0, MAX_HISTORY);
    let alpha = max(1.0 / n, params.temporal_alpha);
    textureStore(value, p, vec4f(mix(history, current.rgb, alpha), current.a));
    textureStore(guide, p, vec4f(n, clip_w, oct_encode(N)));
}
