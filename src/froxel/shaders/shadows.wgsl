// Shadows of punctual lights: the shading library's one hook, shadow_visibility(), the
// visibility of light `light_index` from surface point P, which shade_light_shadowed()
// (shading.wgsl) multiplies into each light's contribution. SHADOW_MODE picks the method
// (render/passes/options.py): SHADOW_MODE_OFF (lit everywhere), SHADOW_MODE_MAPS (the light's
// views that the shadow-map pass rendered: render/shadows.py plans them, docs/shadows.md has
// the methods and biases) or SHADOW_MODE_RT (one shadow ray against the scene's BVH,
// ray_tracing.wgsl, docs/raytracing.md). Every technique calls it with the same arguments, so
// they give the same image.
//
// Ray-traced shadows are hard for point, spot and directional lights of no size, and soft
// for lights with a source radius: each evaluation aims at one point of the light's sphere
// (or of the sun's cone), chosen per pixel and frame, so penumbrae are sampled over frames.

override SHADOW_MODE: u32 = SHADOW_MODE_MAPS;

const GOLDEN_ANGLE: f32 = 2.39996323;
// Receiver-plane slopes are clamped at this many texels of depth bias per texel: tan(theta)
// of the light on the receiver, reached at NoL = 1/64; beyond, the light adds almost nothing.
const SHADOW_MAX_SLOPE: f32 = 64.0;

// Where one shadow view sees a receiver, biased, and the receiver plane's depth slope.
struct ShadowLookup {
    uv: vec2f,        // texture uv of the receiver in the view's tile
    depth: f32,       // its reversed-Z depth, biased towards the light
    slope: vec2f,     // depth change per texel step of the receiver plane (x right, y down)
    texel: f32,       // one texel in uv
    lo: vec2f,        // uv range of the tile's texel centres
    hi: vec2f,
    distance: f32,    // receiver's distance from the light's near plane (or eye), world units
    texel_world: f32, // world size of a texel at the receiver
}

fn view_depth_of(v: ShadowView, P: vec3f) -> f32 {
    let clip = v.view_proj * vec4f(P, 1.0);
    return clip.z / clip.w;
}

// World distance from the light's eye (perspective) or near plane (orthographic) of a
// reversed-Z depth: perspective views have an infinite far plane, depth = near / distance.
fn shadow_distance(v: ShadowView, depth: f32) -> f32 {
    if (v.orthographic != 0u) {
        return (1.0 - depth) * v.far;
    }
    return v.near / max(depth, 1e-20);
}

// The receiver P (shading normal N, unit vector L towards the light) in view v. Biases are in
// texels at the receiver: P moves normal_bias texels along N and depth_bias texels towards
// the light; the receiver plane through that point gives each filter tap its own reference
// depth (Isidoro 2006, "Shadow Mapping: GPU-based Tips and Techniques": receiver plane depth
// bias), from the plane's image in clip space (a projective map keeps planes planar).
fn shadow_lookup(sp: ShadowParams, v: ShadowView, P: vec3f, N: vec3f, L: vec3f) -> ShadowLookup {
    var out: ShadowLookup;
    let clip0 = v.view_proj * vec4f(P, 1.0);
    let w0 = select(clip0.w, 1.0, v.orthographic != 0u);
    out.texel_world = v.texel * w0;
    let Pb = P + (N * sp.normal_bias + L * sp.depth_bias) * out.texel_world;
    let clip = v.view_proj * vec4f(Pb, 1.0);
    let ndc = clip.xyz / clip.w;
    out.uv = v.rect.xy + (ndc.xy * vec2f(0.5, -0.5) + 0.5) * v.rect.zw;
    out.depth = ndc.z;
    out.texel = v.rect.z / v.resolution;
    out.lo = v.rect.xy + 0.5 * out.texel;
    out.hi = v.rect.xy + v.rect.zw - 0.5 * out.texel;
    out.distance = shadow_distance(v, ndc.z);
    // The plane (N, -N.Pb) in clip space is plane * inverse(view_proj); there
    // z_ndc = -(a x_ndc + b y_ndc + d) / c. One texel is 2 / resolution in NDC, and +y in
    // the texture is -y in NDC.
    let plane = vec4f(N, -dot(N, Pb)) * v.inv_view_proj;
    let step = 2.0 / v.resolution;
    var slope = vec2f(-plane.x, plane.y) / select(plane.z, 1e-20, abs(plane.z) < 1e-20) * step;
    // A texel of depth bias, in depth units, bounds the slope: at grazing light the plane
    // runs along the view rays, and the light's cosine hides what the clamp costs.
    let unit = abs(view_depth_of(v, Pb + L * out.texel_world) - ndc.z);
    slope = clamp(slope, vec2f(-SHADOW_MAX_SLOPE * unit), vec2f(SHADOW_MAX_SLOPE * unit));
    out.slope = slope;
    // The bilinear comparison reads texel centres up to a texel away in x and y.
    out.depth += abs(slope.x) + abs(slope.y);
    return out;
}

