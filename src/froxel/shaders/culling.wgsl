// Conservative light-vs-cell tests in view space (camera looks down -Z).

struct Plane {
    n: vec3f,
    d: f32,
}

// The plane through a, b, c, oriented so that `inside` is on its positive side.
fn plane_through(a: vec3f, b: vec3f, c: vec3f, inside: vec3f) -> Plane {
    let n = normalize(cross(b - a, c - a));
    var p = Plane(n, -dot(n, a));
    if (dot(p.n, inside) + p.d < 0.0) {
        p = Plane(-p.n, -p.d);
    }
    return p;
}

fn sphere_outside_plane(center: vec3f, radius: f32, p: Plane) -> bool {
    return dot(p.n, center) + p.d < -radius;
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

// A light's influence may reach the sphere (c, r) bounding a cell.
fn light_may_touch_sphere(light: LightBounds, c: vec3f, r: f32) -> bool {
    if (light.is_spot == 0u) {
        return true;
    }
    return cone_may_touch_sphere(light.center_vs, light.axis_vs, light.radius, light.cos_outer,
                                 light.sin_outer, c, r);
}

// View-space point on the ray through NDC (x, y) at view depth d (perspective or orthographic).
fn view_point_at_depth(ndc: vec2f, d: f32) -> vec3f {
    let pn = frame.inv_proj * vec4f(ndc, 1.0, 1.0);
    let pf = frame.inv_proj * vec4f(ndc, 0.5, 1.0);
    let a = pn.xyz / pn.w;
    let b = pf.xyz / pf.w;
    return a + (b - a) * ((d + a.z) / (a.z - b.z));
}

// NDC of a pixel-space point (y down).
fn ndc_from_pixel(p: vec2f) -> vec2f {
    return vec2f(p.x * frame.viewport.z * 2.0 - 1.0, 1.0 - p.y * frame.viewport.w * 2.0);
}
