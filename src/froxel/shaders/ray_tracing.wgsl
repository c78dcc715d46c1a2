// Rays against the scene's two-level BVH (render/scene_gpu/bvh.py): a top-level BVH over the
// instances (world space), and per primitive a bottom-level BVH over its triangles (object
// space; the ray is taken into the instance's frame, where t stays the same). Stack-based
// traversal of binary nodes that hold both children's boxes; watertight ray-triangle tests;
// alpha-MASK materials are tested at every candidate hit (any-hit), so cut-outs let rays by.

const RAY_FAR: f32 = 3.0e38;

struct RayHit {
    t: f32,         // RAY_FAR: no hit
    instance: u32,  // BVH_NONE: no hit
    triangle: u32,  // index of the triangle in its primitive
    bary: vec3f,    // barycentric weights of the corners p0, p1, p2
}

// The per-ray constants of Woop, Benthin & Wald 2013, "Watertight Ray/Triangle Intersection":
// the axis of largest direction component becomes z, and a shear maps the ray onto +z.
struct WatertightRay {
    origin: vec3f,
    k: vec3u,      // kx, ky, kz
    shear: vec3f,  // Sx, Sy, Sz
}

fn watertight_ray(origin: vec3f, direction: vec3f) -> WatertightRay {
    let a = abs(direction);
    var kz = 2u;
    if (a.x > a.y && a.x > a.z) {
        kz = 0u;
    } else if (a.y > a.z) {
        kz = 1u;
    }
    var kx = (kz + 1u) % 3u;
    var ky = (kx + 1u) % 3u;
    if (direction[kz] < 0.0) {  // keep the winding
        let swap = kx;
        kx = ky;
        ky = swap;
    }
    let dz = direction[kz];
    return WatertightRay(origin, vec3u(kx, ky, kz),
                         vec3f(direction[kx] / dz, direction[ky] / dz, 1.0 / dz));
}

// Woop et al. 2013, fig. 3 (without the double-precision retest of exact edge hits, which
// WGSL cannot do: an edge is then shared by both triangles, never by neither). Returns
// (t, b0, b1, b2), t < 0 for no hit.
fn intersect_triangle(r: WatertightRay, p0: vec3f, p1: vec3f, p2: vec3f) -> vec4f {
    let A = p0 - r.origin;
    let B = p1 - r.origin;
    let C = p2 - r.origin;
    let kx = r.k.x;
    let ky = r.k.y;
    let kz = r.k.z;
    let Ax = A[kx] - r.shear.x * A[kz];
    let Ay = A[ky] - r.shear.y * A[kz];
    let Bx = B[kx] - r.shear.x * B[kz];
    let By = B[ky] - r.shear.y * B[kz];
    let Cx = C[kx] - r.shear.x * C[kz];
    let Cy = C[ky] - r.shear.y * C[kz];
    let U = Cx * By - Cy * Bx;
    let V = Ax * Cy - Ay * Cx;
    let W = Bx * Ay - By * Ax;
    if ((U < 0.0 || V < 0.0 || W < 0.0) && (U > 0.0 || V > 0.0 || W > 0.0)) {
        return vec4f(-1.0);
    }
    let det = U + V + W;
    if (det == 0.0) {
        return vec4f(-1.0);
    }
    let T = U * (r.shear.z * A[kz]) + V * (r.shear.z * B[kz]) + W * (r.shear.z * C[kz]);
    let inv = 1.0 / det;
    return vec4f(T * inv, U * inv, V * inv, W * inv);
}

// Entry distance of a ray into a box, or RAY_FAR when it misses within [0, t_max]
// (Williams et al. 2005, "An Efficient and Robust Ray-Box Intersection Algorithm").
fn ray_box(lo: vec3f, hi: vec3f, origin: vec3f, inv_dir: vec3f, t_max: f32) -> f32 {
    let t0 = (lo - origin) * inv_dir;
    let t1 = (hi - origin) * inv_dir;
    let near = min(t0, t1);
    let far = max(t0, t1);
    let t_in = max(max(near.x, near.y), max(near.z, 0.0));
    let t_out = min(min(far.x, far.y), min(far.z, t_max));
    return select(RAY_FAR, t_in, t_in <= t_out);
}

