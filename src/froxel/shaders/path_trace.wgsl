// The progressive path tracer (render/passes/path_trace.py): unidirectional paths from the
// camera through the scene's BVH, with the rasteriser's material evaluation (surface_at) and
// BRDF (brdf_cosine). At every surface: next-event estimation of one punctual light (chosen
// uniformly), one emissive triangle (chosen by power) and the environment (importance sampled
// from a luminance grid), the last two combined with BRDF sampling by multiple importance
// sampling (Veach 1997, power heuristic); Russian roulette after three bounces.
// Radiance is summed into `accumulation` (last frame's copy read back unless reset) and the
// average written to `radiance`, pre-exposed. docs/raytracing.md gives the estimators.

const ENV_CELLS: u32 = ENV_SAMPLING_WIDTH * ENV_SAMPLING_HEIGHT;
const ROULETTE_DEPTH: u32 = 3u;

fn luminance(c: vec3f) -> f32 {
    return dot(c, vec3f(0.2126, 0.7152, 0.0722));
}

// Veach 1997, "Robust Monte Carlo Methods for Light Transport Simulation", eq. 9.13 (beta 2).
fn power_heuristic(a: f32, b: f32) -> f32 {
    let a2 = a * a;
    return a2 / max(a2 + b * b, 1e-30);
}

// --- environment sampling ------------------------------------------------------------------
// A grid of ENV_SAMPLING_WIDTH azimuths x ENV_SAMPLING_HEIGHT bands of equal height in y (the
// environment's up axis), so every cell spans the same solid angle 4 pi / cells. Cell weights:
// mean luminance of 4 x 4 samples of the radiance map; env_cdf holds, per row, the running sum
// of its cells (conditional CDF, normalised), then the rows' running sum (marginal CDF), then
// each cell's probability.

fn env_cell_direction(col: f32, row: f32) -> vec3f {
    let phi = TWO_PI * col / f32(ENV_SAMPLING_WIDTH);
    let y = 1.0 - 2.0 * row / f32(ENV_SAMPLING_HEIGHT);
    let r = sqrt(max(1.0 - y * y, 0.0));
    return vec3f(r * sin(phi), y, -r * cos(phi));
}

// World direction from an environment-frame direction (the map turns about +Y).
fn env_to_world(d: vec3f) -> vec3f {
    let m = environment.rotation;
    return transpose(mat3x3f(m[0].xyz, m[1].xyz, m[2].xyz)) * d;
}

// Radiance the environment sends along -d (sun disk excluded: the sun is a light).
fn environment_radiance(d: vec3f) -> vec3f {
    if (environment.enabled == 0u) {
        return vec3f(0.0);
    }
    return sample_prefiltered(d, 0.0);
}

var<workgroup> env_rows: array<f32, ENV_SAMPLING_HEIGHT>;

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_env_distribution(@builtin(local_invocation_index) lane: u32) {
    for (var cell = lane; cell < ENV_CELLS; cell += BVH_WORKGROUP) {
        let col = f32(cell % ENV_SAMPLING_WIDTH);
        let row = f32(cell / ENV_SAMPLING_WIDTH);
        var sum = 0.0;
        for (var k = 0u; k < 16u; k++) {
            let o = (vec2f(f32(k % 4u), f32(k / 4u)) + 0.5) / 4.0;
            let d = env_to_world(env_cell_direction(col + o.x, row + o.y));
            sum += luminance(environment_radiance(d));
        }
        // A floor keeps every direction possible (black cells of a map still get some rays).
        env_cdf[cell] = sum / 16.0 + 1e-6;
    }
    workgroupBarrier();
    if (lane < ENV_SAMPLING_HEIGHT) {
        var running = 0.0;
        for (var c = 0u; c < ENV_SAMPLING_WIDTH; c++) {
            let i = lane * ENV_SAMPLING_WIDTH + c;
            env_cdf[2u * ENV_CELLS + ENV_SAMPLING_HEIGHT + i] = env_cdf[i];
            running += env_cdf[i];
            env_cdf[i] = running;
        }
        env_rows[lane] = running;
    }
    workgroupBarrier();
    if (lane == 0u) {
        var total = 0.0;
        for (var r = 0u; r < ENV_SAMPLING_HEIGHT; r++) {
            total += env_rows[r];
            env_cdf[ENV_CELLS + r] = total;
        }
        for (var r = 0u; r < ENV_SAMPLING_HEIGHT; r++) {
            env_cdf[ENV_CELLS + r] /= total;
        }
        env_rows[0] = total;
    }
    workgroupBarrier();
    for (var cell = lane; cell < ENV_CELLS; cell += BVH_WORKGROUP) {
        let row = cell / ENV_SAMPLING_WIDTH;
        let row_total = env_cdf[row * ENV_SAMPLING_WIDTH + ENV_SAMPLING_WIDTH - 1u];
        env_cdf[cell] /= row_total;
        let p = 2u * ENV_CELLS + ENV_SAMPLING_HEIGHT + cell;
        env_cdf[p] /= env_rows[0];
    }
}

