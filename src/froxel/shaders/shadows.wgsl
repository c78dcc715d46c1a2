// Shadowing of direct light: the visibility of light `light_index` from surface point P
// (geometric normal N_geometric, or the shading normal where no other is known), per
// SHADOW_MODE: SHADOW_OFF (lit everywhere), SHADOW_MAPS (shadow maps, issue 10) or
// SHADOW_RT (one shadow ray against the scene's BVH, ray_tracing.wgsl).
//
// Ray-traced shadows are hard for point, spot and directional lights of no size, and soft
// for lights with a source radius: each evaluation aims at one point of the light's sphere
// (or of the sun's cone), chosen per pixel and frame, so penumbrae are sampled over frames.

const SHADOW_OFF: u32 = 0u;
const SHADOW_MAPS: u32 = 1u;
const SHADOW_RT: u32 = 2u;

override SHADOW_MODE: u32 = SHADOW_OFF;

// A point of a light as seen from P: direction and distance of the shadow ray.
struct ShadowRay {
    direction: vec3f,
    distance: f32,
}

fn shadow_ray(light: Light, P: vec3f, u: vec2f) -> ShadowRay {
    if (light.kind == LIGHT_DIRECTIONAL) {
        var L = -light.direction;
        if (light.source_radius > 0.0) {
            L = sample_cone(L, cos(light.source_radius), u);
        }
        return ShadowRay(L, RAY_FAR);
    }
    var aim = light.position;
    if (light.source_radius > 0.0) {
        // A uniform point of the light's disk facing P (its silhouette).
        let axis = normalize(P - light.position);
        let d = sample_disk(u) * light.source_radius;
        let basis = orthonormal_basis(axis);
        aim += basis[0] * d.x + basis[1] * d.y;
    }
    let to_light = aim - P;
    let distance = length(to_light);
    return ShadowRay(to_light / max(distance, 1e-30), distance);
}

// Stratification of the soft-shadow samples: a pixel's sequence differs per light and frame.
fn shadow_random(light_index: u32, P: vec3f) -> vec2f {
    var rng = Rng(pcg_hash(bitcast<u32>(P.x) ^ pcg_hash(bitcast<u32>(P.y)
        ^ pcg_hash(bitcast<u32>(P.z) ^ pcg_hash(light_index ^ (frame.frame_index << 16u))))));
    return rng_next2(&rng);
}

fn ray_traced_visibility(light_index: u32, P: vec3f, N_geometric: vec3f) -> f32 {
    let light = lights[light_index];
    let r = shadow_ray(light, P, shadow_random(light_index, P));
    let n = select(-N_geometric, N_geometric, dot(N_geometric, r.direction) >= 0.0);
    let origin = offset_ray_origin(P, n);
    // Shorten the ray by a hair so that it does not hit the surface of the light itself.
    let t_max = select(r.distance * (1.0 - 1e-4), RAY_FAR, r.distance >= RAY_FAR);
    return select(1.0, 0.0, trace_occluded(origin, r.direction, t_max));
}

fn shadow_visibility(light_index: u32, P: vec3f, N_geometric: vec3f) -> f32 {
    if (SHADOW_MODE == SHADOW_RT) {
        return ray_traced_visibility(light_index, P, N_geometric);
    }
    return 1.0;
}
