// The tonemap pass (compute): `hdr` times exposure_multiplier() (the auto-exposure's metered
// scale, or 1: exposure_*.wgsl) through tonemap(), sRGB encoding and color_grade() (a 3D
// LUT, or nothing: grading_*.wgsl) to `ldr`.

@compute @workgroup_size(8, 8)
fn cs_tonemap(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(ldr);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let c = textureLoad(hdr, vec2i(id.xy), 0);
    let mapped = tonemap(max(c.rgb * exposure_multiplier(), vec3f(0.0)));
    let display = color_grade(linear_to_srgb(saturate3(mapped)));
    textureStore(ldr, vec2i(id.xy), vec4f(saturate3(display), saturate(c.a)));
}
