// Sky LUT 2 (compute, one workgroup per texel): Hillaire 2020, sec. 5.5. At altitude h with
// the sun at zenith cosine mu_s, the light scattered twice towards a point, L2, and the
// fraction f_ms of isotropic light a point gets back by one more scattering, both integrated
// over 256 directions of the sphere with the isotropic phase function 1 / (4 pi) (the ground
// reflecting the sun with its albedo). Scattering of every higher order is then a geometric
// series: Psi_ms = L2 / (1 - f_ms), per unit sun illuminance. Hillaire uses 64 directions;
// against the converged integral (tests/reference/sky.py) they overestimate Psi by up to 50 %
// when the sun is low, 256 by a few per cent.

override STEPS: u32 = 40u;
const GRID: u32 = 16u;  // GRID x GRID directions, one per thread
const DIRECTIONS: u32 = 256u;

var<workgroup> shared_l2: array<vec3f, 256>;
var<workgroup> shared_f: array<vec3f, 256>;

@compute @workgroup_size(256)
fn cs_sky_multiple_scattering(@builtin(workgroup_id) group: vec3u,
                              @builtin(local_invocation_index) index: u32) {
    let size = vec2f(textureDimensions(multiple_scattering_out));
    let uv = (vec2f(group.xy) + 0.5) / size;
    let mu_s = texel_to_unit(uv.x, size.x) * 2.0 - 1.0;
    let h = texel_to_unit(uv.y, size.y) * (atmosphere.top_radius - atmosphere.ground_radius);
    let sun = vec3f(sqrt(max(1.0 - mu_s * mu_s, 0.0)), mu_s, 0.0);
    // A grid of equal solid angles: uniform in z = cos theta and in phi.
    let cell = (vec2f(f32(index % GRID), f32(index / GRID)) + 0.5) / f32(GRID);
    let z = 1.0 - 2.0 * cell.y;
    let rxy = sqrt(max(1.0 - z * z, 0.0));
    let d = vec3f(rxy * cos(TWO_PI * cell.x), z, rxy * sin(TWO_PI * cell.x));
    let mu = d.y;
    let nu = dot(d, sun);
    let t_ground = distance_to_ground(h, mu);
    let hits_ground = t_ground >= 0.0;
    let t_max = select(distance_to_top(h, mu), t_ground, hits_ground);
    let dt = t_max / f32(STEPS);
    let phase = 1.0 / (4.0 * PI);
    var l2 = vec3f(0.0);
    var f = vec3f(0.0);
    var transmittance = vec3f(1.0);
    for (var i = 0u; i < STEPS; i++) {
        let t = (f32(i) + 0.5) * dt;
        let h_t = altitude_along_ray(h, mu, t);
        let m = atmosphere_medium(h_t);
        let scattering = m.rayleigh + m.mie;
        let mu_t = sun_cosine_along_ray(h, t, h_t, mu_s, nu);
        let sun_t = transmittance_to_top(transmittance_lut, sky_sampler, h_t, mu_t);
        let segment = exp(-m.extinction * dt);
        // Hillaire 2015: in-scattering integrated exactly over a segment of constant medium.
        let integral = (vec3f(1.0) - segment) / max(m.extinction, vec3f(1e-9));
        l2 += transmittance * scattering * sun_t * phase * integral;
        f += transmittance * scattering * integral;
        transmittance *= segment;
    }
    if (hits_ground) {
        let h_g = 0.0;
        let mu_g = sun_cosine_along_ray(h, t_ground, h_g, mu_s, nu);
        l2 += transmittance * transmittance_to_top(transmittance_lut, sky_sampler, h_g, mu_g)
            * max(mu_g, 0.0)
            * atmosphere.ground_albedo * INV_PI;
    }
    // Mean over the sphere: each direction's integral weighs 4 pi / DIRECTIONS, times the
    // phase.
    shared_l2[index] = l2 / f32(DIRECTIONS);
    shared_f[index] = f * phase * 4.0 * PI / f32(DIRECTIONS);
    workgroupBarrier();
    for (var stride = DIRECTIONS / 2u; stride > 0u; stride /= 2u) {
        if (index < stride) {
            shared_l2[index] += shared_l2[index + stride];
            shared_f[index] += shared_f[index + stride];
        }
        workgroupBarrier();
    }
    if (index == 0u) {
        let psi = shared_l2[0] / (vec3f(1.0) - shared_f[0]);
        textureStore(multiple_scattering_out, vec2i(group.xy),
                     vec4f(psi * atmosphere.multiple_scattering, 1.0));
    }
}
