// The scene's triangles from compute passes: vertices from the vertex and index stores,
// transforms from the instance table, attributes interpolated by barycentric coordinates, and
// texture-coordinate gradients from the pixel footprint (ray differentials), so a compute pass
// can call surface_at() exactly as a fragment shader does (visibility buffer, ray tracing).

struct Ray {
    origin: vec3f,
    direction: vec3f,  // unit length
}

// World-space vertices of one triangle of an instance.
struct WorldTriangle {
    p0: vec3f,
    p1: vec3f,
    p2: vec3f,
    v0: u32,  // vertex-store indices of the corners
    v1: u32,
    v2: u32,
}

fn instance_triangle(instance: u32, triangle: u32) -> WorldTriangle {
    let inst = instances[instance];
    let base = inst.first_index + 3u * triangle;
    var t: WorldTriangle;
    t.v0 = vertex_indices[base] + inst.base_vertex;
    t.v1 = vertex_indices[base + 1u] + inst.base_vertex;
    t.v2 = vertex_indices[base + 2u] + inst.base_vertex;
    t.p0 = (inst.model * vec4f(vec3_of(vertex_positions[t.v0].position), 1.0)).xyz;
    t.p1 = (inst.model * vec4f(vec3_of(vertex_positions[t.v1].position), 1.0)).xyz;
    t.p2 = (inst.model * vec4f(vec3_of(vertex_positions[t.v2].position), 1.0)).xyz;
    return t;
}

// The ray through a pixel position (pixels, y down) of the bound view: from the near plane
// towards depth 0.5 (reversed Z; finite for infinite perspective and for orthographic views).
fn pixel_ray(pixel: vec2f) -> Ray {
    let uv = pixel * view.viewport.zw;
    let near = world_from_depth(1.0, uv);
    let mid = world_from_depth(0.5, uv);
    return Ray(near, normalize(mid - near));
}

// Where a ray meets the plane of a triangle (no bounds test): the ray differential of a
// neighbouring pixel lands here.
fn ray_plane_point(r: Ray, t: WorldTriangle) -> vec3f {
    let n = cross(t.p1 - t.p0, t.p2 - t.p0);
    let d = dot(r.direction, n);
    let s = select(dot(t.p0 - r.origin, n) / d, 0.0, abs(d) < 1e-30);
    return r.origin + s * r.direction;
}

// Barycentric coordinates (b0, b1, b2) of a point in the triangle's plane.
fn barycentrics(t: WorldTriangle, P: vec3f) -> vec3f {
    let e1 = t.p1 - t.p0;
    let e2 = t.p2 - t.p0;
    let d = P - t.p0;
    let d11 = dot(e1, e1);
    let d12 = dot(e1, e2);
    let d22 = dot(e2, e2);
    let det = d11 * d22 - d12 * d12;
    let b1 = (d22 * dot(d, e1) - d12 * dot(d, e2)) / det;
    let b2 = (d11 * dot(d, e2) - d12 * dot(d, e1)) / det;
    return vec3f(1.0 - b1 - b2, b1, b2);
}

fn interpolate2(a: array<f32, 2>, b: array<f32, 2>, c: array<f32, 2>, w: vec3f) -> vec2f {
    return vec2f(a[0], a[1]) * w.x + vec2f(b[0], b[1]) * w.y + vec2f(c[0], c[1]) * w.z;
}

fn interpolate3(a: array<f32, 3>, b: array<f32, 3>, c: array<f32, 3>, w: vec3f) -> vec3f {
    return vec3_of(a) * w.x + vec3_of(b) * w.y + vec3_of(c) * w.z;
}

fn interpolate4(a: array<f32, 4>, b: array<f32, 4>, c: array<f32, 4>, w: vec3f) -> vec4f {
    return vec4f(a[0], a[1], a[2], a[3]) * w.x + vec4f(b[0], b[1], b[2], b[3]) * w.y
        + vec4f(c[0], c[1], c[2], c[3]) * w.z;
}

