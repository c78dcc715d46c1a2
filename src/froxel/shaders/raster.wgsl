// The compute rasteriser (render/passes/instance_cull.py with raster "compute"), in the style
// of Nanite's software raster (Karis 2021, "Nanite: A Deep Dive"): a workgroup per chunk of 64
// triangles of a surviving instance, a thread per triangle, each pixel's nearest surface kept
// by a 64-bit atomic maximum of depth | id (visibility_ids.wgsl). Triangles the compute path
// does not take (wider or taller than SMALL_TRIANGLE_PIXELS, crossing the near or far plane,
// alpha-tested) are appended to a list that hardware raster draws into the same buffer
// (vs_raster_list / fs_raster_list).
//
// Coverage follows the rules raster hardware follows: vertices snapped to 1/256 pixel,
// integer edge functions (exact, so a shared edge is covered once), samples at pixel centres,
// the top-left rule in framebuffer space (y down); depth interpolated linearly in screen space.

override RASTER_PHASE: u32 = 0u;  // which phase's chunks and list (two-phase culling)

const SUBPIXELS: f32 = 256.0;
const SMALL_TRIANGLE_PIXELS: i32 = 32;
const HALF_PIXEL: i32 = 128;
const LIST_RECORD_WORDS: u32 = 4u;  // DrawIndirect: vertex_count, instance_count, first_vertex, first_instance

fn edge(a: vec2i, b: vec2i, p: vec2i) -> i32 {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// Top-left rule for edge a -> b of a triangle of positive area (y down): a left edge goes up,
// a top edge is horizontal and goes right. Samples on other edges are outside.
fn edge_bias(a: vec2i, b: vec2i) -> i32 {
    let d = b - a;
    return select(-1, 0, d.y < 0 || (d.y == 0 && d.x > 0));
}

fn append_to_list(id: u32) {
    let record = RASTER_PHASE * LIST_RECORD_WORDS;
    let first = atomicLoad(&raster_list_args[record + 2u]) / 3u;
    let k = atomicAdd(&raster_list_args[record], 3u) / 3u;
    raster_list[first + k] = id;
}

// Whether the view sees the front of a world-space triangle (mesh pipelines' cull state).
fn triangle_faces_view(instance: u32, t: WorldTriangle) -> bool {
    var d = t.p0 - view.camera_position;
    if (view.orthographic != 0u) {
        d = -view.inv_view[2].xyz;
    }
    return faces_viewer(instance, t, d);
}

@compute @workgroup_size(64)
fn cs_raster(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) lane: u32) {
    let chunk = wg.x + wg.y * 65535u;
    let base = select(0u, atomicLoad(&raster_chunk_counts[0]), RASTER_PHASE == 1u);
    if (chunk >= atomicLoad(&raster_chunk_counts[RASTER_PHASE])) {
        return;
    }
    let entry = raster_chunks[base + chunk];
    let instance = entry.x;
    let triangle = entry.y + lane;
    let inst = instances[instance];
    if (triangle >= inst.index_count / 3u) {
        return;
    }
    let id = inst.first_id + triangle;
    let t = instance_triangle(instance, triangle);
    if ((inst.flags & INSTANCE_DOUBLE_SIDED) == 0u && !triangle_faces_view(instance, t)) {
        return;
    }
    let c0 = view.view_proj * vec4f(t.p0, 1.0);
    let c1 = view.view_proj * vec4f(t.p1, 1.0);
    let c2 = view.view_proj * vec4f(t.p2, 1.0);
    // Wholly outside one side plane: nothing to draw.
    if ((c0.x > c0.w && c1.x > c1.w && c2.x > c2.w) || (c0.x < -c0.w && c1.x < -c1.w && c2.x < -c2.w)
        || (c0.y > c0.w && c1.y > c1.w && c2.y > c2.w)
        || (c0.y < -c0.w && c1.y < -c1.w && c2.y < -c2.w)) {
        return;
    }
    // Near or far plane crossed (hardware clips), or an alpha test: the hardware list.
    let near = c0.z > c0.w || c1.z > c1.w || c2.z > c2.w;
    let far = c0.z < 0.0 || c1.z < 0.0 || c2.z < 0.0;
    let masked = (inst.flags & INSTANCE_MASKED) != 0u;
    if (near || far || masked || min(c0.w, min(c1.w, c2.w)) <= 0.0) {
        append_to_list(id);
        return;
    }
    let n0 = c0.xyz / c0.w;
    let n1 = c1.xyz / c1.w;
    let n2 = c2.xyz / c2.w;
    // Far off screen (snapped coordinates would overflow): the hardware list.
    if (max(max(abs(n0.x), abs(n0.y)), max(max(abs(n1.x), abs(n1.y)), max(abs(n2.x), abs(n2.y))))
        > 16.0) {
        append_to_list(id);
        return;
    }
    let size = view.viewport.xy;
    let scale = vec2f(0.5, -0.5) * size * SUBPIXELS;
    let offset = 0.5 * size * SUBPIXELS;
    var s0 = vec2i(round(n0.xy * scale + offset));
    var s1 = vec2i(round(n1.xy * scale + offset));
    var s2 = vec2i(round(n2.xy * scale + offset));
    var z0 = n0.z;
    var z1 = n1.z;
    var z2 = n2.z;
    let lo = min(s0, min(s1, s2));
    let hi = max(s0, max(s1, s2));
    if (any(hi - lo > vec2i(SMALL_TRIANGLE_PIXELS * i32(SUBPIXELS)))) {
        append_to_list(id);
        return;
    }
    var area = edge(s0, s1, s2);
    if (area == 0) {
        return;
    }
    if (area < 0) {  // wound the other way on screen: swap to a positive area
        let s = s1;
        s1 = s2;
        s2 = s;
        let z = z1;
        z1 = z2;
        z2 = z;
        area = -area;
    }
    let b0 = edge_bias(s1, s2);
    let b1 = edge_bias(s2, s0);
    let b2 = edge_bias(s0, s1);
    // Pixels whose centres lie in the bounding box, clamped to the image.
    let first = max(vec2i(ceil((vec2f(lo) - f32(HALF_PIXEL)) / SUBPIXELS)), vec2i(0));
    let last = min(vec2i(floor((vec2f(hi) - f32(HALF_PIXEL)) / SUBPIXELS)), vec2i(size) - 1);
    let width = u32(size.x);
    let inv_area = 1.0 / f32(area);
    for (var y = first.y; y <= last.y; y++) {
        for (var x = first.x; x <= last.x; x++) {
            let p = vec2i(x, y) * i32(SUBPIXELS) + HALF_PIXEL;
            let e0 = edge(s1, s2, p);
            let e1 = edge(s2, s0, p);
            let e2 = edge(s0, s1, p);
            if (e0 + b0 >= 0 && e1 + b1 >= 0 && e2 + b2 >= 0) {
                let depth = (f32(e0) * z0 + f32(e1) * z1 + f32(e2) * z2) * inv_area;
                atomicMax(&vis64[u32(y) * width + u32(x)], pack_visibility(depth, id));
            }
        }
    }
}