fn shadow_compare(v: ShadowView, uv: vec2f, depth: f32) -> f32 {
    if (v.texture == SHADOW_IN_CASCADES) {
        return textureSampleCompareLevel(shadow_cascades, shadow_sampler, uv, i32(v.layer), depth);
    }
    return textureSampleCompareLevel(shadow_atlas, shadow_sampler, uv, i32(v.layer), depth);
}

fn shadow_load(v: ShadowView, uv: vec2f) -> f32 {
    if (v.texture == SHADOW_IN_CASCADES) {
        let size = vec2f(textureDimensions(shadow_cascades));
        return textureLoad(shadow_cascades, vec2i(uv * size), i32(v.layer), 0);
    }
    let size = vec2f(textureDimensions(shadow_atlas));
    return textureLoad(shadow_atlas, vec2i(uv * size), i32(v.layer), 0);
}

// One bilinear comparison `offset` texels from the receiver, against the receiver plane there.
fn shadow_tap(v: ShadowView, s: ShadowLookup, offset: vec2f) -> f32 {
    let uv = clamp(s.uv + offset * s.texel, s.lo, s.hi);
    return shadow_compare(v, uv, s.depth + dot(s.slope, offset));
}

// Percentage-closer soft shadows (Fernando 2005, "Percentage-Closer Soft Shadows"): the mean
// depth of the blockers between the receiver and the light's disk sizes the penumbra, of
// radius r = radius (d_receiver - d_blocker) / d_blocker for a local light of that radius,
// and r = tan(angular radius) (d_receiver - d_blocker) for a directional one. Returns r in
// texels (at least the PCF kernel's, at most SHADOW_MAX_FILTER_TEXELS: the margin each shadow
// view keeps around its useful area), or -1 when no texel blocks: fully lit.
fn shadow_penumbra(sp: ShadowParams, v: ShadowView, s: ShadowLookup) -> f32 {
    let max_texels = f32(SHADOW_MAX_FILTER_TEXELS);
    var reach: f32;  // the light's disk seen from the receiver, at the light's near plane
    if (v.orthographic != 0u) {
        reach = sp.source_radius * s.distance;
    } else {
        reach = sp.source_radius * (s.distance - v.near) / v.near;
    }
    let search = clamp(reach / s.texel_world, 1.0, max_texels);
    let grid = SHADOW_BLOCKER_GRID;
    var blockers = 0.0;
    var blocker_depth = 0.0;
    for (var i = 0u; i < grid * grid; i++) {
        let cell = vec2f(f32(i % grid), f32(i / grid));
        let offset = (cell / f32(grid - 1u) * 2.0 - 1.0) * search;
        let d = shadow_load(v, clamp(s.uv + offset * s.texel, s.lo, s.hi));
        if (d > s.depth + dot(s.slope, offset)) {  // reversed Z: nearer the light
            blockers += 1.0;
            blocker_depth += d;
        }
    }
    if (blockers == 0.0) {
        return -1.0;
    }
    let d_blocker = shadow_distance(v, blocker_depth / blockers);
    var penumbra = sp.source_radius * max(s.distance - d_blocker, 0.0);
    if (v.orthographic == 0u) {
        penumbra /= max(d_blocker, 1e-20);
    }
    return clamp(penumbra / s.texel_world, f32(sp.kernel / 2u), max_texels);
}

// The filtered visibility in one view: percentage-closer filtering (Reeves et al. 1987) over
// a kernel x kernel grid of bilinear comparisons one texel apart, or, for a light with a
// source radius, over a Vogel disk of SHADOW_PCSS_TAPS taps as wide as its penumbra. One loop
// for both keeps a single copy of the taps in the shader.
fn shadow_view_visibility(sp: ShadowParams, v: ShadowView, P: vec3f, N: vec3f, L: vec3f) -> f32 {
    let s = shadow_lookup(sp, v, P, N, L);
    var taps = sp.kernel * sp.kernel;
    var radius = 0.0;
    if (sp.source_radius > 0.0) {
        radius = shadow_penumbra(sp, v, s);
        if (radius < 0.0) {
            return 1.0;
        }
        taps = SHADOW_PCSS_TAPS;
    }
    let h = f32(sp.kernel / 2u);
    var sum = 0.0;
    for (var i = 0u; i < taps; i++) {
        var offset = vec2f(f32(i % sp.kernel), f32(i / sp.kernel)) - h;
        if (radius > 0.0) {
            let a = f32(i) * GOLDEN_ANGLE;
            offset = radius * sqrt((f32(i) + 0.5) / f32(taps)) * vec2f(cos(a), sin(a));
        }
        sum += shadow_tap(v, s, offset);
    }
    return sum / f32(taps);
}

