// GTAO's horizon search and slice integration (compute): Jimenez et al. 2016, "Practical
// Realtime Strategies for Accurate Indirect Occlusion" (Algorithms 1 and 2), in the form of
// Intel's XeGTAO (Cobalt 2021, MIT licence) without its falloff and thickness heuristics: an
// occluder counts when it is within `radius` of the point.
//
// Per slice (a plane through the view vector V and a screen direction): the normal projected
// into the slice, at angle n from V; the highest horizon on each side among depth samples
// within the radius, h0 and h1, clamped to the hemisphere around the normal; the
// cosine-weighted visibility between them, integrated in closed form (eq. 10)
//   (cos n + 2 h sin n - cos(2 h - n)) / 4 for h = h0 and h1,
// weighted by the projected normal's length; the mean over slices is the visibility. The bent
// normal integrates the direction of the unoccluded arc the same way (Algorithm 2).

override SLICES: u32 = 2u;
override STEPS: u32 = 8u;

// R v, the rotation that takes unit vector a to unit vector b (Moller & Hughes 1999).
fn rotate_from_to(a: vec3f, b: vec3f, v: vec3f) -> vec3f {
    let e = dot(a, b);
    let c = cross(a, b);
    return e * v + cross(c, v) + dot(c, v) / (1.0 + e) * c;
}

@compute @workgroup_size(8, 8)
fn cs_gtao(@builtin(global_invocation_id) id: vec3u) {
    let sizeu = textureDimensions(ao);
    let p = vec2i(id.xy);
    if (any(id.xy >= sizeu)) {
        return;
    }
    let size = vec2f(sizeu);
    if (textureLoad(depth_texture, p, 0) <= 0.0) {
        textureStore(ao, p, vec4f(0.0, 0.0, 0.0, 1.0));  // background
        return;
    }
    let P = gtao_view_position(p, size);
    let V = select(normalize(-P), vec3f(0.0, 0.0, 1.0), view.orthographic != 0u);
    let N = gtao_normal(p, P, size);
    // The radius on screen: the focal length in pixels over the depth (constant in ortho).
    let focal = 0.5 * size.y * view.proj[1][1];
    let depth = select(-P.z, 1.0, view.orthographic != 0u);
    let radius_px = min(params.radius * focal / depth, params.max_pixel_radius);
    if (radius_px < 1.0) {
        textureStore(ao, p, vec4f((view.inv_view * vec4f(N, 0.0)).xyz, 1.0));
        return;
    }
    let rank = gtao_pattern(p);
    let step_noise = fract(rank * 0.6180339887 + 0.5);
    var visibility = 0.0;
    var bent = vec3f(0.0);
    for (var slice = 0u; slice < SLICES; slice++) {
        let phi = (f32(slice) + (rank + 0.5) / 16.0) * PI / f32(SLICES);
        let direction = vec3f(cos(phi), sin(phi), 0.0);  // view space (y up)
        let ortho = direction - dot(direction, V) * V;
        let axis = normalize(cross(ortho, V));
        let projected = N - axis * dot(N, axis);
        let projected_length = length(projected);
        let sign_n = select(-1.0, 1.0, dot(ortho, projected) >= 0.0);
        let cos_n = saturate(dot(projected, V) / max(projected_length, 1e-8));
        let n = sign_n * acos(cos_n);
        // The lowest horizons, the tangent plane's, on the positive and negative side.
        var horizon_cos = vec2f(cos(n + 0.5 * PI), cos(n - 0.5 * PI));
        let omega = vec2f(direction.x, -direction.y) * radius_px;  // screen, y down
        for (var step = 0u; step < STEPS; step++) {
            let s = (f32(step) + step_noise) / f32(STEPS);
            let offset = round(omega * max(s * s, 1.0 / radius_px));
            for (var side = 0u; side < 2u; side++) {
                let q = p + vec2i(select(offset, -offset, side == 1u));
                if (any(q < vec2i(0)) || any(q >= vec2i(sizeu))) {
                    continue;
                }
                if (textureLoad(depth_texture, q, 0) <= 0.0) {
                    continue;  // the background occludes nothing
                }
                let delta = gtao_view_position(q, size) - P;
                let distance = length(delta);
                if (distance > params.radius || distance < 1e-6) {
                    continue;
                }
                horizon_cos[side] = max(horizon_cos[side], dot(delta / distance, V));
            }
        }
        let h0 = n + clamp(-acos(clamp(horizon_cos.y, -1.0, 1.0)) - n, -0.5 * PI, 0.5 * PI);
        let h1 = n + clamp(acos(clamp(horizon_cos.x, -1.0, 1.0)) - n, -0.5 * PI, 0.5 * PI);
        let sin_n = sin(n);
        let arc0 = (cos_n + 2.0 * h0 * sin_n - cos(2.0 * h0 - n)) / 4.0;
        let arc1 = (cos_n + 2.0 * h1 * sin_n - cos(2.0 * h1 - n)) / 4.0;
        visibility += projected_length * (arc0 + arc1);
        let t0 = (6.0 * sin(h0 - n) - sin(3.0 * h0 - n) + 6.0 * sin(h1 - n) - sin(3.0 * h1 - n)
                  + 16.0 * sin_n - 3.0 * (sin(h0 + n) + sin(h1 + n))) / 12.0;
        let t1 = (-cos(3.0 * h0 - n) - cos(3.0 * h1 - n) + 8.0 * cos_n
                  - 3.0 * (cos(h0 + n) + cos(h1 + n))) / 12.0;
        // In the slice's frame the view vector is +Z; turn that frame onto V.
        let local = vec3f(direction.x * t0, direction.y * t0, t1);
        bent += rotate_from_to(vec3f(0.0, 0.0, 1.0), V, local) * projected_length;
    }
    visibility = saturate(visibility / f32(SLICES));
    let world_bent = (view.inv_view * vec4f(normalize(bent + N * 1e-6), 0.0)).xyz;
    textureStore(ao, p, vec4f(world_bent, visibility));
}
