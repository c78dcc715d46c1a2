// The compute rasteriser (render/passes/instance_cull.py with raster "compute"), in the style
// of Nanite's software raster (Karis 2021, "Nanite: A Deep Dive"): a workgroup per chunk of 64
// triangles of a surviving instance, a thread per triangle, each pixel's nearest surface kept
// by a 64-bit atomic maximum of depth | id (visibility_ids.wgsl). A triangle wider or taller
// than SMALL_TRIANGLE_PIXELS is binned into the 16x16-pixel tiles its bounds cover, and
// cs_raster_tiles rasterises each (triangle, tile) with a workgroup, a thread per pixel: on
// GPUs whose raster fill is slow, large triangles stay in compute too. Triangles compute does
// not take (crossing the near or far plane, alpha-tested, or beyond the tile list's capacity)
// are appended to a list that hardware raster draws into the same buffer (raster_list.wgsl).
//
// Coverage follows the rules raster hardware follows: vertices snapped to 1/256 pixel,
// integer edge functions (exact, so a shared edge is covered once), samples at pixel centres,
// the top-left rule in framebuffer space (y down); depth interpolated linearly in screen space.

override RASTER_PHASE: u32 = 0u;  // which phase's chunks, tiles and list (two-phase culling)
// Large triangles to the hardware list instead of the tiles (raster "hybrid": Nanite's split,
// for GPUs whose raster fill is fast).
override LARGE_TO_HARDWARE: bool = false;

const SUBPIXELS: f32 = 256.0;
const SMALL_TRIANGLE_PIXELS: i32 = 32;
const HALF_PIXEL: i32 = 128;
const RASTER_TILE: u32 = 16u;
const NO_TILE: u32 = 0xffffffffu;  // a tile-list entry left empty (its triangle went to hardware)
const LIST_RECORD_WORDS: u32 = 4u;  // DrawIndirect: vertex_count, instance_count, first_vertex, first_instance

// A triangle on screen: vertices in 1/256 pixel, wound to a positive area, with their depths.
struct ScreenTriangle {
    s0: vec2i,
    s1: vec2i,
    s2: vec2i,
    z: vec3f,
    first: vec2i,  // pixels whose centres its bounds hold, clamped to the image
    last: vec2i,
    // 0: draw it here; 1: nothing to draw (off screen, back-facing, no area); 2: the
    // hardware list (near or far plane, alpha test, far off screen)
    route: u32,
}

const DRAW_HERE: u32 = 0u;
const DRAW_NOTHING: u32 = 1u;
const DRAW_BY_HARDWARE: u32 = 2u;

