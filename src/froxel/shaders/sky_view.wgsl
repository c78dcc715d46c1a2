// Sky LUT 3 (compute): the sky-view LUT (Hillaire 2020, sec. 5.3), the radiance reaching the
// observer from each direction: sunlight scattered once (Rayleigh and Mie phase functions,
// the sun's transmittance from the LUT, 0 in the planet's shadow) plus every higher order
// from the multiple-scattering LUT, both integrated exactly over segments of constant medium
// (Hillaire 2015), and the Lambertian ground where the ray meets it.

override STEPS: u32 = 32u;

fn sky_radiance(d: vec3f) -> vec3f {
    let h0 = atmosphere.observer_altitude;
    let s = atmosphere.sun_direction;
    let mu = d.y;
    let nu = dot(d, s);
    let t_ground = distance_to_ground(h0, mu);
    let hits_ground = t_ground >= 0.0;
    let t_max = select(distance_to_top(h0, mu), t_ground, hits_ground);
    let phase_r = phase_rayleigh(nu);
    let phase_m = phase_cornette_shanks(nu, atmosphere.mie_g);
    var radiance = vec3f(0.0);
    var transmittance = vec3f(1.0);
    var t0 = 0.0;
    for (var i = 0u; i < STEPS; i++) {
        // Samples crowd near the observer, where the air is dense (quadratic spacing).
        let f = f32(i + 1u) / f32(STEPS);
        let t1 = t_max * f * f;
        let dt = t1 - t0;
        let t = t0 + 0.5 * dt;
        let h = altitude_along_ray(h0, mu, t);
        let mu_s = sun_cosine_along_ray(h0, t, h, s.y, nu);
        let m = atmosphere_medium(h);
        let sun = transmittance_to_top(transmittance_lut, sky_sampler, h, mu_s);
        let multiple = sample_multiple_scattering(multiple_scattering_lut, sky_sampler, h, mu_s);
        let scattered = (m.rayleigh * phase_r + m.mie * phase_m) * sun
                      + (m.rayleigh + m.mie) * multiple;
        let segment = exp(-m.extinction * dt);
        radiance += transmittance * scattered * (vec3f(1.0) - segment)
                  / max(m.extinction, vec3f(1e-9));
        transmittance *= segment;
        t0 = t1;
    }
    if (hits_ground) {
        let mu_g = sun_cosine_along_ray(h0, t_ground, 0.0, s.y, nu);
        let sun = transmittance_to_top(transmittance_lut, sky_sampler, 0.0, mu_g);
        radiance += transmittance * atmosphere.ground_albedo * INV_PI * sun * max(mu_g, 0.0);
    }
    return radiance * atmosphere.sun_illuminance;
}

@compute @workgroup_size(8, 8)
fn cs_sky_view(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(sky_view_out);
    if (any(id.xy >= size)) {
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let L = sky_radiance(sky_view_direction(uv, atmosphere.sun_direction));
    textureStore(sky_view_out, vec2i(id.xy), vec4f(min(L, vec3f(HALF_MAX)), 1.0));
}
