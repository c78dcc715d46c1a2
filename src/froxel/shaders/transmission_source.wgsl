// The transmission source (render/passes/transmission_source.py): the opaque frame copied into
// mip 0 of a chain (clamped to float16's range), then each level the 2x2 mean of the one above
// (of an odd size the last row or column is left out, a side of 1 repeats), as glGenerateMipmap
// fills the Khronos Sample Renderer's transmission framebuffer. Both kernels read
// `source_level` (the opaque frame, then the level above) and write `destination`.

@compute @workgroup_size(8, 8)
fn cs_copy(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(destination);
    if (any(id.xy >= size)) {
        return;
    }
    let p = vec2i(id.xy);
    textureStore(destination, p, min(textureLoad(source_level, p, 0), vec4f(65504.0)));
}

@compute @workgroup_size(8, 8)
fn cs_downsample(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(destination);
    if (any(id.xy >= size)) {
        return;
    }
    let last = vec2i(textureDimensions(source_level)) - 1;
    let p = vec2i(id.xy) * 2;
    let sum = textureLoad(source_level, min(p, last), 0)
            + textureLoad(source_level, min(p + vec2i(1, 0), last), 0)
            + textureLoad(source_level, min(p + vec2i(0, 1), last), 0)
            + textureLoad(source_level, min(p + vec2i(1, 1), last), 0);
    textureStore(destination, vec2i(id.xy), sum * 0.25);
}
