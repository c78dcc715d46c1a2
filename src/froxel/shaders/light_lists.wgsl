// Light lists of grid cells, built light by light: each local light finds the block of cells
// its bounds project to, tests each of them exactly, and
//   count pass (WRITE_LISTS false): adds 1 to each touched cell's count;
//   scan (scan.wgsl):               turns counts into offsets and zeroes the counts;
//   write pass (WRITE_LISTS true):  claims the next entry of each touched cell's list.
// Work grows with the cells each light touches, not cells x lights. Within a cell the order of
// lights depends on scheduling; shading sums them, so results differ only by float rounding.

override WRITE_LISTS: bool = false;

struct CellRange {
    offset: u32,
    count: atomic<u32>,
}


struct CellBlock {
    lo: vec3u,
    hi: vec3u,  // inclusive
    empty: bool,
}

// The cells a light's sphere can reach: its depth range in slices, and the tiles its
// view-space box projects to (all tiles when the box crosses the near plane).
fn light_cell_block(b: LightBounds) -> CellBlock {
    var block: CellBlock;
    let depth = -b.center_vs.z;
    block.empty = b.radius <= 0.0 || depth + b.radius < view.near;
    block.lo = vec3u(0u, 0u, depth_slice(max(depth - b.radius, 0.0)));
    block.hi = vec3u(grid.dims.xy - vec2u(1u), depth_slice(depth + b.radius));
    if (view.orthographic != 0u || depth - b.radius > view.near) {
        var lo = vec2f(3.0e38);
        var hi = vec2f(-3.0e38);
        for (var i = 0u; i < 8u; i++) {
            let corner = b.center_vs + b.radius * vec3f(select(-1.0, 1.0, (i & 1u) != 0u),
                                                         select(-1.0, 1.0, (i & 2u) != 0u),
                                                         select(-1.0, 1.0, (i & 4u) != 0u));
            let clip = view.proj * vec4f(corner, 1.0);
            let px = pixel_from_ndc(clip.xy / clip.w);
            lo = min(lo, px);
            hi = max(hi, px);
        }
        if (hi.x < 0.0 || hi.y < 0.0 || lo.x > view.viewport.x || lo.y > view.viewport.y) {
            block.empty = true;
        }
        let max_tile = vec2f(grid.dims.xy - vec2u(1u));
        block.lo = vec3u(vec2u(clamp(floor(lo / grid.tile_size), vec2f(0.0), max_tile)),
                         block.lo.z);
        block.hi = vec3u(vec2u(clamp(floor(hi / grid.tile_size), vec2f(0.0), max_tile)),
                         block.hi.z);
    }
    return block;
}

// Exact (conservative) test of a light against one cell.
fn light_touches_cell(b: LightBounds, cell: vec3u) -> bool {
    let box = cell_bounds[cell_index(cell)];
    if (box.min_vs.x > box.max_vs.x
            || !sphere_intersects_aabb(b.center_vs, b.radius, box.min_vs, box.max_vs)) {
        return false;
    }
    let column = column_planes[cell.y * grid.dims.x + cell.x];
    for (var i = 0u; i < 4u; i++) {
        if (sphere_outside_plane(b.center_vs, b.radius, column.planes[i])) {
            return false;
        }
    }
    if (b.is_spot != 0u) {
        let c = (box.min_vs + box.max_vs) * 0.5;
        let r = length(box.max_vs - box.min_vs) * 0.5;
        return cone_may_touch_sphere(b.center_vs, b.axis_vs, b.radius, b.cos_outer, b.sin_outer,
                                     c, r);
    }
    return true;
}

// groups.z workgroups per light (more when there are few lights, so that a light covering the
// whole screen is spread over the GPU); their lanes share out the light's block of cells.
@compute @workgroup_size(CULL_WORKGROUP)
fn cs_light_cull(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) groups: vec3u,
                 @builtin(local_invocation_index) lane: u32) {
    let local = wg.y * groups.x + wg.x;
    if (local >= frame.light_count - frame.directional_count) {
        return;
    }
    let b = light_bounds[local];
    let block = light_cell_block(b);
    if (block.empty) {
        return;
    }
    let extent = block.hi - block.lo + vec3u(1u);
    let cells = extent.x * extent.y * extent.z;
    let stride = CULL_WORKGROUP * groups.z;
    for (var k = wg.z * CULL_WORKGROUP + lane; k < cells; k += stride) {
        let cell = block.lo + vec3u(k % extent.x, (k / extent.x) % extent.y,
                                    k / (extent.x * extent.y));
        if (!light_touches_cell(b, cell)) {
            continue;
        }
        let c = cell_index(cell);
        let n = atomicAdd(&cell_ranges[c].count, 1u);
        if (WRITE_LISTS) {
            let at = cell_ranges[c].offset + n;
            if (at < grid.capacity) {
                cell_lights[at] = local + grid.first_local;
            } else {
                atomicAdd(&cull_stats[CULL_STAT_OVERFLOW], 1u);
            }
        }
    }
}