fn safe_inverse(d: vec3f) -> vec3f {
    let tiny = select(vec3f(1e-30), vec3f(-1e-30), d < vec3f(0.0));
    return 1.0 / select(d, tiny, abs(d) < vec3f(1e-30));
}

// Whether an alpha-MASK material cuts the surface away at this point of a triangle. Texture
// detail is taken at the finest mip (zero gradients).
fn masked_out(instance: u32, triangle: u32, bary: vec3f) -> bool {
    let inst = instances[instance];
    if ((inst.flags & INSTANCE_MASKED) == 0u) {
        return false;
    }
    let m = materials[inst.material];
    let t = instance_triangle(instance, triangle);
    let a = triangle_attributes(instance, t, bary, true);
    let g = UvGradients(vec2f(0.0), vec2f(0.0), vec2f(0.0), vec2f(0.0));
    return material_base_color(m, a, g).a < m.alpha_cutoff;
}

// The object-space ray of an instance: model^-1 = transpose of the normal matrix's 3x3.
fn object_ray(instance: u32, origin: vec3f, direction: vec3f) -> Ray {
    let inst = instances[instance];
    let n = inst.normal_matrix;
    let to_object = transpose(mat3x3f(n[0].xyz, n[1].xyz, n[2].xyz));
    return Ray(to_object * (origin - inst.model[3].xyz), to_object * direction);
}

// Closest hit (any_hit false) or the first hit found (any_hit true) within (0, t_max) in
// one instance's bottom-level BVH; `best` carries the closest hit so far.
fn trace_instance(instance: u32, origin: vec3f, direction: vec3f, any_hit: bool,
                  best: ptr<function, RayHit>) -> bool {
    let root = bvh_instances[instance];
    if (root == BVH_NONE) {
        return false;
    }
    let r = object_ray(instance, origin, direction);
    let w = watertight_ray(r.origin, r.direction);
    let inv_dir = safe_inverse(r.direction);
    var stack: array<u32, BVH_STACK_SIZE>;
    var depth = 1u;
    stack[0] = root;
    while (depth > 0u) {
        depth -= 1u;
        let node = bvh_nodes[stack[depth]];
        var children = array<u32, 2>(node.child_a, node.child_b);
        let t_a = ray_box(node.lo_a, node.hi_a, r.origin, inv_dir, (*best).t);
        let t_b = select(ray_box(node.lo_b, node.hi_b, r.origin, inv_dir, (*best).t), RAY_FAR,
                         node.child_b == BVH_NONE);
        var entry = array<f32, 2>(t_a, t_b);
        // Near child last on the stack, so it is visited first.
        let first = select(0u, 1u, t_b > t_a);
        for (var c = 0u; c < 2u; c++) {
            let which = select(1u - first, first, c == 0u);
            if (entry[which] >= RAY_FAR) {
                continue;
            }
            let child = children[which];
            if ((child & BVH_LEAF) == 0u) {
                if (depth < BVH_STACK_SIZE) {
                    stack[depth] = child;
                    depth += 1u;
                }
                continue;
            }
            let tri = bvh_triangles[child & ~BVH_LEAF];
            let h = intersect_triangle(w, tri.p0, tri.p1, tri.p2);
            if (h.x > 0.0 && h.x < (*best).t && !masked_out(instance, tri.triangle, h.yzw)) {
                *best = RayHit(h.x, instance, tri.triangle, h.yzw);
                if (any_hit) {
                    return true;
                }
            }
        }
    }
    return false;
}

