// The visibility buffer of the compute rasteriser: one 64-bit texel per pixel (raster.wgsl),
// read here as two words, the id below the depth's bits.

fn load_scene_depth(p: vec2i) -> f32 {
    return bitcast<f32>(vis64[u32(p.y) * u32(view.viewport.x) + u32(p.x)].y);
}

fn load_visibility_id(p: vec2i) -> u32 {
    return vis64[u32(p.y) * u32(view.viewport.x) + u32(p.x)].x;
}
