// Cluster (froxel) AABBs in view space, one thread per cluster, and the side planes of each
// tile column. Reruns only when the projection, size or depth range changes.


@compute @workgroup_size(64)
fn cs_cluster_bounds(@builtin(global_invocation_id) id: vec3u) {
    let index = id.x;
    if (index >= grid.dims.w) {
        return;
    }
    let cell = vec3u(index % grid.dims.x, (index / grid.dims.x) % grid.dims.y,
                     index / (grid.dims.x * grid.dims.y));
    let p0 = vec2f(cell.xy) * grid.tile_size;
    let p1 = p0 + grid.tile_size;
    if (cell.z == 0u) {
        column_planes[cell.y * grid.dims.x + cell.x] = rect_planes(p0, p1);
    }
    // A little slack so a pixel on a slice boundary is inside both neighbours' boxes.
    let d0 = slice_start(cell.z) * (1.0 - 1e-4);
    let d1 = min(slice_end(cell.z) * (1.0 + 1e-4), 3.0e38);
    cell_bounds[index] = rect_slab_bounds(p0, p1, d0, d1);
}
