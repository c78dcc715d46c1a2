// The visibility buffer of hardware raster: a depth texture and an r32uint id target.

fn load_scene_depth(p: vec2i) -> f32 {
    return textureLoad(depth_texture, p, 0);
}

fn load_visibility_id(p: vec2i) -> u32 {
    return textureLoad(visibility, p, 0).x;
}