// Cascades: the first whose split lies beyond the camera's view depth of P; in the last
// `blend` part of a cascade's range the next one fades in (after the last: no shadow).
// Returns the cascade and the weight of the next one (x = -1 beyond the last).
fn shadow_cascade_at(sp: ShadowParams, P: vec3f) -> vec2f {
    let depth = -(view.view * vec4f(P, 1.0)).z;
    var begin = 0.0;
    for (var i = 0u; i < sp.view_count; i++) {
        let end = sp.splits[i];
        if (depth < end) {
            let t = (end - depth) / max((end - begin) * sp.blend, 1e-6);
            return vec2f(f32(i), 1.0 - saturate(t));
        }
        begin = end;
    }
    return vec2f(-1.0, 0.0);
}

// Which cube face (+X, -X, +Y, -Y, +Z, -Z) looks along direction d: its major axis.
fn cube_face(d: vec3f) -> u32 {
    let a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return select(1u, 0u, d.x > 0.0);
    }
    if (a.y >= a.z) {
        return select(3u, 2u, d.y > 0.0);
    }
    return select(5u, 4u, d.z > 0.0);
}

// --- ray-traced shadows ------------------------------------------------------------------

// A point of a light as seen from P: direction and distance of the shadow ray.
struct ShadowRay {
    direction: vec3f,
    distance: f32,
}

fn shadow_ray(light: Light, P: vec3f, u: vec2f) -> ShadowRay {
    if (light.kind == LIGHT_DIRECTIONAL) {
        var L = -light.direction;
        if (light.source_radius > 0.0) {
            L = sample_cone(L, cos(light.source_radius), u);
        }
        return ShadowRay(L, RAY_FAR);
    }
    var aim = light.position;
    if (light.source_radius > 0.0) {
        // A uniform point of the light's disk facing P (its silhouette).
        let axis = normalize(P - light.position);
        let d = sample_disk(u) * light.source_radius;
        let basis = orthonormal_basis(axis);
        aim += basis[0] * d.x + basis[1] * d.y;
    }
    let to_light = aim - P;
    let distance = length(to_light);
    return ShadowRay(to_light / max(distance, 1e-30), distance);
}

// Stratification of the soft-shadow samples: a pixel's sequence differs per light and frame.
fn shadow_random(light_index: u32, P: vec3f) -> vec2f {
    var rng = Rng(pcg_hash(bitcast<u32>(P.x) ^ pcg_hash(bitcast<u32>(P.y)
        ^ pcg_hash(bitcast<u32>(P.z) ^ pcg_hash(light_index ^ (frame.frame_index << 16u))))));
    return rng_next2(&rng);
}

fn ray_traced_visibility(light_index: u32, P: vec3f, N_geometric: vec3f) -> f32 {
    let light = lights[light_index];
    let r = shadow_ray(light, P, shadow_random(light_index, P));
    let n = select(-N_geometric, N_geometric, dot(N_geometric, r.direction) >= 0.0);
    let origin = offset_ray_origin(P, n);
    // Shorten the ray by a hair so that it does not hit the surface of the light itself.
    let t_max = select(r.distance * (1.0 - 1e-4), RAY_FAR, r.distance >= RAY_FAR);
    return select(1.0, 0.0, trace_occluded(origin, r.direction, t_max));
}

// The hook: the fraction of light `light_index` that reaches world point P, whose normal is N
// (the shading normal, which every technique has: the G-buffer keeps no other). 1 = unoccluded.
fn shadow_visibility(light_index: u32, P: vec3f, N: vec3f) -> f32 {
    if (SHADOW_MODE == SHADOW_MODE_RT) {
        return ray_traced_visibility(light_index, P, N);
    }
    if (SHADOW_MODE == SHADOW_MODE_MAPS) {
        return map_visibility(light_index, P, N);
    }
    return 1.0;
}

// Shadow maps: at most two views are read (a cascade and the next, where they blend), through
// one call. N is turned towards the light, so that light a transmissive surface lets through
// from behind is biased like light in front.
fn map_visibility(light_index: u32, P: vec3f, N_surface: vec3f) -> f32 {
    let light = lights[light_index];
    if (light.shadow == SHADOW_NONE) {
        return 1.0;
    }
    let sp = shadows[light.shadow];
    var first = sp.first_view;
    var weights = vec2f(1.0, 0.0);  // of view `first` and the one after it
    var L: vec3f;
    if (sp.kind == SHADOW_CASCADES) {
        L = -light.direction;
        let at = shadow_cascade_at(sp, P);
        if (at.x < 0.0) {
            return 1.0;
        }
        first += u32(at.x);
        weights = vec2f(1.0 - at.y, at.y);
        if (u32(at.x) + 1u >= sp.view_count) {
            weights.y = 0.0;  // the last cascade fades to no shadow
        }
    } else {
        let to_light = light.position - P;
        L = normalize(to_light);
        if (sp.kind == SHADOW_CUBE) {
            first += cube_face(-to_light);
        }
    }
    let N = select(-N_surface, N_surface, dot(N_surface, L) >= 0.0);
    var visibility = 1.0 - weights.x - weights.y;
    for (var k = 0u; k < 2u; k++) {
        if (weights[k] > 0.0) {
            visibility += weights[k] * shadow_view_visibility(sp, shadow_views[first + k], P, N, L);
        }
    }
    return visibility;
}
