// Weighted blended OIT resolved over the opaque frame (render/passes/transparent_composite.py,
// mode "oit"; McGuire & Bavoil 2013), per pixel in compute. Exact mode composes
// transparent_composite_lists.wgsl instead.

@compute @workgroup_size(8, 8)
fn cs_weighted(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(opaque);
    if (any(id.xy >= size)) {
        return;
    }
    let p = vec2i(id.xy);
    let dst = textureLoad(opaque, p, 0);
    let out = resolve_weighted(textureLoad(accum, p, 0), textureLoad(revealage, p, 0).r, dst);
    textureStore(radiance_out, p, out);
}
