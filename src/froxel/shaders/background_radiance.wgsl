// What a pixel shows where no surface is (background.wgsl, and the path tracer's camera rays
// that leave the scene): the environment with the sky's sun disk, or a colour.

// World-space direction of the view ray through a pixel centre (perspective or orthographic).
fn view_ray_direction(uv: vec2f) -> vec3f {
    return normalize(world_from_depth(0.5, uv) - world_from_depth(1.0, uv));
}

// The sun's disk with limb darkening: I(mu) / I(1) = mu^alpha per channel, mu the cosine on
// the sun's surface, sqrt(1 - rho^2) at the fraction rho of the disk's angular radius (the
// small-angle sines keep float32 precision where cosines are all ~1).
const SUN_LIMB_DARKENING: vec3f = vec3f(0.397, 0.503, 0.652);

fn sun_disk(d: vec3f) -> vec3f {
    let s = environment.sun_direction;
    let rho = length(cross(d, s)) / environment.sun_sin_radius;
    if (dot(d, s) < environment.sun_cos_radius || rho >= 1.0) {
        return vec3f(0.0);
    }
    return environment.sun_radiance * pow(vec3f(sqrt(1.0 - rho * rho)), SUN_LIMB_DARKENING);
}

fn background_radiance(d: vec3f) -> vec3f {
    if (environment.background == BACKGROUND_COLOR) {
        return environment.background_color;
    }
    let L = textureSampleLevel(prefiltered_map, clamp_sampler, environment_direction(d), 0.0).rgb
          * environment.intensity;
    return L + sun_disk(d);
}
