// Auto-exposure, 1st pass: every pixel's luminance (pre-exposure undone) into a histogram,
// first per workgroup in shared memory, then once per bin into the global counters (which the
// host cleared). Transparent pixels (alpha 0) are not metered.

var<workgroup> local_counts: array<atomic<u32>, EXPOSURE_BINS>;
var<workgroup> local_fractions: array<atomic<u32>, EXPOSURE_BINS>;

@compute @workgroup_size(16, 16)
fn cs_histogram(@builtin(global_invocation_id) id: vec3u,
                @builtin(local_invocation_index) index: u32) {
    atomicStore(&local_counts[index], 0u);
    atomicStore(&local_fractions[index], 0u);
    workgroupBarrier();
    let size = textureDimensions(hdr);
    if (all(id.xy < size)) {
        let c = textureLoad(hdr, vec2i(id.xy), 0);
        if (c.a > 0.0) {
            let L = dot(max(c.rgb, vec3f(0.0)), vec3f(0.2126, 0.7152, 0.0722)) / params.pre_exposure;
            let b = luminance_bin(L);
            atomicAdd(&local_counts[b.bin], 1u);
            let fixed = u32(b.fraction * f32(EXPOSURE_FRACTION_SCALE - 1u) + 0.5);
            atomicAdd(&local_fractions[b.bin], fixed);
        }
    }
    workgroupBarrier();
    atomicAdd(&histogram[index], atomicLoad(&local_counts[index]));
    atomicAdd(&histogram[EXPOSURE_BINS + index], atomicLoad(&local_fractions[index]));
}
