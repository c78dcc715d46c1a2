// Sky LUT 1 (compute): the transmittance from altitude h along zenith cosine mu to the top of
// the atmosphere, exp(-optical depth), by the midpoint rule (Hillaire 2020, sec. 5.1).

override STEPS: u32 = 512u;

@compute @workgroup_size(8, 8)
fn cs_sky_transmittance(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(transmittance_out);
    if (any(id.xy >= size)) {
        return;
    }
    let sizef = vec2f(size);
    let hm = transmittance_altitude_mu((vec2f(id.xy) + 0.5) / sizef, sizef);
    let length = distance_to_top(hm.x, hm.y);
    let dt = length / f32(STEPS);
    var depth = vec3f(0.0);
    for (var i = 0u; i < STEPS; i++) {
        let t = (f32(i) + 0.5) * dt;
        depth += atmosphere_medium(altitude_along_ray(hm.x, hm.y, t)).extinction * dt;
    }
    textureStore(transmittance_out, vec2i(id.xy), vec4f(exp(-depth), 1.0));
}
