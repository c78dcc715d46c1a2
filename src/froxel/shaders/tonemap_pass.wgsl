// The tonemap pass (compute): `hdr` through tonemap() to sRGB-encoded `ldr`.

@compute @workgroup_size(8, 8)
fn cs_tonemap(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(ldr);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let c = textureLoad(hdr, vec2i(id.xy), 0);
    let mapped = tonemap(max(c.rgb, vec3f(0.0)));
    textureStore(ldr, vec2i(id.xy), vec4f(linear_to_srgb(saturate3(mapped)), saturate(c.a)));
}
