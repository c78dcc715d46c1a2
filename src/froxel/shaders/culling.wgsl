// Conservative light-vs-cell tests in view space (camera looks down -Z).

// The plane (n, d) through a, b, c, oriented so that `inside` is on its positive side.
fn plane_through(a: vec3f, b: vec3f, c: vec3f, inside: vec3f) -> vec4f {
    let n = normalize(cross(b - a, c - a));
    var p = vec4f(n, -dot(n, a));
    if (dot(p.xyz, inside) + p.w < 0.0) {
        p = -p;
    }
    return p;
}

fn sphere_outside_plane(center: vec3f, radius: f32, p: vec4f) -> bool {
    return dot(p.xyz, center) + p.w < -radius;
}

// Arvo 1990, "A simple method for box-sphere intersection testing".
fn sphere_intersects_aabb(center: vec3f, radius: f32, lo: vec3f, hi: vec3f) -> bool {
    let q = clamp(center, lo, hi) - center;
    return dot(q, q) <= radius * radius;
}

// Wronski 2016, "Cull that cone!": may a spot light's cone (apex, unit axis, length, outer
// angle) touch the sphere (c, r)? False only when it certainly cannot.
fn cone_may_touch_sphere(apex: vec3f, axis: vec3f, length: f32, cos_a: f32, sin_a: f32,
                         c: vec3f, r: f32) -> bool {
    let v = c - apex;
    let v_len2 = dot(v, v);
    let v1 = dot(v, axis);
    let closest = cos_a * sqrt(max(v_len2 - v1 * v1, 0.0)) - v1 * sin_a;
    let angle_cull = closest > r;
    let front_cull = v1 > r + length;
    let back_cull = v1 < -r;
    return !(angle_cull || front_cull || back_cull);
}

// View-space point on the ray through NDC (x, y) at view depth d (perspective or orthographic).
fn view_point_at_depth(ndc: vec2f, d: f32) -> vec3f {
    let pn = view.inv_proj * vec4f(ndc, 1.0, 1.0);
    let pf = view.inv_proj * vec4f(ndc, 0.5, 1.0);
    let a = pn.xyz / pn.w;
    let b = pf.xyz / pf.w;
    return a + (b - a) * ((d + a.z) / (a.z - b.z));
}

// NDC of a pixel-space point (y down).
fn ndc_from_pixel(p: vec2f) -> vec2f {
    return vec2f(p.x * view.viewport.z * 2.0 - 1.0, 1.0 - p.y * view.viewport.w * 2.0);
}

fn pixel_from_ndc(ndc: vec2f) -> vec2f {
    return vec2f((ndc.x + 1.0) * 0.5 * view.viewport.x, (1.0 - ndc.y) * 0.5 * view.viewport.y);
}

// The side planes of the frustum through a pixel rectangle, built at two fixed depths so that
// orthographic views work too.
fn rect_planes(p0: vec2f, p1: vec2f) -> ColumnPlanes {
    let n00 = ndc_from_pixel(p0);
    let n11 = ndc_from_pixel(p1);
    let n01 = ndc_from_pixel(vec2f(p0.x, p1.y));
    let n10 = ndc_from_pixel(vec2f(p1.x, p0.y));
    let da = view.near;
    let db = view.near * 2.0 + 1.0;
    let inside = view_point_at_depth((n00 + n11) * 0.5, da);
    var c: ColumnPlanes;
    c.planes[0] = plane_through(view_point_at_depth(n00, da), view_point_at_depth(n01, da),
                                view_point_at_depth(n00, db), inside);
    c.planes[1] = plane_through(view_point_at_depth(n10, da), view_point_at_depth(n11, da),
                                view_point_at_depth(n10, db), inside);
    c.planes[2] = plane_through(view_point_at_depth(n00, da), view_point_at_depth(n10, da),
                                view_point_at_depth(n00, db), inside);
    c.planes[3] = plane_through(view_point_at_depth(n01, da), view_point_at_depth(n11, da),
                                view_point_at_depth(n01, db), inside);
    return c;
}

// View-space AABB of the part of a pixel rectangle's frustum between two view depths.
fn rect_slab_bounds(p0: vec2f, p1: vec2f, d0: f32, d1: f32) -> ClusterBounds {
    var lo = vec3f(3.0e38);
    var hi = vec3f(-3.0e38);
    for (var i = 0u; i < 4u; i++) {
        let px = vec2f(select(p0.x, p1.x, (i & 1u) != 0u), select(p0.y, p1.y, (i & 2u) != 0u));
        let ndc = ndc_from_pixel(px);
        lo = min(lo, min(view_point_at_depth(ndc, d0), view_point_at_depth(ndc, d1)));
        hi = max(hi, max(view_point_at_depth(ndc, d0), view_point_at_depth(ndc, d1)));
    }
    return ClusterBounds(lo, 0.0, hi, 0.0);
}

// An empty cell (a tile with no geometry) has an inverted box.
const EMPTY_CELL = ClusterBounds(vec3f(3.0e38), 0.0, vec3f(-3.0e38), 0.0);
