// Directional albedo of the Charlie sheen lobe (KHR_materials_sheen, "Albedo-scaling technique"):
// r = E(NoV, sheen roughness) of a white sheen, sheen_directional_albedo() of brdf_ext.wgsl,
// at most 1: the fitted Lambda of V_Charlie lets E reach 2.7 at grazing views of smooth sheens
// (NoV 1/64, roughness 0.05; docs/shading.md), and the albedo scaling 1 - max(colour) E must
// not turn negative (the Sample Renderer's 8-bit LUT clamps the same way).
// Texel (i, j) holds NoV = (i + 0.5) / w and sheen roughness = (j + 0.5) / h; gba are 0.
// Composed after common.wgsl, brdf.wgsl and brdf_ext.wgsl.

override SAMPLE_GRID: u32 = 64u;


@compute @workgroup_size(8, 8)
fn cs_sheen_lut(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(lut);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let NoV = (f32(id.x) + 0.5) / f32(size.x);
    let sheen_roughness = (f32(id.y) + 0.5) / f32(size.y);
    let E = sheen_directional_albedo(NoV, sheen_roughness, SAMPLE_GRID);
    textureStore(lut, vec2i(id.xy), vec4f(min(E, 1.0), 0.0, 0.0, 0.0));
}
