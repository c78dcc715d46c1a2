// Background (compute): pixels that no surface covers (reversed-Z depth still at its clear
// value 0) get the environment seen along the pixel's view ray, with the sky's sun disk, or a
// colour, or stay transparent (alpha 0). Radiance is pre-exposed like every radiance target.
// MSAA frames composite partly covered pixels too (background_msaa.wgsl).
// RADIANCE_MAX is the brightest pre-exposed radiance the target's format holds (set by the
// pass from it), so a bright sun is kept at full range in rgba32float.

override RADIANCE_MAX: f32 = 65504.0;

@compute @workgroup_size(8, 8)
fn cs_background(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(radiance);
    if (id.x >= size.x || id.y >= size.y || load_scene_depth(vec2i(id.xy)) != 0.0) {
        return;
    }
    if (environment.background == BACKGROUND_TRANSPARENT) {
        textureStore(radiance, vec2i(id.xy), vec4f(0.0));
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let L = background_radiance(view_ray_direction(uv)) * frame.exposure;
    textureStore(radiance, vec2i(id.xy), vec4f(min(L, vec3f(RADIANCE_MAX)), 1.0));
}
