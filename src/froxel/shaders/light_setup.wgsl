// Per frame, one thread per local light: the view-space bounds the culling kernels test.


@compute @workgroup_size(64)
fn cs_light_setup(@builtin(global_invocation_id) id: vec3u) {
    let local = id.x;
    let index = frame.directional_count + local;
    if (index >= frame.light_count) {
        return;
    }
    let light = lights[index];
    var b: LightBounds;
    b.center_vs = (view.view * vec4f(light.position, 1.0)).xyz;
    b.radius = light.influence_radius;
    b.axis_vs = normalize((view.view * vec4f(light.direction, 0.0)).xyz);
    b.is_spot = u32(light.kind == LIGHT_SPOT);
    // spot_offset = -cos(outer) * spot_scale (KHR_lights_punctual), so cos(outer) comes back.
    let cos_outer = clamp(-light.spot_offset / light.spot_scale, -1.0, 1.0);
    b.cos_outer = cos_outer;
    b.sin_outer = sqrt(max(1.0 - cos_outer * cos_outer, 0.0));
    light_bounds[local] = b;
}
