// Deferred light volumes: each point light draws a sphere proxy and each spot light a cone
// proxy, scaled to its influence radius; the back faces, depth-tested against the scene
// (reversed Z: less-equal), shade the G-buffer pixels they cover and add the light's radiance.


struct VolumeVaryings {
    @builtin(position) clip: vec4f,
    @location(0) @interpolate(flat) light: u32,
}

// Proxy vertices are unit-sized: a sphere around the origin, or a cone with its apex at the
// origin opening along -Z with unit length and unit base radius.
@vertex
fn vs_light_volume(@location(0) p: vec3f, @builtin(instance_index) index: u32) -> VolumeVaryings {
    let light = lights[index];
    var world: vec3f;
    if (light.kind == LIGHT_SPOT) {
        let cos_outer = clamp(-light.spot_offset / light.spot_scale, 0.0, 1.0);
        let tan_outer = sqrt(max(1.0 - cos_outer * cos_outer, 0.0)) / max(cos_outer, 1e-4);
        let z = light.direction;
        let helper = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(z.x) > 0.9);
        let x = normalize(cross(helper, z));
        let y = cross(z, x);
        let r = light.influence_radius;
        // (x, -y, -z) keeps the proxy's handedness, so its winding (and culling) survives.
        world = light.position + (x * p.x * tan_outer - y * p.y * tan_outer - z * p.z) * r;
    } else {
        world = light.position + p * light.influence_radius;
    }
    var out: VolumeVaryings;
    out.clip = view.view_proj * vec4f(world, 1.0);
    out.light = index;
    return out;
}

@fragment
fn fs_light_volume(in: VolumeVaryings) -> @location(0) vec4f {
    let texel = vec2i(in.clip.xy);
    let depth = textureLoad(depth_texture, texel, 0);
    if (depth <= 0.0) {
        discard;
    }
    let uv = in.clip.xy * view.viewport.zw;
    let P = world_from_depth(depth, uv);
    let light = lights[in.light];
    let to_light = light.position - P;
    if (dot(to_light, to_light) > light.influence_radius * light.influence_radius) {
        discard;  // in front of the volume, or beside it
    }
    let s = gbuffer_decode(textureLoad(gbuffer, texel, 0), P);
    let c = shading_context(s);
    return vec4f(shade_light_shadowed(s, c, in.light) * frame.exposure, 0.0);
}
