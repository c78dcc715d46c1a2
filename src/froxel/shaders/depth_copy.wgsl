// The compute rasteriser's depth (visibility_compute.wgsl) written as the fragment depth of a
// full-screen triangle (render/passes/depth_copy.py): the same reversed-Z values in a depth
// texture.

@fragment
fn fs_depth_copy(in: FullscreenVaryings) -> @builtin(frag_depth) f32 {
    return load_scene_depth(vec2i(in.clip.xy));
}
