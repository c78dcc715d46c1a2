// Per 16x16-pixel tile (one workgroup): the tile's depth range from the depth buffer, and the
// view-space box and side planes of its frustum between those depths (Andersson 2011,
// "DirectX 11 Rendering in Battlefield 3"). Tiles with no geometry get an empty box.


var<workgroup> depth_min_bits: atomic<u32>;
var<workgroup> depth_max_bits: atomic<u32>;

@compute @workgroup_size(TILE_SIZE, TILE_SIZE)
fn cs_tile_bounds(@builtin(workgroup_id) tile: vec3u,
                  @builtin(local_invocation_id) local_id: vec3u,
                  @builtin(local_invocation_index) lane: u32) {
    if (lane == 0u) {
        atomicStore(&depth_min_bits, 0x7f7fffffu);
        atomicStore(&depth_max_bits, 0u);
    }
    workgroupBarrier();
    let pixel = tile.xy * TILE_SIZE + local_id.xy;
    if (all(pixel < vec2u(view.viewport.xy))) {
        let depth = textureLoad(depth_texture, vec2i(pixel), 0);
        if (depth > 0.0) {  // reversed Z: 0 is the background
            let d = view_depth(depth, (vec2f(pixel) + 0.5) * view.viewport.zw);
            // Positive floats order like their bit patterns.
            atomicMin(&depth_min_bits, bitcast<u32>(d));
            atomicMax(&depth_max_bits, bitcast<u32>(d));
        }
    }
    workgroupBarrier();
    if (lane != 0u) {
        return;
    }
    let c = tile.y * grid.dims.x + tile.x;
    let p0 = vec2f(tile.xy * TILE_SIZE);
    let p1 = min(p0 + f32(TILE_SIZE), view.viewport.xy);
    column_planes[c] = rect_planes(p0, p1);
    if (atomicLoad(&depth_max_bits) == 0u) {
        cell_bounds[c] = EMPTY_CELL;
    } else {
        let d0 = bitcast<f32>(atomicLoad(&depth_min_bits));
        let d1 = bitcast<f32>(atomicLoad(&depth_max_bits));
        cell_bounds[c] = rect_slab_bounds(p0, p1, d0 * (1.0 - 1e-5), d1 * (1.0 + 1e-5));
    }
}
