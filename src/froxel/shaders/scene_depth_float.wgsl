// The view's reversed-Z depth from an r32float texture (written by a compute pass).

fn load_scene_depth(p: vec2i) -> f32 {
    return textureLoad(depth_texture, p, 0).x;
}
