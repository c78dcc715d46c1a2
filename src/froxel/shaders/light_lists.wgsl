// Light lists of grid cells: cell_ranges[c] = (offset into cell_lights, count).
// Counting and writing share one kernel body; WRITE_LISTS selects the pass.

override WRITE_LISTS: bool = false;

@group(1) @binding(9) var<storage, read_write> cell_ranges: array<vec2u>;
@group(1) @binding(10) var<storage, read_write> cell_lights: array<u32>;
@group(1) @binding(11) var<storage, read_write> cull_stats: array<atomic<u32>, CULL_STAT_COUNT>;

// Store light `local` as entry n of cell c (write pass), counting references that do not fit.
fn emit_light(c: u32, n: u32, local: u32) {
    let at = cell_ranges[c].x + n;
    if (at < grid.capacity) {
        cell_lights[at] = local + grid.first_local;
    } else {
        atomicAdd(&cull_stats[CULL_STAT_OVERFLOW], 1u);
    }
}

// Count pass bookkeeping for one cell's final count.
fn finish_cell(c: u32, count: u32) {
    if (!WRITE_LISTS) {
        cell_ranges[c].y = count;
        atomicMax(&cull_stats[CULL_STAT_MAX], count);
        if (count > 0u) {
            atomicAdd(&cull_stats[CULL_STAT_CELLS], 1u);
        }
    }
}
