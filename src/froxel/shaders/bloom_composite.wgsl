// Bloom: the blur mixed into the image at `strength` (bloom.wgsl).

@compute @workgroup_size(8, 8)
fn cs_bloom_composite(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(radiance);
    if (any(id.xy >= size)) {
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let c = textureLoad(hdr, vec2i(id.xy), 0);
    // The blur sums `levels` images of the same mean.
    let blurred = tent(blur, source_sampler, uv) / f32(params.levels);
    textureStore(radiance, vec2i(id.xy), vec4f(mix(c.rgb, blurred, params.strength), c.a));
}
