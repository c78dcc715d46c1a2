// Background (compute): pixels that no surface covers (reversed-Z depth still at its clear
// value 0) get the environment seen along the pixel's view ray, with the sky's sun disk, or a
// colour, or stay transparent (alpha 0). Radiance is pre-exposed like every radiance target.
// The storage binding of the radiance target comes from background_target_<format>.wgsl.


// World-space direction of the view ray through a pixel centre (perspective or orthographic).
fn view_ray_direction(uv: vec2f) -> vec3f {
    return normalize(world_from_depth(0.5, uv) - world_from_depth(1.0, uv));
}

fn background_radiance(d: vec3f) -> vec3f {
    if (environment.background == BACKGROUND_COLOR) {
        return environment.background_color;
    }
    var L = textureSampleLevel(prefiltered_map, clamp_sampler, environment_direction(d), 0.0).rgb
          * environment.intensity;
    if (dot(d, environment.sun_direction) >= environment.sun_cos_radius) {
        L += environment.sun_radiance;
    }
    return L;
}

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
    textureStore(radiance, vec2i(id.xy), vec4f(min(L, vec3f(HALF_MAX)), 1.0));
}
