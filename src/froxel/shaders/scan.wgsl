// Exclusive prefix sum of the cells' light counts into list offsets (one workgroup; each lane
// sums a contiguous chunk, then the chunk sums are scanned in shared memory). Counts are set
// back to 0 for the write pass, which counts them up again while placing lights.

// As many lanes as the device allows in one workgroup (one workgroup scans every cell).
override SCAN_WORKGROUP: u32 = 256u;

var<workgroup> chunk_sums: array<u32, SCAN_WORKGROUP>;

@compute @workgroup_size(SCAN_WORKGROUP)
fn cs_scan(@builtin(local_invocation_index) lane: u32) {
    let n = grid.dims.w;
    let chunk = (n + SCAN_WORKGROUP - 1u) / SCAN_WORKGROUP;
    let begin = min(lane * chunk, n);
    let end = min(begin + chunk, n);
    var sum = 0u;
    var most = 0u;
    var cells = 0u;
    for (var i = begin; i < end; i++) {
        let count = atomicLoad(&cell_ranges[i].count);
        sum += count;
        most = max(most, count);
        cells += u32(count > 0u);
    }
    chunk_sums[lane] = sum;
    atomicMax(&cull_stats[CULL_STAT_MAX], most);
    atomicAdd(&cull_stats[CULL_STAT_CELLS], cells);
    workgroupBarrier();
    // Hillis-Steele inclusive scan of the chunk sums.
    for (var stride = 1u; stride < SCAN_WORKGROUP; stride <<= 1u) {
        var add = 0u;
        if (lane >= stride) {
            add = chunk_sums[lane - stride];
        }
        workgroupBarrier();
        chunk_sums[lane] += add;
        workgroupBarrier();
    }
    var offset = chunk_sums[lane] - sum;
    for (var i = begin; i < end; i++) {
        let count = atomicLoad(&cell_ranges[i].count);
        cell_ranges[i].offset = offset;
        atomicStore(&cell_ranges[i].count, 0u);
        offset += count;
    }
    if (lane == SCAN_WORKGROUP - 1u) {
        atomicStore(&cull_stats[CULL_STAT_TOTAL], chunk_sums[lane]);
    }
}
