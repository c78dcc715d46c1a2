// The visibility buffer of hardware raster: an r32uint id target beside the depth texture
// (scene_depth_texture.wgsl).

fn load_visibility_id(p: vec2i) -> u32 {
    return textureLoad(visibility, p, 0).x;
}
