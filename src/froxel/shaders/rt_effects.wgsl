// Ray-traced effects of the raster techniques (render/passes/rt_effects.py): per G-buffer
// pixel, ambient-occlusion rays (cosine distributed, counted within ao_radius), a reflection
// ray (GGX visible normals, on surfaces smoother than reflection_roughness) and a one-bounce
// diffuse GI ray (cosine distributed), each shaded at its hit with the scene's lights (a
// shadow ray each), emission and environment. One sample per pixel and frame: the denoiser
// (denoise.wgsl) accumulates and filters them. Outputs hold radiance before exposure.

override RT_AO: bool = false;
override RT_REFLECTIONS: bool = false;
override RT_GI: bool = false;

// Direct light at a secondary hit: every light when there are few, else one chosen at
// random (weighted by the count), each with a shadow ray.
fn hit_direct_light(s: Surface, c: ShadingContext, Ng: vec3f, rng: ptr<function, Rng>) -> vec3f {
    var L_out = vec3f(0.0);
    let n = frame.light_count;
    if (n == 0u) {
        return L_out;
    }
    let all = n <= 8u;
    let count = select(1u, n, all);
    for (var k = 0u; k < count; k++) {
        var i = k;
        if (!all) {
            i = min(u32(rng_next(rng) * f32(n)), n - 1u);
        }
        let light = lights[i];
        let lit = shade_light(s, c, light);
        if (max3(lit) <= 0.0) {
            continue;
        }
        let r = shadow_ray(light, s.P, rng_next2(rng));
        let far = select(r.distance * (1.0 - 1e-4), RAY_FAR, r.distance >= RAY_FAR);
        let o = offset_ray_origin(s.P, select(-Ng, Ng, dot(Ng, r.direction) >= 0.0));
        if (!trace_occluded(o, r.direction, far)) {
            L_out += lit * select(f32(n), 1.0, all);
        }
    }
    return L_out;
}

// Radiance arriving along a secondary ray: the hit surface lit by the lights, its emission
// and the environment's light (split sum), or the environment where the ray leaves.
fn secondary_radiance(origin: vec3f, direction: vec3f, width: f32,
                      rng: ptr<function, Rng>) -> vec3f {
    let hit = trace_closest(origin, direction, RAY_FAR);
    if (hit.instance == BVH_NONE) {
        if (environment.enabled == 0u) {
            return vec3f(0.0);
        }
        return sample_prefiltered(direction, 0.0);
    }
    let t = instance_triangle(hit.instance, hit.triangle);
    let front = faces_viewer(hit.instance, t, direction);
    let a = triangle_attributes(hit.instance, t, hit.bary, front);
    var s = surface_at(instances[hit.instance].material, a,
                       cone_uv_gradients(t, width * hit.t, direction));
    s.V = -direction;
    let c = shading_context(s);
    var emitted = vec3f(0.0);
    if (front || (instances[hit.instance].flags & INSTANCE_DOUBLE_SIDED) != 0u) {
        emitted = s.emissive;
    }
    return emitted + ibl_radiance(s, c) + hit_direct_light(s, c, triangle_normal(t), rng);
}

@compute @workgroup_size(8, 8)
fn cs_rt_effects(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2u(view.viewport.xy);
    if (any(id.xy >= size)) {
        return;
    }
    let p = vec2i(id.xy);
    let depth = textureLoad(depth_texture, p, 0);
    if (depth <= 0.0) {
        textureStore(ao, p, vec4f(1.0));
        textureStore(reflections, p, vec4f(0.0));
        textureStore(gi, p, vec4f(0.0));
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) * view.viewport.zw;
    let s = gbuffer_decode(textureLoad(gbuffer, p, 0), world_from_depth(depth, uv));
    var rng = rng_seed(id.xy, frame.frame_index, 0x5eedu);
    // No geometric normal in the G-buffer: rays leave along the shading normal's side.
    let origin = offset_ray_origin(s.P, s.N);
    let spread = 2.0 / (abs(view.proj[1][1]) * view.viewport.y);
    if (RT_AO) {
        var visible = 0u;
        for (var k = 0u; k < params.ao_rays; k++) {
            let d = sample_cosine_hemisphere(s.N, rng_next2(&rng));
            visible += select(1u, 0u, trace_occluded(origin, d, params.ao_radius));
        }
        textureStore(ao, p, vec4f(f32(visible) / f32(max(params.ao_rays, 1u)), 0.0, 0.0, 1.0));
    } else {
        textureStore(ao, p, vec4f(1.0));
    }
    if (RT_REFLECTIONS && s.perceptual_roughness < params.reflection_roughness) {
        let limit = params.reflection_roughness;
        let weight = 1.0 - smoothstep(0.5 * limit, limit, s.perceptual_roughness);
        let r = analytic_roughness(s.perceptual_roughness);  // a finite lobe to sample
        let a = r * r;
        let H = sample_ggx_vndf(orthonormal_basis(s.N), s.V, a, rng_next2(&rng));
        let L = reflect(-s.V, H);
        var radiance = vec3f(0.0);
        if (dot(L, s.N) > 0.0) {
            radiance = secondary_radiance(origin, L, spread + a, &rng);
        }
        textureStore(reflections, p, vec4f(radiance, weight));
    } else {
        textureStore(reflections, p, vec4f(0.0));
    }
    if (RT_GI) {
        let d = sample_cosine_hemisphere(s.N, rng_next2(&rng));
        textureStore(gi, p, vec4f(secondary_radiance(origin, d, spread + 1.0, &rng), 1.0));
    } else {
        textureStore(gi, p, vec4f(0.0));
    }
}
