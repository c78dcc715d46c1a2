// Random numbers and the direction samplers of ray-traced effects and the path tracer.

// Jarzynski & Olano 2020, "Hash Functions for GPU Rendering": PCG hash of 32 bits.
fn pcg_hash(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// A stream of uniform numbers in [0, 1): one state per pixel and sample, advanced per draw.
struct Rng {
    state: u32,
}

fn rng_seed(pixel: vec2u, sample_index: u32, salt: u32) -> Rng {
    return Rng(pcg_hash(pixel.x ^ pcg_hash(pixel.y ^ pcg_hash(sample_index ^ pcg_hash(salt)))));
}

fn rng_next(rng: ptr<function, Rng>) -> f32 {
    (*rng).state = pcg_hash((*rng).state);
    return f32((*rng).state >> 8u) * (1.0 / 16777216.0);
}

fn rng_next2(rng: ptr<function, Rng>) -> vec2f {
    let x = rng_next(rng);
    return vec2f(x, rng_next(rng));
}

// Duff et al. 2017, "Building an Orthonormal Basis, Revisited": tangent and bitangent of n.
fn orthonormal_basis(n: vec3f) -> mat3x3f {
    let s = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    return mat3x3f(vec3f(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
                   vec3f(b, s + n.y * n.y * a, -n.y), n);
}

// Malley's method: a cosine-distributed direction about n (pdf cos / pi).
fn sample_cosine_hemisphere(n: vec3f, u: vec2f) -> vec3f {
    let r = sqrt(u.x);
    let phi = TWO_PI * u.y;
    let local = vec3f(r * cos(phi), r * sin(phi), sqrt(max(1.0 - u.x, 0.0)));
    return normalize(orthonormal_basis(n) * local);
}

// A uniform direction in the cone of half-angle acos(cos_max) about axis (pdf 1 / solid angle).
fn sample_cone(axis: vec3f, cos_max: f32, u: vec2f) -> vec3f {
    let cos_theta = 1.0 - u.x * (1.0 - cos_max);
    let sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    let phi = TWO_PI * u.y;
    return normalize(orthonormal_basis(axis)
        * vec3f(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta));
}

// A uniform point of the unit disk (Shirley & Chiu 1997 concentric map).
fn sample_disk(u: vec2f) -> vec2f {
    let o = 2.0 * u - 1.0;
    if (o.x == 0.0 && o.y == 0.0) {
        return vec2f(0.0);
    }
    if (abs(o.x) > abs(o.y)) {
        let phi = PI / 4.0 * (o.y / o.x);
        return o.x * vec2f(cos(phi), sin(phi));
    }
    let phi = PI / 2.0 - PI / 4.0 * (o.x / o.y);
    return o.y * vec2f(cos(phi), sin(phi));
}

// Heitz 2018, "Sampling the GGX Distribution of Visible Normals", listing 1: a half vector of
// the visible GGX normals for view V, in the frame `basis` (z = the normal), roughness a.
fn sample_ggx_vndf(basis: mat3x3f, V: vec3f, a: f32, u: vec2f) -> vec3f {
    let Vl = transpose(basis) * V;
    let Vh = normalize(vec3f(a * Vl.x, a * Vl.y, Vl.z));
    let lensq = Vh.x * Vh.x + Vh.y * Vh.y;
    let T1 = select(vec3f(1.0, 0.0, 0.0), vec3f(-Vh.y, Vh.x, 0.0) * inverseSqrt(lensq),
                    lensq > 0.0);
    let T2 = cross(Vh, T1);
    let r = sqrt(u.x);
    let phi = TWO_PI * u.y;
    let t1 = r * cos(phi);
    let s = 0.5 * (1.0 + Vh.z);
    let t2 = (1.0 - s) * sqrt(max(1.0 - t1 * t1, 0.0)) + s * r * sin(phi);
    let Nh = t1 * T1 + t2 * T2 + sqrt(max(0.0, 1.0 - t1 * t1 - t2 * t2)) * Vh;
    let Hl = normalize(vec3f(a * Nh.x, a * Nh.y, max(0.0, Nh.z)));
    return basis * Hl;
}

// Smith G1 of GGX for the height-correlated model's lambda (Heitz 2014, eq. 72).
fn G1_GGX(NoX: f32, a: f32) -> f32 {
    let a2 = a * a;
    return 2.0 * NoX / (NoX + sqrt(a2 + (1.0 - a2) * NoX * NoX));
}

// Solid-angle pdf of sample_ggx_vndf's reflected direction: G1(V) D(H) / (4 NoV).
fn ggx_vndf_pdf(NoV: f32, NoH: f32, a: f32) -> f32 {
    return G1_GGX(NoV, a) * D_GGX(NoH, a) / (4.0 * max(NoV, 1e-6));
}
