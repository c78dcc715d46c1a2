// One mip level from the one above it: a bilinear tap at the centre of each 2x2 block.


@fragment
fn fs_downsample(in: FullscreenVaryings) -> @location(0) vec4f {
    return textureSampleLevel(source, source_sampler, in.uv, 0.0);
}