fn edge(a: vec2i, b: vec2i, p: vec2i) -> i32 {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// The same, exact for the coordinates of large triangles (2^23 subpixels).
fn edge64(a: vec2i, b: vec2i, p: vec2i) -> i64 {
    return i64(b.x - a.x) * i64(p.y - a.y) - i64(b.y - a.y) * i64(p.x - a.x);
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

// Triangle `triangle` of instance `instance` as the bound view rasterises it (cs_raster and
// cs_raster_tiles both call this: the same inputs give the same snapped vertices).
fn screen_triangle(instance: u32, triangle: u32) -> ScreenTriangle {
    var out: ScreenTriangle;
    out.route = DRAW_NOTHING;
    let inst = instances[instance];
    let t = instance_triangle(instance, triangle);
    if ((inst.flags & INSTANCE_DOUBLE_SIDED) == 0u && !triangle_faces_view(instance, t)) {
        return out;
    }
    let c0 = view.view_proj * vec4f(t.p0, 1.0);
    let c1 = view.view_proj * vec4f(t.p1, 1.0);
    let c2 = view.view_proj * vec4f(t.p2, 1.0);
    // Wholly outside one side plane: nothing to draw.
    if ((c0.x > c0.w && c1.x > c1.w && c2.x > c2.w) || (c0.x < -c0.w && c1.x < -c1.w && c2.x < -c2.w)
        || (c0.y > c0.w && c1.y > c1.w && c2.y > c2.w)
        || (c0.y < -c0.w && c1.y < -c1.w && c2.y < -c2.w)) {
        return out;
    }
    // Near or far plane crossed (hardware clips), or an alpha test: the hardware list.
    let near = c0.z > c0.w || c1.z > c1.w || c2.z > c2.w;
    let far = c0.z < 0.0 || c1.z < 0.0 || c2.z < 0.0;
    let masked = (inst.flags & INSTANCE_MASKED) != 0u;
    out.route = DRAW_BY_HARDWARE;
    if (near || far || masked || min(c0.w, min(c1.w, c2.w)) <= 0.0) {
        return out;
    }
    let n0 = c0.xyz / c0.w;
    let n1 = c1.xyz / c1.w;
    let n2 = c2.xyz / c2.w;
    // Far off screen (snapped coordinates would overflow): the hardware list.
    if (max(max(abs(n0.x), abs(n0.y)), max(max(abs(n1.x), abs(n1.y)), max(abs(n2.x), abs(n2.y))))
        > 16.0) {
        return out;
    }
    let size = view.viewport.xy;
    let scale = vec2f(0.5, -0.5) * size * SUBPIXELS;
    let offset = 0.5 * size * SUBPIXELS;
    out.s0 = vec2i(round(n0.xy * scale + offset));
    out.s1 = vec2i(round(n1.xy * scale + offset));
    out.s2 = vec2i(round(n2.xy * scale + offset));
    out.z = vec3f(n0.z, n1.z, n2.z);
    let area = edge64(out.s0, out.s1, out.s2);
    out.route = DRAW_NOTHING;
    if (area == 0) {
        return out;
    }
    if (area < 0) {  // wound the other way on screen: swap to a positive area
        let s = out.s1;
        out.s1 = out.s2;
        out.s2 = s;
        out.z = out.z.xzy;
    }
    let lo = min(out.s0, min(out.s1, out.s2));
    let hi = max(out.s0, max(out.s1, out.s2));
    out.first = max(vec2i(ceil((vec2f(lo) - f32(HALF_PIXEL)) / SUBPIXELS)), vec2i(0));
    out.last = min(vec2i(floor((vec2f(hi) - f32(HALF_PIXEL)) / SUBPIXELS)), vec2i(size) - 1);
    if (any(out.first > out.last)) {
        return out;  // no pixel centre inside its bounds
    }
    out.route = DRAW_HERE;
    return out;
}

fn is_small(t: ScreenTriangle) -> bool {
    let lo = min(t.s0, min(t.s1, t.s2));
    let hi = max(t.s0, max(t.s1, t.s2));
    return all(hi - lo <= vec2i(SMALL_TRIANGLE_PIXELS * i32(SUBPIXELS)));
}

// The tiles of a large triangle's bounds into the tile list; false when they do not fit
// (entries it got within the list are marked empty and hardware draws the triangle).
fn append_tiles(id: u32, t: ScreenTriangle) -> bool {
    let t0 = vec2u(t.first) / RASTER_TILE;
    let t1 = vec2u(t.last) / RASTER_TILE;
    let span = t1 - t0 + 1u;
    let n = span.x * span.y;
    let base = select(0u, atomicLoad(&raster_tile_counts[0]), RASTER_PHASE == 1u);
    let at = base + atomicAdd(&raster_tile_counts[RASTER_PHASE], n);
    let capacity = arrayLength(&raster_tiles);
    if (at + n > capacity) {
        for (var k = at; k < min(at + n, capacity); k++) {
            raster_tiles[k] = vec2u(NO_TILE, 0u);
        }
        return false;
    }
    for (var k = 0u; k < n; k++) {
        let tile = t0 + vec2u(k % span.x, k / span.x);
        raster_tiles[at + k] = vec2u(id, tile.x | (tile.y << 16u));
    }
    return true;
}

// One covered pixel: the triangle's depth there, kept if it is the nearest so far.
fn rasterise_pixel(t: ScreenTriangle, id: u32, x: i32, y: i32, e: vec3f, inv_area: f32) {
    let depth = (e.x * t.z.x + e.y * t.z.y + e.z * t.z.z) * inv_area;
    atomicMax(&vis64[u32(y) * u32(view.viewport.x) + u32(x)], pack_visibility(depth, id));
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
    let t = screen_triangle(instance, triangle);
    if (t.route == DRAW_BY_HARDWARE) {
        append_to_list(id);
        return;
    }
    if (t.route == DRAW_NOTHING) {
        return;
    }
    if (!is_small(t)) {
        if (LARGE_TO_HARDWARE || !append_tiles(id, t)) {
            append_to_list(id);
        }
        return;
    }
    let b = vec3i(edge_bias(t.s1, t.s2), edge_bias(t.s2, t.s0), edge_bias(t.s0, t.s1));
    let inv_area = 1.0 / f32(edge(t.s0, t.s1, t.s2));
    for (var y = t.first.y; y <= t.last.y; y++) {
        for (var x = t.first.x; x <= t.last.x; x++) {
            let p = vec2i(x, y) * i32(SUBPIXELS) + HALF_PIXEL;
            let e = vec3i(edge(t.s1, t.s2, p), edge(t.s2, t.s0, p), edge(t.s0, t.s1, p));
            if (all(e + b >= vec3i(0))) {
                rasterise_pixel(t, id, x, y, vec3f(e), inv_area);
            }
        }
    }
}

// One (large triangle, tile) of the tile list per workgroup, a thread per pixel.
var<workgroup> tile_triangle: ScreenTriangle;
var<workgroup> tile_id: u32;
var<workgroup> tile_origin: vec2u;

@compute @workgroup_size(16, 16)
fn cs_raster_tiles(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u,
                   @builtin(local_invocation_index) lane: u32) {
    if (lane == 0u) {
        tile_triangle.route = DRAW_NOTHING;
        let capacity = arrayLength(&raster_tiles);
        let base = select(0u, min(atomicLoad(&raster_tile_counts[0]), capacity), RASTER_PHASE == 1u);
        let count = min(atomicLoad(&raster_tile_counts[RASTER_PHASE]), capacity - base);
        let item = wg.x + wg.y * 65535u;
        if (item < count) {
            let entry = raster_tiles[base + item];
            if (entry.x != NO_TILE) {
                let instance = instance_of_id(entry.x);
                tile_triangle = screen_triangle(instance, entry.x - instances[instance].first_id);
                tile_id = entry.x;
                tile_origin = vec2u(entry.y & 0xffffu, entry.y >> 16u) * RASTER_TILE;
            }
        }
    }
    // Uniform across the workgroup (and a barrier): the whole workgroup draws or leaves.
    let route = workgroupUniformLoad(&tile_triangle.route);
    if (route != DRAW_HERE) {
        return;
    }
    let t = tile_triangle;
    let pixel = vec2i(tile_origin + lid.xy);
    if (any(pixel < t.first) || any(pixel > t.last)) {
        return;
    }
    let p = pixel * i32(SUBPIXELS) + HALF_PIXEL;
    let e0 = edge64(t.s1, t.s2, p);
    let e1 = edge64(t.s2, t.s0, p);
    let e2 = edge64(t.s0, t.s1, p);
    if (e0 + i64(edge_bias(t.s1, t.s2)) >= 0 && e1 + i64(edge_bias(t.s2, t.s0)) >= 0
        && e2 + i64(edge_bias(t.s0, t.s1)) >= 0) {
        let inv_area = 1.0 / f32(edge64(t.s0, t.s1, t.s2));
        rasterise_pixel(t, tile_id, pixel.x, pixel.y, vec3f(f32(e0), f32(e1), f32(e2)), inv_area);
    }
}
