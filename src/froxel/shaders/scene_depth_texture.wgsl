// The view's reversed-Z depth from a depth texture (hardware raster).

fn load_scene_depth(p: vec2i) -> f32 {
    return textureLoad(depth_texture, p, 0);
}
