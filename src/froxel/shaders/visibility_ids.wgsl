// Visibility ids: Instance.first_id + the triangle's index in its instance (first_id ascends
// with the instance index: render/scene_gpu/instances.py), so an id names its instance and
// triangle without a table.

// The instance an id belongs to: the last one whose first_id is <= id.
fn instance_of_id(id: u32) -> u32 {
    var lo = 0u;
    var hi = frame.instance_count;
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        if (instances[mid].first_id <= id) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

// A 64-bit visibility texel of the compute rasteriser: the depth's bits above the id, so the
// atomic maximum keeps the nearest surface (reversed Z: larger is nearer; the bits of
// non-negative floats order as the floats do).
fn pack_visibility(depth: f32, id: u32) -> u64 {
    return (u64(bitcast<u32>(max(depth, 0.0))) << 32u) | u64(id);
}
