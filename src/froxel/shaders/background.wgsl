// Background (compute): pixels that no surface covers (reversed-Z depth still at its clear
// value 0) get the environment seen along the pixel's view ray, with the sky's sun disk, or a
// colour, or stay transparent (alpha 0). Radiance is pre-exposed like every radiance target.
// MSAA frames composite partly covered pixels too (background_msaa.wgsl).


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

@compute @workgroup_size(8, 8)
fn cs_background(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(radiance);
    if (id.x >= size.x || id.y >= size.y || textureLoad(depth, vec2i(id.xy), 0) != 0.0) {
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