fn trace_ray(origin: vec3f, direction: vec3f, t_max: f32, any_hit: bool) -> RayHit {
    var best = RayHit(t_max, BVH_NONE, 0u, vec3f(0.0));
    if (frame.instance_count == 0u) {
        return best;
    }
    let inv_dir = safe_inverse(direction);
    var stack: array<u32, BVH_STACK_SIZE>;
    var depth = 0u;
    // The root's two children; a single instance's root has child_b = BVH_NONE.
    var next = 0u;
    loop {
        let node = tlas_nodes[next];
        var children = array<u32, 2>(node.child_a, node.child_b);
        var entry = array<f32, 2>(
            ray_box(node.lo_a, node.hi_a, origin, inv_dir, best.t),
            select(ray_box(node.lo_b, node.hi_b, origin, inv_dir, best.t), RAY_FAR,
                   node.child_b == BVH_NONE));
        let first = select(0u, 1u, entry[1] > entry[0]);
        for (var c = 0u; c < 2u; c++) {
            let which = select(1u - first, first, c == 0u);
            if (entry[which] >= RAY_FAR) {
                continue;
            }
            let child = children[which];
            if ((child & BVH_LEAF) == 0u) {
                if (depth < BVH_STACK_SIZE) {
                    stack[depth] = child;
                    depth += 1u;
                }
            } else if (trace_instance(child & ~BVH_LEAF, origin, direction, any_hit, &best)) {
                return best;
            }
        }
        if (depth == 0u) {
            break;
        }
        depth -= 1u;
        next = stack[depth];
    }
    return best;
}

// The closest surface along a ray within (0, t_max).
fn trace_closest(origin: vec3f, direction: vec3f, t_max: f32) -> RayHit {
    return trace_ray(origin, direction, t_max, false);
}

// Whether any surface lies along a ray within (0, t_max) (shadow and occlusion rays).
fn trace_occluded(origin: vec3f, direction: vec3f, t_max: f32) -> bool {
    return trace_ray(origin, direction, t_max, true).instance != BVH_NONE;
}

// Wachter & Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray
// Tracing Gems, ch. 6): a hit point moved off its surface along the geometric normal n (to
// the side rays leave from) by a few ulps of its coordinates, in integer steps far from the
// origin and by a fixed float near it.
fn offset_ray_origin(p: vec3f, n: vec3f) -> vec3f {
    let int_scale = 256.0;
    let float_scale = 1.0 / 65536.0;
    let origin = 1.0 / 32.0;
    let of_i = vec3i(int_scale * n);
    let p_i = vec3f(
        bitcast<f32>(bitcast<i32>(p.x) + select(of_i.x, -of_i.x, p.x < 0.0)),
        bitcast<f32>(bitcast<i32>(p.y) + select(of_i.y, -of_i.y, p.y < 0.0)),
        bitcast<f32>(bitcast<i32>(p.z) + select(of_i.z, -of_i.z, p.z < 0.0)));
    return select(p_i, p + float_scale * n, abs(p) < vec3f(origin));
}

// The unit geometric normal of a world triangle (counter-clockwise front).
fn triangle_normal(t: WorldTriangle) -> vec3f {
    return normalize(cross(t.p1 - t.p0, t.p2 - t.p0));
}

// Akenine-Moller et al. 2019, "Texture Level of Detail Strategies for Real-Time Ray Tracing"
// (Ray Tracing Gems, ch. 20), ray cones: a cone of width `width` at the hit covers width /
// |cos| of the surface, and the triangle's texel density (UV area per world area) turns that
// into isotropic UV gradients for textureSampleGrad. Secondary rays filter textures with it.
fn cone_uv_gradients(t: WorldTriangle, width: f32, direction: vec3f) -> UvGradients {
    let a0 = vertex_attributes[t.v0];
    let a1 = vertex_attributes[t.v1];
    let a2 = vertex_attributes[t.v2];
    let n = cross(t.p1 - t.p0, t.p2 - t.p0);
    let world_area = max(length(n), 1e-30);
    let footprint = width / max(abs(dot(n / world_area, direction)), 0.1);
    let d0 = vec2f(a1.uv0[0] - a0.uv0[0], a1.uv0[1] - a0.uv0[1]);
    let e0 = vec2f(a2.uv0[0] - a0.uv0[0], a2.uv0[1] - a0.uv0[1]);
    let d1 = vec2f(a1.uv1[0] - a0.uv1[0], a1.uv1[1] - a0.uv1[1]);
    let e1 = vec2f(a2.uv1[0] - a0.uv1[0], a2.uv1[1] - a0.uv1[1]);
    let g0 = footprint * sqrt(abs(d0.x * e0.y - d0.y * e0.x) / world_area);
    let g1 = footprint * sqrt(abs(d1.x * e1.y - d1.y * e1.x) / world_area);
    return UvGradients(vec2f(g0, 0.0), vec2f(0.0, g0), vec2f(g1, 0.0), vec2f(0.0, g1));
}
