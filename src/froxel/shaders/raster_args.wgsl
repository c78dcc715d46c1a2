// The compute rasteriser's indirect arguments (raster.wgsl), one thread per phase.

override RASTER_PHASE: u32 = 0u;

const LIST_RECORD_WORDS: u32 = 4u;

// Indirect arguments of this phase: the raster dispatch over its chunks (rows of 65535
// workgroups) and the hardware list's draw record, which continues after the earlier phase's.
@compute @workgroup_size(1)
fn cs_raster_args() {
    let chunks = atomicLoad(&raster_chunk_counts[RASTER_PHASE]);
    let d = RASTER_PHASE * 3u;
    raster_dispatch[d] = min(chunks, 65535u);
    raster_dispatch[d + 1u] = max(1u, (chunks + 65534u) / 65535u);
    raster_dispatch[d + 2u] = 1u;
    let record = RASTER_PHASE * LIST_RECORD_WORDS;
    atomicStore(&raster_list_args[record + 1u], 1u);
    if (RASTER_PHASE == 1u) {
        atomicStore(&raster_list_args[record + 2u], atomicLoad(&raster_list_args[0]));
    }
}

// The tile dispatch of this phase: one workgroup per entry of its part of the tile list
// (raster.wgsl cs_raster_tiles), after cs_raster filled it.
@compute @workgroup_size(1)
fn cs_tile_args() {
    let capacity = arrayLength(&raster_tiles);
    let base = select(0u, min(atomicLoad(&raster_tile_counts[0]), capacity), RASTER_PHASE == 1u);
    let tiles = min(atomicLoad(&raster_tile_counts[RASTER_PHASE]), capacity - base);
    let d = RASTER_PHASE * 3u;
    raster_tile_dispatch[d] = min(tiles, 65535u);
    raster_tile_dispatch[d + 1u] = max(1u, (tiles + 65534u) / 65535u);
    raster_tile_dispatch[d + 2u] = 1u;
}
