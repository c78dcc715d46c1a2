// Clustered light assignment: one thread per cluster tests every local light, in batches that
// the workgroup loads into shared memory (a barrier after the load, another before the next
// overwrite). Deterministic: each cluster lists its lights in index order.

@group(1) @binding(0) var<storage, read> cluster_bounds: array<ClusterBounds>;
@group(1) @binding(1) var<storage, read> light_bounds: array<LightBounds>;

var<workgroup> batch: array<LightBounds, CLUSTER_WORKGROUP>;

@compute @workgroup_size(CLUSTER_WORKGROUP)
fn cs_cluster_cull(@builtin(global_invocation_id) id: vec3u,
                   @builtin(local_invocation_index) lane: u32) {
    let c = id.x;
    let in_grid = c < grid.dims.w;
    var lo = vec3f(0.0);
    var hi = vec3f(0.0);
    if (in_grid) {
        lo = cluster_bounds[c].min_vs;
        hi = cluster_bounds[c].max_vs;
    }
    let center = (lo + hi) * 0.5;
    let radius = length(hi - lo) * 0.5;
    let local_count = frame.light_count - frame.directional_count;
    var count = 0u;
    for (var base = 0u; base < local_count; base += CLUSTER_WORKGROUP) {
        if (base + lane < local_count) {
            batch[lane] = light_bounds[base + lane];
        }
        workgroupBarrier();
        let n = min(CLUSTER_WORKGROUP, local_count - base);
        for (var i = 0u; i < n; i++) {
            let light = batch[i];
            if (in_grid && sphere_intersects_aabb(light.center_vs, light.radius, lo, hi)
                    && light_may_touch_sphere(light, center, radius)) {
                if (WRITE_LISTS) {
                    emit_light(c, count, base + i);
                }
                count++;
            }
        }
        workgroupBarrier();
    }
    if (in_grid) {
        finish_cell(c, count);
    }
}
