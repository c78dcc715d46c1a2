// What a pixel shows where no surface is (background.wgsl, and the path tracer's camera rays
// that leave the scene): the environment with the sky's sun disk, or a colour.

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
