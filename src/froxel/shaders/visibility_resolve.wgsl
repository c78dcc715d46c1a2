// Visibility-buffer resolve (compute): per pixel, the visible triangle from its 32-bit id
// (instance_cull.wgsl / visibility.wgsl), its attributes rebuilt where the pixel's ray meets
// the triangle's plane (scene_geometry.wgsl: barycentrics, and ray-differential UV gradients
// over the pixel's 2x2 quad, as a fragment shader's derivatives), the material through
// surface_at() and the lights direct_radiance() provides (lights_*.wgsl picks which): the
// forward pass's shading, from compute. The radiance target's declaration comes from the
// pass's I/O table.

// The instance a visibility id belongs to: the last one whose first_id is <= id (first_id
// ascends with the instance index: render/scene_gpu/instances.py).
fn instance_of_id(id: u32) -> u32 {
    var lo = 0u;
    var hi = frame.instance_count;
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        if (instances[mid].first_id <= id) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

@compute @workgroup_size(8, 8)
fn cs_visibility_resolve(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= vec2u(view.viewport.xy))) {
        return;
    }
    let p = vec2i(id.xy);
    let depth = load_scene_depth(p);
    if (depth <= 0.0) {  // reversed Z: nothing drawn here
        textureStore(radiance_out, p, vec4f(0.0));
        return;
    }
    let vid = load_visibility_id(p);
    let instance = instance_of_id(vid);
    let t = instance_triangle(instance, vid - instances[instance].first_id);
    let pixel = vec2f(id.xy) + 0.5;
    let ray = pixel_ray(pixel);
    let bary = barycentrics(t, ray_plane_point(ray, t));
    let a = triangle_attributes(instance, t, bary, faces_viewer(instance, t, ray.direction));
    let s = surface_at(instances[instance].material, a, pixel_uv_gradients(t, pixel));
    let c = shading_context(s);
    let view_depth = -(view.view * vec4f(s.P, 1.0)).z;
    let radiance = unlit_radiance(s, c) + direct_radiance(s, c, pixel, view_depth);
    textureStore(radiance_out, p, vec4f(radiance * frame.exposure, 1.0));
}