// The attributes the vertex stage would pass (mesh.wgsl vs_mesh), interpolated at `bary`.
fn triangle_attributes(instance: u32, t: WorldTriangle, bary: vec3f,
                       front_facing: bool) -> SurfaceAttributes {
    let inst = instances[instance];
    let a0 = vertex_attributes[t.v0];
    let a1 = vertex_attributes[t.v1];
    let a2 = vertex_attributes[t.v2];
    let tangent = interpolate4(a0.tangent, a1.tangent, a2.tangent, bary);
    let mirrored = (inst.flags & INSTANCE_MIRRORED) != 0u;
    var a: SurfaceAttributes;
    a.P = t.p0 * bary.x + t.p1 * bary.y + t.p2 * bary.z;
    a.normal = (inst.normal_matrix
        * vec4f(interpolate3(a0.normal, a1.normal, a2.normal, bary), 0.0)).xyz;
    a.tangent = vec4f((inst.model * vec4f(tangent.xyz, 0.0)).xyz,
                      select(tangent.w, -tangent.w, mirrored));
    a.uv0 = interpolate2(a0.uv0, a1.uv0, a2.uv0, bary);
    a.uv1 = interpolate2(a0.uv1, a1.uv1, a2.uv1, bary);
    a.color = interpolate4(a0.color, a1.color, a2.color, bary);
    a.front_facing = front_facing;
    return a;
}

// Texture-coordinate change between barycentrics b and b + db.
fn uv_step(t: WorldTriangle, db: vec3f) -> UvGradients {
    let a0 = vertex_attributes[t.v0];
    let a1 = vertex_attributes[t.v1];
    let a2 = vertex_attributes[t.v2];
    return UvGradients(interpolate2(a0.uv0, a1.uv0, a2.uv0, db), vec2f(0.0),
                       interpolate2(a0.uv1, a1.uv1, a2.uv1, db), vec2f(0.0));
}

// Barycentric coordinates of the point of triangle t that the bound view shows at a pixel
// position (pixels, y down), perspective-correct, from the vertices' clip coordinates as the
// rasteriser sees them: the weights are proportional to the 2D homogeneous determinants of
// the other two vertices and the pixel (Olano & Greer 1997, "Triangle scan conversion using
// 2D homogeneous coordinates"). No world-space ray is formed, so the result keeps float
// precision far from the origin (a ray from near-plane points loses it with distance).
fn pixel_barycentrics(t: WorldTriangle, pixel: vec2f) -> vec3f {
    let h0 = (view.view_proj * vec4f(t.p0, 1.0)).xyw;
    let h1 = (view.view_proj * vec4f(t.p1, 1.0)).xyw;
    let h2 = (view.view_proj * vec4f(t.p2, 1.0)).xyw;
    let uv = pixel * view.viewport.zw;
    let q = vec3f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 1.0);
    let b = vec3f(dot(q, cross(h1, h2)), dot(q, cross(h2, h0)), dot(q, cross(h0, h1)));
    return b / (b.x + b.y + b.z);
}

// UV gradients per pixel step at a pixel of triangle t: Igehy 1999, "Tracing Ray
// Differentials": the rays of neighbouring pixels meet the triangle's plane (at the
// barycentrics pixel_barycentrics gives), and barycentric differences map to texture
// coordinates. The neighbours are those of the pixel's 2x2 quad, as
// a fragment shader's fine derivatives take them (helper invocations extend the triangle's
// plane the same way), so compute and raster passes filter textures alike.
fn pixel_uv_gradients(t: WorldTriangle, pixel: vec2f) -> UvGradients {
    let q = vec2u(pixel) & vec2u(1u);  // position in the quad
    let left = pixel - vec2f(f32(q.x), 0.0);
    let top = pixel - vec2f(0.0, f32(q.y));
    let bx = pixel_barycentrics(t, left + vec2f(1.0, 0.0)) - pixel_barycentrics(t, left);
    let by = pixel_barycentrics(t, top + vec2f(0.0, 1.0)) - pixel_barycentrics(t, top);
    let gx = uv_step(t, bx);
    let gy = uv_step(t, by);
    return UvGradients(gx.uv0_dx, gy.uv0_dx, gx.uv1_dx, gy.uv1_dx);
}

// Whether the view sees the front of a triangle along direction d: counter-clockwise in the
// instance's frame, clockwise when its transform mirrors (the raster pipelines' front_face).
fn faces_viewer(instance: u32, t: WorldTriangle, d: vec3f) -> bool {
    let ccw = dot(cross(t.p1 - t.p0, t.p2 - t.p0), d) < 0.0;
    let mirrored = (instances[instance].flags & INSTANCE_MIRRORED) != 0u;
    return ccw != mirrored;
}
