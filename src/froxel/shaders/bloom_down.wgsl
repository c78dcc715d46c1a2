// Bloom: one mip of the chain from the image or the mip above (bloom.wgsl).

@compute @workgroup_size(8, 8)
fn cs_bloom_down(@builtin(global_invocation_id) id: vec3u) {
    let out_size = textureDimensions(destination);
    if (any(id.xy >= out_size)) {
        return;
    }
    let size = vec2f(textureDimensions(source));
    // The destination texel's centre in source texels (the source is twice as large).
    let p = (vec2f(id.xy) + 0.5) * size / vec2f(out_size);
    let c = downsample13(source, source_sampler, p, size);
    textureStore(destination, vec2i(id.xy), vec4f(c.rgb, 1.0));
}
