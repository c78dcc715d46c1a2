// Exclusive prefix sum of the cells' light counts into list offsets, in three parallel steps
// (Blelloch 1990, "Prefix Sums and Their Applications", sec. 1.4, scan of scans):
//   cs_scan_blocks: each workgroup scans one block of SCAN_BLOCK cells in shared memory,
//                   leaving block-local offsets and the block's sum;
//   cs_scan_sums:   one workgroup scans the block sums (at most SCAN_BLOCK of them);
//   cs_scan_apply:  adds each block's offset, and sets the counts back to 0 for the write
//                   pass, which counts them up again while placing lights.

const SCAN_LANES: u32 = 256u;
const SCAN_PER_LANE: u32 = 4u;
const SCAN_BLOCK: u32 = SCAN_LANES * SCAN_PER_LANE;


var<workgroup> lane_sums: array<u32, SCAN_LANES>;

// Exclusive scan of lane_sums (Hillis-Steele on the inclusive sums); returns the lane's offset
// and leaves the total in lane_sums[SCAN_LANES - 1].
fn scan_lanes(lane: u32, value: u32) -> u32 {
    lane_sums[lane] = value;
    workgroupBarrier();
    for (var stride = 1u; stride < SCAN_LANES; stride <<= 1u) {
        var add = 0u;
        if (lane >= stride) {
            add = lane_sums[lane - stride];
        }
        workgroupBarrier();
        lane_sums[lane] += add;
        workgroupBarrier();
    }
    return lane_sums[lane] - value;
}

@compute @workgroup_size(SCAN_LANES)
fn cs_scan_blocks(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) lane: u32) {
    let n = grid.dims.w;
    let begin = wg.x * SCAN_BLOCK + lane * SCAN_PER_LANE;
    var counts: array<u32, SCAN_PER_LANE>;
    var sum = 0u;
    var most = 0u;
    var cells = 0u;
    for (var k = 0u; k < SCAN_PER_LANE; k++) {
        var count = 0u;
        if (begin + k < n) {
            count = atomicLoad(&cell_ranges[begin + k].count);
        }
        counts[k] = count;
        sum += count;
        most = max(most, count);
        cells += u32(count > 0u);
    }
    if (most > 0u) {
        atomicMax(&cull_stats[CULL_STAT_MAX], most);
        atomicAdd(&cull_stats[CULL_STAT_CELLS], cells);
    }
    var offset = scan_lanes(lane, sum);
    for (var k = 0u; k < SCAN_PER_LANE; k++) {
        if (begin + k < n) {
            cell_ranges[begin + k].offset = offset;
        }
        offset += counts[k];
    }
    if (lane == SCAN_LANES - 1u) {
        block_sums[wg.x] = lane_sums[lane];
    }
}

@compute @workgroup_size(SCAN_LANES)
fn cs_scan_sums(@builtin(local_invocation_index) lane: u32) {
    let blocks = (grid.dims.w + SCAN_BLOCK - 1u) / SCAN_BLOCK;
    let begin = lane * SCAN_PER_LANE;
    var sums: array<u32, SCAN_PER_LANE>;
    var sum = 0u;
    for (var k = 0u; k < SCAN_PER_LANE; k++) {
        var value = 0u;
        if (begin + k < blocks) {
            value = block_sums[begin + k];
        }
        sums[k] = value;
        sum += value;
    }
    var offset = scan_lanes(lane, sum);
    for (var k = 0u; k < SCAN_PER_LANE; k++) {
        if (begin + k < blocks) {
            block_sums[begin + k] = offset;
        }
        offset += sums[k];
    }
    if (lane == SCAN_LANES - 1u) {
        atomicStore(&cull_stats[CULL_STAT_TOTAL], lane_sums[lane]);
    }
}

@compute @workgroup_size(SCAN_LANES)
fn cs_scan_apply(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if (i < grid.dims.w) {
        cell_ranges[i].offset += block_sums[i / SCAN_BLOCK];
        atomicStore(&cell_ranges[i].count, 0u);
    }
}
