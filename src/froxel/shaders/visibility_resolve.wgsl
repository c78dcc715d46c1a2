// Visibility-buffer resolve (compute): per pixel, the visible triangle from its 32-bit id
// (instance_cull.wgsl / visibility.wgsl), its attributes rebuilt where the pixel's ray meets
// the triangle (scene_geometry.wgsl: perspective-correct barycentrics from clip coordinates,
// and ray-differential UV gradients over the pixel's 2x2 quad, as a fragment shader's
// derivatives), the material through surface_at(), the lights direct_radiance() provides
// (lights_*.wgsl picks which) and the indirect light (indirect_ibl.wgsl, indirect_gtao.wgsl
// or indirect_rt.wgsl): the forward pass's shading, from compute. The depth is copied to an
// r32float texture for the passes after (load_scene_depth: visibility_hardware.wgsl or
// visibility_compute.wgsl).

@compute @workgroup_size(8, 8)
fn cs_visibility_resolve(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= vec2u(view.viewport.xy))) {
        return;
    }
    let p = vec2i(id.xy);
    let depth = load_scene_depth(p);
    textureStore(depth_out, p, vec4f(depth, 0.0, 0.0, 0.0));
    if (depth <= 0.0) {  // reversed Z: nothing drawn here
        textureStore(radiance_out, p, vec4f(0.0));
        return;
    }
    let vid = load_visibility_id(p);
    let instance = instance_of_id(vid);
    let t = instance_triangle(instance, vid - instances[instance].first_id);
    let pixel = vec2f(id.xy) + 0.5;
    let ray = pixel_ray(pixel);
    let bary = pixel_barycentrics(t, pixel);
    let a = triangle_attributes(instance, t, bary, faces_viewer(instance, t, ray.direction));
    var s = surface_at(instances[instance].material, a, pixel_uv_gradients(t, pixel));
    s.receives_shadows = (instances[instance].flags & INSTANCE_RECEIVES_SHADOWS) != 0u;
    let c = shading_context(s);
    let view_depth = -(view.view * vec4f(s.P, 1.0)).z;
    let radiance = s.emissive + indirect_light(s, c, pixel)
        + direct_radiance(s, c, pixel, view_depth);
    textureStore(radiance_out, p, vec4f(radiance * frame.exposure, 1.0));
}
