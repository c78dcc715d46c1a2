// A physically based clear sky rendered into mip 0 of a cube map (compute): single Rayleigh and
// Mie scattering with ozone absorption in a spherical atmosphere, marched along each view ray
// from an observer near the ground, in the style of Hillaire 2020, "A Scalable and Production
// Ready Sky and Atmosphere Rendering Technique" (without its multiple-scattering LUT).
// Lengths are in km; radiance comes out in the units of atmosphere.sun_illuminance (lux -> nit).
// The sun's disk is not in the map: the renderer adds the sun as a directional light.

override VIEW_STEPS: u32 = 32u;
override LIGHT_STEPS: u32 = 16u;

@group(0) @binding(0) var<storage, read> atmosphere: AtmosphereParams;
@group(0) @binding(1) var cube: texture_storage_2d_array<rgba16float, write>;

// Scattering and extinction coefficients (per km) at one point of the atmosphere.
struct Medium {
    rayleigh: vec3f,
    mie: vec3f,
    extinction: vec3f,
}

// Bruneton 2017, "Precomputed Atmospheric Scattering: a New Implementation": exponential
// Rayleigh and Mie density profiles and a tent-shaped ozone layer.
fn atmosphere_medium(altitude: f32) -> Medium {
    let h = max(altitude, 0.0);
    let rayleigh_density = exp(-h / atmosphere.rayleigh_scale_height);
    let mie_density = exp(-h / atmosphere.mie_scale_height);
    let ozone_density = max(0.0,
                            1.0 - abs(h - atmosphere.ozone_center) / atmosphere.ozone_half_width);
    var m: Medium;
    m.rayleigh = atmosphere.rayleigh_scattering * rayleigh_density;
    m.mie = atmosphere.mie_scattering * mie_density;
    m.extinction = m.rayleigh + m.mie + atmosphere.mie_absorption * mie_density
                 + atmosphere.ozone_absorption * ozone_density;
    return m;
}

// Altitude after a distance t along a ray leaving altitude h at cosine mu to the zenith.
// r'^2 - R^2 is formed from h, never as a difference of squared planet radii (float32).
fn altitude_along_ray(h: f32, mu: f32, t: f32) -> f32 {
    let R = atmosphere.ground_radius;
    let r = R + h;
    let r2_minus_R2 = h * (2.0 * R + h) + t * (t + 2.0 * r * mu);
    return r2_minus_R2 / (sqrt(max(r * r + t * (t + 2.0 * r * mu), 0.0)) + R);
}

// Distance along the ray to the top of the atmosphere (from inside it).
fn distance_to_top(h: f32, mu: f32) -> f32 {
    let R = atmosphere.ground_radius;
    let H = atmosphere.top_radius - R;
    let r = R + h;
    let c = (h - H) * (2.0 * R + h + H);  // r^2 - top^2 <= 0
    return -r * mu + sqrt(max(r * r * mu * mu - c, 0.0));
}

// Distance along the ray to the ground, or -1 when the ray misses it.
fn distance_to_ground(h: f32, mu: f32) -> f32 {
    if (mu >= 0.0) {
        return -1.0;
    }
    let r = atmosphere.ground_radius + h;
    let c = h * (2.0 * atmosphere.ground_radius + h);  // r^2 - R^2 >= 0
    let disc = r * r * mu * mu - c;
    if (disc < 0.0) {
        return -1.0;
    }
    return c / (-r * mu + sqrt(disc));
}

// Beer-Lambert transmittance from altitude h towards the sun at zenith cosine mu_s; 0 where the
// planet shadows the sun. Samples crowd near the start, where the air is dense (quadratic
// spacing: with uniform steps the first one already misses most of the optical depth).
fn transmittance_to_sun(h: f32, mu_s: f32) -> vec3f {
    if (distance_to_ground(h, mu_s) >= 0.0) {
        return vec3f(0.0);
    }
    let length = distance_to_top(h, mu_s);
    var depth = vec3f(0.0);
    var t0 = 0.0;
    for (var i = 0u; i < LIGHT_STEPS; i++) {
        let f = f32(i + 1u) / f32(LIGHT_STEPS);
        let t1 = length * f * f;
        depth += atmosphere_medium(altitude_along_ray(h, mu_s, 0.5 * (t0 + t1))).extinction
               * (t1 - t0);
        t0 = t1;
    }
    return exp(-depth);
}

// Rayleigh 1871 phase function: 3 / (16 pi) (1 + cos^2)
fn phase_rayleigh(cos_theta: f32) -> f32 {
    return 3.0 / (16.0 * PI) * (1.0 + cos_theta * cos_theta);
}

// Cornette & Shanks 1992, "Physically reasonable analytic expression for the single-scattering
// phase function" (the Mie phase function of Bruneton 2017)
fn phase_cornette_shanks(cos_theta: f32, g: f32) -> f32 {
    let g2 = g * g;
    let k = 3.0 / (8.0 * PI) * (1.0 - g2) / (2.0 + g2);
    return k * (1.0 + cos_theta * cos_theta) / pow(1.0 + g2 - 2.0 * g * cos_theta, 1.5);
}

// Radiance arriving at the observer from direction d (environment space, +Y up): in-scattered
// sunlight along the ray, plus the Lambertian ground where the ray meets it.
fn sky_radiance(d: vec3f) -> vec3f {
    let R = atmosphere.ground_radius;
    let h0 = atmosphere.observer_altitude;
    let r0 = R + h0;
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
    for (var i = 0u; i < VIEW_STEPS; i++) {
        // Samples crowd near the observer, where the air is dense (quadratic spacing).
        let f = f32(i + 1u) / f32(VIEW_STEPS);
        let t1 = t_max * f * f;
        let dt = t1 - t0;
        let t = t0 + 0.5 * dt;
        let h = altitude_along_ray(h0, mu, t);
        let mu_s = (r0 * s.y + t * nu) / (R + h);
        let m = atmosphere_medium(h);
        let sun = transmittance_to_sun(h, mu_s) * atmosphere.sun_illuminance;
        let scattered = (m.rayleigh * phase_r + m.mie * phase_m) * sun;
        let segment = exp(-m.extinction * dt);
        // Hillaire 2015, "Physically Based and Unified Volumetric Rendering in Frostbite":
        // in-scattering integrated exactly over a segment of constant medium
        radiance += transmittance * (scattered - scattered * segment) / max(m.extinction, vec3f(1e-9));
        transmittance *= segment;
        t0 = t1;
    }
    if (hits_ground) {
        let mu_s = (r0 * s.y + t_ground * nu) / R;
        let irradiance = atmosphere.sun_illuminance * transmittance_to_sun(0.0, mu_s) * max(mu_s, 0.0);
        radiance += transmittance * atmosphere.ground_albedo * INV_PI * irradiance;
    }
    return radiance;
}

@compute @workgroup_size(8, 8, 1)
fn cs_sky(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(cube).x;
    if (id.x >= size || id.y >= size) {
        return;
    }
    let L = sky_radiance(cube_texel_direction(id.z, id.xy, size));
    textureStore(cube, vec2i(id.xy), i32(id.z), vec4f(min(L, vec3f(HALF_MAX)), 1.0));
}
