// Cluster (froxel) AABBs in view space, one thread per cluster. Reruns only when the view's
// projection or size changes (Toji, webgpu-clustered-shading, clusterBounds).

@group(1) @binding(0) var<storage, read_write> cluster_bounds: array<ClusterBounds>;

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
    // A little slack so a pixel on a slice boundary is inside both neighbours' boxes.
    let d0 = slice_start(cell.z) * (1.0 - 1e-4);
    let d1 = min(slice_end(cell.z) * (1.0 + 1e-4), 3.0e38);
    var lo = vec3f(3.0e38);
    var hi = vec3f(-3.0e38);
    for (var i = 0u; i < 4u; i++) {
        let px = vec2f(select(p0.x, p1.x, (i & 1u) != 0u), select(p0.y, p1.y, (i & 2u) != 0u));
        let ndc = ndc_from_pixel(px);
        for (var j = 0u; j < 2u; j++) {
            let p = view_point_at_depth(ndc, select(d0, d1, j == 1u));
            lo = min(lo, p);
            hi = max(hi, p);
        }
    }
    cluster_bounds[index] = ClusterBounds(lo, 0.0, hi, 0.0);
}
