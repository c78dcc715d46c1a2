// The G-buffer decoded back into float layers, for debug views and tests: what the lighting
// passes actually see, position reconstructed from depth included.


@compute @workgroup_size(8, 8)
fn cs_gbuffer_debug(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= vec2u(view.viewport.xy))) {
        return;
    }
    let texel = vec2i(id.xy);
    let depth = textureLoad(depth_texture, texel, 0);
    if (depth <= 0.0) {
        textureStore(albedo_metallic, texel, vec4f(0.0));
        textureStore(normal_roughness, texel, vec4f(0.0));
        textureStore(position_depth, texel, vec4f(0.0));
        textureStore(emissive_occlusion, texel, vec4f(0.0));
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) * view.viewport.zw;
    let s = gbuffer_decode(textureLoad(gbuffer, texel, 0), world_from_depth(depth, uv));
    textureStore(albedo_metallic, texel, vec4f(s.base_color, s.metallic));
    textureStore(normal_roughness, texel, vec4f(s.N, s.perceptual_roughness));
    textureStore(position_depth, texel, vec4f(s.P, view_depth(depth, uv)));
    textureStore(emissive_occlusion, texel, vec4f(s.emissive, s.occlusion));
}
