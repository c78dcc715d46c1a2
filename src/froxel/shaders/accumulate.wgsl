// Supersampling by accumulation (compute), from last frame's mean (`previous`) to this one's:
// mean_k = mean_(k-1) + (x_k - mean_(k-1)) / (k + 1), the running mean (Welford 1962), exact
// for any count and free of the overflow a sum would risk. Sample 0 ignores the history.

@compute @workgroup_size(8, 8)
fn cs_accumulate(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(mean);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let x = textureLoad(radiance, vec2i(id.xy), 0);
    if (params.sample_index == 0u) {
        textureStore(mean, vec2i(id.xy), x);
        return;
    }
    let previous = textureLoad(previous, vec2i(id.xy), 0);
    let k = f32(params.sample_index);
    textureStore(mean, vec2i(id.xy), previous + (x - previous) / (k + 1.0));
}
