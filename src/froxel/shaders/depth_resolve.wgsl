// MSAA depth resolve: the nearest (largest, reversed Z) of a pixel's samples.

override SAMPLES: u32 = 4u;

@fragment
fn fs_depth_resolve(in: FullscreenVaryings) -> @builtin(frag_depth) f32 {
    let p = vec2i(in.clip.xy);
    var depth = 0.0;
    for (var i = 0u; i < SAMPLES; i++) {
        depth = max(depth, textureLoad(depth_samples, p, i32(i)));
    }
    return depth;
}
