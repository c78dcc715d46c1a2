// The sky of Hillaire 2020, "A Scalable and Production Ready Sky and Atmosphere Rendering
// Technique" (EGSR): what its LUT passes share (render/passes/sky.py, docs/camera.md).
// Lengths are in km, the planet's centre at the origin, environment space (+Y up); radiance
// comes out in the units of atmosphere.sun_illuminance (lux -> cd/m^2).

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

// A point of a ray that starts at altitude h with cosine mu to the zenith: its altitude after
// a distance t. r'^2 - R^2 is formed from h, never as a difference of squared planet radii
// (float32).
fn altitude_along_ray(h: f32, mu: f32, t: f32) -> f32 {
    let R = atmosphere.ground_radius;
    let r = R + h;
    let r2_minus_R2 = h * (2.0 * R + h) + t * (t + 2.0 * r * mu);
    return r2_minus_R2 / (sqrt(max(r * r + t * (t + 2.0 * r * mu), 0.0)) + R);
}

// The zenith cosine of the sun seen from that point (at altitude h_t): the zenith there is
// (r up + t d) / r_t, so its cosine to the sun is (r mu_s + t nu) / r_t with mu_s the sun's
// zenith cosine at the start and nu = d . sun.
fn sun_cosine_along_ray(h: f32, t: f32, h_t: f32, mu_s: f32, nu: f32) -> f32 {
    let r = atmosphere.ground_radius + h;
    return clamp((r * mu_s + t * nu) / (atmosphere.ground_radius + h_t), -1.0, 1.0);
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

// --- LUT parametrisations ------------------------------------------------------------------

// Bruneton 2017, sec. 4 "GetTransmittanceTextureUvFromRMu": x_mu = the distance to the top
// between its minimum (straight up) and maximum (the horizon), x_r = the distance to the
// horizon over its maximum; texel centres span [0, 1].
fn unit_to_texel(x: f32, size: f32) -> f32 {
    return 0.5 / size + x * (1.0 - 1.0 / size);
}

fn texel_to_unit(u: f32, size: f32) -> f32 {
    return (u - 0.5 / size) / (1.0 - 1.0 / size);
}

fn transmittance_uv(h: f32, mu: f32, size: vec2f) -> vec2f {
    let R = atmosphere.ground_radius;
    let H2 = (atmosphere.top_radius - R) * (atmosphere.top_radius + R);
    let H = sqrt(H2);
    let rho = sqrt(max(h * (2.0 * R + h), 0.0));
    let d = distance_to_top(h, mu);
    let d_min = atmosphere.top_radius - R - h;
    let d_max = rho + H;
    let x_mu = (d - d_min) / max(d_max - d_min, 1e-6);
    return vec2f(unit_to_texel(x_mu, size.x), unit_to_texel(rho / H, size.y));
}

// (altitude, mu) of a transmittance texel (the inverse of transmittance_uv).
fn transmittance_altitude_mu(uv: vec2f, size: vec2f) -> vec2f {
    let R = atmosphere.ground_radius;
    let H = sqrt((atmosphere.top_radius - R) * (atmosphere.top_radius + R));
    let x_mu = texel_to_unit(uv.x, size.x);
    let rho = H * texel_to_unit(uv.y, size.y);
    let r = sqrt(rho * rho + R * R);
    let h = rho * rho / (r + R);
    let d_min = atmosphere.top_radius - r;
    let d_max = rho + H;
    let d = d_min + x_mu * (d_max - d_min);
    let mu = select(clamp((H * H - rho * rho - d * d) / (2.0 * r * d), -1.0, 1.0), 1.0, d == 0.0);
    return vec2f(h, mu);
}

// The transmittance LUT: from altitude h along zenith cosine mu to the top of the atmosphere;
// 0 where the ray meets the ground.
fn transmittance_to_top(lut: texture_2d<f32>, s: sampler, h: f32, mu: f32) -> vec3f {
    if (distance_to_ground(h, mu) >= 0.0) {
        return vec3f(0.0);
    }
    let size = vec2f(textureDimensions(lut));
    return textureSampleLevel(lut, s, transmittance_uv(h, mu, size), 0.0).rgb;
}

// The multiple-scattering LUT (Hillaire 2020, sec. 5.5): x = sun zenith cosine, y = altitude.
fn multiple_scattering_uv(h: f32, mu_s: f32, size: vec2f) -> vec2f {
    let top = atmosphere.top_radius - atmosphere.ground_radius;
    return vec2f(unit_to_texel(mu_s * 0.5 + 0.5, size.x),
                 unit_to_texel(saturate(h / top), size.y));
}

fn sample_multiple_scattering(lut: texture_2d<f32>, s: sampler, h: f32, mu_s: f32) -> vec3f {
    let size = vec2f(textureDimensions(lut));
    return textureSampleLevel(lut, s, multiple_scattering_uv(h, mu_s, size), 0.0).rgb;
}
