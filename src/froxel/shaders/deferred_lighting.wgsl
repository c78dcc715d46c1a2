// Deferred lighting (compute): per pixel, the G-buffer surface at the depth-reconstructed
// position, lit by the lights direct_radiance() provides (lights_*.wgsl picks which).
// The radiance target's declaration comes from radiance_<format>.wgsl.


@compute @workgroup_size(8, 8)
fn cs_deferred_lighting(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2u(view.viewport.xy);
    if (any(id.xy >= size)) {
        return;
    }
    let depth = textureLoad(depth_texture, vec2i(id.xy), 0);
    if (depth <= 0.0) {  // reversed Z: nothing drawn here
        textureStore(radiance_out, vec2i(id.xy), vec4f(0.0));
        return;
    }
    let pixel = vec2f(id.xy) + 0.5;
    let uv = pixel * view.viewport.zw;
    let s = gbuffer_decode(textureLoad(gbuffer, vec2i(id.xy), 0), world_from_depth(depth, uv));
    let c = shading_context(s);
    let radiance = s.emissive + indirect_light(s, c, pixel)
        + direct_radiance(s, c, pixel, view_depth(depth, uv));
    textureStore(radiance_out, vec2i(id.xy), vec4f(radiance * frame.exposure, 1.0));
}
