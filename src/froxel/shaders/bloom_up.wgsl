// Bloom: one level of the blur, the chain's mip plus the blurred level below (bloom.wgsl).

@compute @workgroup_size(8, 8)
fn cs_bloom_up(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(destination);
    if (any(id.xy >= size)) {
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let c = textureLoad(detail, vec2i(id.xy), 0).rgb + tent(coarse, source_sampler, uv);
    textureStore(destination, vec2i(id.xy), vec4f(c, 1.0));
}