// First index i of cdf[base + i], i < n, with u < cdf (binary search).
fn search_cdf(base: u32, n: u32, u: f32) -> u32 {
    var lo = 0u;
    var hi = n - 1u;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        if (u < env_cdf[base + mid]) {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

struct DirectionSample {
    L: vec3f,
    pdf: f32,  // solid angle
}

fn env_pdf(L: vec3f) -> f32 {
    let d = environment_direction(L);
    var phi = atan2(d.x, -d.z);
    if (phi < 0.0) {
        phi += TWO_PI;
    }
    let col = min(u32(phi / TWO_PI * f32(ENV_SAMPLING_WIDTH)), ENV_SAMPLING_WIDTH - 1u);
    let row = min(u32((1.0 - d.y) * 0.5 * f32(ENV_SAMPLING_HEIGHT)), ENV_SAMPLING_HEIGHT - 1u);
    let p = env_cdf[2u * ENV_CELLS + ENV_SAMPLING_HEIGHT + row * ENV_SAMPLING_WIDTH + col];
    return p * f32(ENV_CELLS) / (4.0 * PI);
}

fn sample_environment(u: vec2f, v: vec2f) -> DirectionSample {
    let row = search_cdf(ENV_CELLS, ENV_SAMPLING_HEIGHT, u.x);
    let col = search_cdf(row * ENV_SAMPLING_WIDTH, ENV_SAMPLING_WIDTH, u.y);
    let L = env_to_world(env_cell_direction(f32(col) + v.x, f32(row) + v.y));
    return DirectionSample(L, env_pdf(L));
}

// --- BRDF sampling -------------------------------------------------------------------------

// Probability of sampling the specular lobe: its Fresnel-weighted share of the albedo.
fn specular_probability(s: Surface, c: ShadingContext) -> f32 {
    let F0 = mix(dielectric_f0(s), s.base_color, s.metallic);
    let spec = luminance(F_Schlick_F90(c.NoV, F0, mix(s.specular, 1.0, s.metallic)));
    let diff = luminance(s.base_color) * (1.0 - s.metallic);
    if (spec <= 0.0) {
        return 0.0;
    }
    return spec / (spec + diff);
}

fn brdf_pdf(s: Surface, c: ShadingContext, p_spec: f32, L: vec3f) -> f32 {
    let NoL = dot(s.N, L);
    if (NoL <= 0.0) {
        return 0.0;
    }
    let a = c.roughness * c.roughness;  // the lobe brdf_cosine evaluates
    let H = normalize(s.V + L);
    let spec = ggx_vndf_pdf(c.NoV, saturate(dot(s.N, H)), a);
    return p_spec * spec + (1.0 - p_spec) * NoL * INV_PI;
}

fn sample_brdf(s: Surface, c: ShadingContext, p_spec: f32, rng: ptr<function, Rng>) -> vec3f {
    let u = rng_next2(rng);
    if (rng_next(rng) < p_spec) {
        let a = c.roughness * c.roughness;  // the lobe brdf_cosine evaluates
        let H = sample_ggx_vndf(orthonormal_basis(s.N), s.V, a, u);
        return reflect(-s.V, H);
    }
    return sample_cosine_hemisphere(s.N, u);
}

// --- emissive triangles ------------------------------------------------------------------

// Probability per unit area of choosing a point of an emissive surface (light sampling).
fn emissive_area_pdf(material: u32) -> f32 {
    if (params.emissive_count == 0u) {
        return 0.0;
    }
    return luminance(materials[material].emissive) / params.emissive_total;
}

fn pick_emissive(u: f32) -> u32 {
    var lo = 0u;
    var hi = params.emissive_count - 1u;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        if (u < emissive_triangles[mid].cdf) {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

// Whether a surface emits towards direction -d of a ray travelling along d.
fn emits_towards(instance: u32, t: WorldTriangle, d: vec3f) -> bool {
    return faces_viewer(instance, t, d)
        || (instances[instance].flags & INSTANCE_DOUBLE_SIDED) != 0u;
}

// --- paths ---------------------------------------------------------------------------------

fn occluded_towards(P: vec3f, Ng: vec3f, L: vec3f, distance: f32) -> bool {
    let n = select(-Ng, Ng, dot(Ng, L) >= 0.0);
    return trace_occluded(offset_ray_origin(P, n), L, distance);
}

// Direct light at a surface point by next-event estimation; `u_light` in [0, 1) picks the
// punctual light.
fn next_event(s: Surface, c: ShadingContext, Ng: vec3f, p_spec: f32, u_light: f32,
              rng: ptr<function, Rng>) -> vec3f {
    var L_out = vec3f(0.0);
    if (frame.light_count > 0u) {
        let i = min(u32(u_light * f32(frame.light_count)), frame.light_count - 1u);
        let light = lights[i];
        let lit = shade_light(s, c, light);
        if (max3(lit) > 0.0) {
            let r = shadow_ray(light, s.P, rng_next2(rng));
            let far = select(r.distance * (1.0 - 1e-4), RAY_FAR, r.distance >= RAY_FAR);
            if (!occluded_towards(s.P, Ng, r.direction, far)) {
                L_out += lit * f32(frame.light_count);
            }
        }
    }
    if (params.emissive_count > 0u) {
        let e = emissive_triangles[pick_emissive(rng_next(rng))];
        let t = instance_triangle(e.instance, e.triangle);
        let u = rng_next2(rng);
        let r = sqrt(u.x);
        let b = vec3f(1.0 - r, r * (1.0 - u.y), r * u.y);
        let P_light = t.p0 * b.x + t.p1 * b.y + t.p2 * b.z;
        let to_light = P_light - s.P;
        let d2 = dot(to_light, to_light);
        let L = to_light * inverseSqrt(max(d2, 1e-30));
        let cos_light = abs(dot(triangle_normal(t), L));
        let f = brdf_cosine(s, c, L);
        if (max3(f) > 0.0 && cos_light > 1e-6 && emits_towards(e.instance, t, L)) {
            let material = instances[e.instance].material;
            let pdf = emissive_area_pdf(material) * d2 / cos_light;
            let a = triangle_attributes(e.instance, t, b, faces_viewer(e.instance, t, L));
            let zero = UvGradients(vec2f(0.0), vec2f(0.0), vec2f(0.0), vec2f(0.0));
            let Le = surface_at(material, a, zero).emissive;
            if (max3(Le) > 0.0 && !occluded_towards(s.P, Ng, L, sqrt(d2) * (1.0 - 1e-4))) {
                let w = power_heuristic(pdf, brdf_pdf(s, c, p_spec, L));
                L_out += f * Le * (w / pdf);
            }
        }
    }
    if (environment.enabled != 0u) {
        let es = sample_environment(rng_next2(rng), rng_next2(rng));
        let f = brdf_cosine(s, c, es.L);
        if (max3(f) > 0.0 && !occluded_towards(s.P, Ng, es.L, RAY_FAR)) {
            let w = power_heuristic(es.pdf, brdf_pdf(s, c, p_spec, es.L));
            L_out += f * environment_radiance(es.L) * (w / es.pdf);
        }
    }
    return L_out;
}

struct PathResult {
    radiance: vec3f,
    alpha: f32,     // coverage: 0 where the camera ray shows a transparent background
    segments: u32,  // rays traced (for the rays-per-second statistics)
}

fn trace_path(pixel: vec2f, sample_index: u32, rng: ptr<function, Rng>) -> PathResult {
    var result = PathResult(vec3f(0.0), 1.0, 0u);
    let camera = pixel_ray(pixel + rng_next2(rng) - 0.5);
    var origin = camera.origin;
    var direction = camera.direction;
    var throughput = vec3f(1.0);
    var last_pdf = 0.0;  // BRDF pdf of the last bounce (0: the camera ray)
    var cone_width = 0.0;
    let cone_spread = 2.0 / (abs(view.proj[1][1]) * view.viewport.y);
    for (var depth = 0u; ; depth++) {
        let hit = trace_closest(origin, direction, RAY_FAR);
        result.segments += 1u;
        if (hit.instance == BVH_NONE) {
            if (depth == 0u) {
                if (environment.background == BACKGROUND_TRANSPARENT) {
                    result.alpha = 0.0;
                } else {
                    result.radiance = background_radiance(direction);
                }
            } else if (environment.enabled != 0u) {
                let w = power_heuristic(last_pdf, env_pdf(direction));
                result.radiance += throughput * environment_radiance(direction) * w;
            }
            break;
        }
        let t = instance_triangle(hit.instance, hit.triangle);
        let front = faces_viewer(hit.instance, t, direction);
        let a = triangle_attributes(hit.instance, t, hit.bary, front);
        let material = instances[hit.instance].material;
        var g: UvGradients;
        if (depth == 0u) {
            g = pixel_uv_gradients(t, pixel);  // exactly as raster filters the first surface
        } else {
            g = cone_uv_gradients(t, cone_width + cone_spread * hit.t, direction);
        }
        cone_width += cone_spread * hit.t;
        var s = surface_at(material, a, g);
        s.V = -direction;
        let Ng = triangle_normal(t);
        // Emission: seen directly, or found by the BRDF ray (weighed against light sampling).
        if (max3(s.emissive) > 0.0 && emits_towards(hit.instance, t, direction)) {
            var w = 1.0;
            if (depth > 0u) {
                let cos_light = abs(dot(Ng, direction));
                let light_pdf = emissive_area_pdf(material) * hit.t * hit.t / max(cos_light, 1e-6);
                w = power_heuristic(last_pdf, light_pdf);
            }
            result.radiance += throughput * s.emissive * w;
        }
        if (depth >= params.max_bounces) {
            break;
        }
        let c = shading_context(s);
        let p_spec = specular_probability(s, c);
        // The first surface's lights are stratified over the pixel's samples: sample k takes
        // light k mod count (one random number would leave some lights unsampled).
        var u_light = rng_next(rng);
        if (depth == 0u && frame.light_count > 0u) {
            u_light = (f32(sample_index % frame.light_count) + u_light) / f32(frame.light_count);
        }
        result.radiance += throughput * next_event(s, c, Ng, p_spec, u_light, rng);
        let L = sample_brdf(s, c, p_spec, rng);
        let pdf = brdf_pdf(s, c, p_spec, L);
        let f = brdf_cosine(s, c, L);
        if (pdf <= 0.0 || max3(f) <= 0.0 || dot(Ng, L) * dot(Ng, -direction) <= 0.0) {
            break;  // below the surface, or through it (light leaks at shading normals)
        }
        throughput *= f / pdf;
        last_pdf = pdf;
        if (depth + 1u >= ROULETTE_DEPTH) {
            let survive = min(max3(throughput), 0.95);
            if (rng_next(rng) >= survive) {
                break;
            }
            throughput /= survive;
        }
        origin = offset_ray_origin(s.P, select(-Ng, Ng, dot(Ng, L) >= 0.0));
        direction = L;
    }
    return result;
}

@compute @workgroup_size(8, 8)
fn cs_path_trace(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2u(view.viewport.xy);
    if (any(id.xy >= size)) {
        return;
    }
    var sum = vec4f(0.0);
    var segments = 0u;
    for (var k = 0u; k < params.samples; k++) {
        var rng = rng_seed(id.xy, params.sample_offset + k, params.seed);
        let r = trace_path(vec2f(id.xy) + 0.5, params.sample_offset + k, &rng);
        // A sample of NaN or infinite radiance (degenerate geometry) counts as black.
        let ok = all(r.radiance == r.radiance) && max3(abs(r.radiance)) < 3.0e38;
        sum += vec4f(select(vec3f(0.0), r.radiance, ok), r.alpha);
        segments += r.segments;
    }
    if (params.reset == 0u) {
        sum += textureLoad(accumulation_prev, vec2i(id.xy), 0);
    }
    textureStore(accumulation, vec2i(id.xy), sum);
    let count = f32(params.sample_offset + params.samples);
    let mean = sum / count;
    textureStore(radiance, vec2i(id.xy),
                 vec4f(min(mean.rgb * frame.exposure, vec3f(HALF_MAX)), mean.a));
    atomicAdd(&stats[0], segments);
}
