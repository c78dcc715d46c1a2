// Sky LUT 4 (compute): aerial perspective (Hillaire 2020, sec. 5.4), the light the air adds
// between the observer and a surface and the share of the surface's light it lets through,
// per direction (the sky-view parametrisation) and distance (the layers, ending at
// aerial_slice_distance). The observer stays at the sky's altitude, so unlike Hillaire's
// camera-frustum volume the LUT does not depend on the camera and is made with the sky.
// rgb: in-scattered radiance, a: mean transmittance.

override SUBSTEPS: u32 = 4u;

@compute @workgroup_size(8, 8)
fn cs_sky_aerial(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(aerial_out);
    if (any(id.xy >= size)) {
        return;
    }
    let slices = textureNumLayers(aerial_out);
    let d = sky_view_direction((vec2f(id.xy) + 0.5) / vec2f(size), atmosphere.sun_direction);
    let h0 = atmosphere.observer_altitude;
    let s = atmosphere.sun_direction;
    let mu = d.y;
    let nu = dot(d, s);
    let phase_r = phase_rayleigh(nu);
    let phase_m = phase_cornette_shanks(nu, atmosphere.mie_g);
    var radiance = vec3f(0.0);
    var transmittance = vec3f(1.0);
    var t0 = 0.0;
    for (var k = 0u; k < slices; k++) {
        let t_end = aerial_slice_distance(f32(k), f32(slices), atmosphere.aerial_max_km);
        let dt = (t_end - t0) / f32(SUBSTEPS);
        for (var i = 0u; i < SUBSTEPS; i++) {
            let t = t0 + (f32(i) + 0.5) * dt;
            let h = altitude_along_ray(h0, mu, t);
            let mu_s = sun_cosine_along_ray(h0, t, h, s.y, nu);
            let m = atmosphere_medium(h);
            let sun = transmittance_to_top(transmittance_lut, sky_sampler, h, mu_s);
            let multiple = sample_multiple_scattering(multiple_scattering_lut, sky_sampler, h,
                                                      mu_s);
            let scattered = (m.rayleigh * phase_r + m.mie * phase_m) * sun
                          + (m.rayleigh + m.mie) * multiple;
            let segment = exp(-m.extinction * dt);
            radiance += transmittance * scattered * (vec3f(1.0) - segment)
                      / max(m.extinction, vec3f(1e-9));
            transmittance *= segment;
        }
        t0 = t_end;
        let L = radiance * atmosphere.sun_illuminance;
        textureStore(aerial_out, vec2i(id.xy), i32(k),
                     vec4f(min(L, vec3f(HALF_MAX)), dot(transmittance, vec3f(1.0 / 3.0))));
    }
}
