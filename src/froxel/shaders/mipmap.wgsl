// One mip level from the one above it: a bilinear tap at the centre of each 2x2 block.

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var source_sampler: sampler;

@fragment
fn fs_downsample(in: FullscreenVaryings) -> @location(0) vec4f {
    return textureSampleLevel(source, source_sampler, in.uv, 0.0);
}
