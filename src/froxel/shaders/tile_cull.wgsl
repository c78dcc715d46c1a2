// Tiled light culling (Andersson 2011, "DirectX 11 Rendering in Battlefield 3"): one 16x16
// workgroup per screen tile finds the tile's depth range, builds its frustum and tests every
// local light, lanes striding over the lights; the write pass places each lane's hits with a
// workgroup prefix sum, so lists are deterministic.

@group(1) @binding(0) var depth_texture: texture_depth_2d;
@group(1) @binding(1) var<storage, read> light_bounds: array<LightBounds>;

const TILE_LANES: u32 = TILE_SIZE * TILE_SIZE;

var<workgroup> depth_min_bits: atomic<u32>;
var<workgroup> depth_max_bits: atomic<u32>;
var<workgroup> lane_counts: array<u32, TILE_LANES>;

fn tile_light_visible(light: LightBounds, planes: array<Plane, 4>, d_min: f32, d_max: f32,
                      sphere_c: vec3f, sphere_r: f32) -> bool {
    let depth = -light.center_vs.z;
    if (depth + light.radius < d_min || depth - light.radius > d_max) {
        return false;
    }
    for (var i = 0u; i < 4u; i++) {
        if (sphere_outside_plane(light.center_vs, light.radius, planes[i])) {
            return false;
        }
    }
    return light_may_touch_sphere(light, sphere_c, sphere_r);
}

@compute @workgroup_size(TILE_SIZE, TILE_SIZE)
fn cs_tile_cull(@builtin(workgroup_id) tile: vec3u,
                @builtin(local_invocation_id) local_id: vec3u,
                @builtin(local_invocation_index) lane: u32) {
    if (lane == 0u) {
        atomicStore(&depth_min_bits, 0x7f7fffffu);
        atomicStore(&depth_max_bits, 0u);
    }
    workgroupBarrier();
    let size = vec2u(frame.viewport.xy);
    let pixel = tile.xy * TILE_SIZE + local_id.xy;
    if (all(pixel < size)) {
        let depth = textureLoad(depth_texture, vec2i(pixel), 0);
        if (depth > 0.0) {  // reversed Z: 0 is the background
            let d = view_depth(depth, (vec2f(pixel) + 0.5) * frame.viewport.zw);
            // Positive floats order like their bit patterns.
            atomicMin(&depth_min_bits, bitcast<u32>(d));
            atomicMax(&depth_max_bits, bitcast<u32>(d));
        }
    }
    workgroupBarrier();
    let d_min = bitcast<f32>(atomicLoad(&depth_min_bits));
    let d_max = bitcast<f32>(atomicLoad(&depth_max_bits));
    let covered = atomicLoad(&depth_max_bits) != 0u;

    // Side planes from the tile's pixel rectangle, at two fixed depths (works for
    // orthographic views too); near/far come from the depth range.
    let p0 = vec2f(tile.xy * TILE_SIZE);
    let p1 = min(p0 + f32(TILE_SIZE), frame.viewport.xy);
    let n00 = ndc_from_pixel(p0);
    let n11 = ndc_from_pixel(p1);
    let n01 = ndc_from_pixel(vec2f(p0.x, p1.y));
    let n10 = ndc_from_pixel(vec2f(p1.x, p0.y));
    let da = frame.near;
    let db = frame.near * 2.0 + 1.0;
    let inside = view_point_at_depth((n00 + n11) * 0.5, da);
    var planes: array<Plane, 4>;
    planes[0] = plane_through(view_point_at_depth(n00, da), view_point_at_depth(n01, da),
                              view_point_at_depth(n00, db), inside);
    planes[1] = plane_through(view_point_at_depth(n10, da), view_point_at_depth(n11, da),
                              view_point_at_depth(n10, db), inside);
    planes[2] = plane_through(view_point_at_depth(n00, da), view_point_at_depth(n10, da),
                              view_point_at_depth(n00, db), inside);
    planes[3] = plane_through(view_point_at_depth(n01, da), view_point_at_depth(n11, da),
                              view_point_at_depth(n01, db), inside);
    // Bounding sphere of the tile's depth slab, for the spot-cone test.
    var lo = vec3f(3.0e38);
    var hi = vec3f(-3.0e38);
    for (var i = 0u; i < 8u; i++) {
        let n = select(select(n00, n10, (i & 1u) != 0u), select(n01, n11, (i & 1u) != 0u),
                       (i & 2u) != 0u);
        let p = view_point_at_depth(n, select(d_min, d_max, (i & 4u) != 0u));
        lo = min(lo, p);
        hi = max(hi, p);
    }
    let sphere_c = (lo + hi) * 0.5;
    let sphere_r = length(hi - lo) * 0.5;

    let c = tile.y * grid.dims.x + tile.x;
    let local_count = frame.light_count - frame.directional_count;
    var count = 0u;
    if (covered) {
        for (var i = lane; i < local_count; i += TILE_LANES) {
            if (tile_light_visible(light_bounds[i], planes, d_min, d_max, sphere_c, sphere_r)) {
                count++;
            }
        }
    }
    lane_counts[lane] = count;
    workgroupBarrier();
    // Lane 0 turns the lane counts into exclusive offsets (256 adds per tile).
    if (lane == 0u) {
        var total = 0u;
        for (var i = 0u; i < TILE_LANES; i++) {
            let n = lane_counts[i];
            lane_counts[i] = total;
            total += n;
        }
        finish_cell(c, total);
    }
    workgroupBarrier();
    if (WRITE_LISTS && covered && count > 0u) {
        var n = lane_counts[lane];
        for (var i = lane; i < local_count; i += TILE_LANES) {
            if (tile_light_visible(light_bounds[i], planes, d_min, d_max, sphere_c, sphere_r)) {
                emit_light(c, n, i);
                n++;
            }
        }
    }
}
