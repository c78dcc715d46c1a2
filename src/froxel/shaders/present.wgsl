// The rendered image (rgba8unorm holding sRGB-encoded values) drawn onto a window's surface.
// An -srgb surface encodes what the fragment shader writes, so with DECODE_SRGB the values are
// decoded first and the bytes on screen are the rendered bytes; a plain unorm surface takes
// them as they are. Pixels map one to one (the renderer renders at the surface size).

override DECODE_SRGB: bool = true;


@fragment
fn fs_present(in: FullscreenVaryings) -> @location(0) vec4f {
    let last = textureDimensions(image) - vec2u(1u);
    let texel = min(vec2u(in.clip.xy), last);
    let c = textureLoad(image, texel, 0).rgb;
    return vec4f(select(c, srgb_to_linear(c), DECODE_SRGB), 1.0);
}
