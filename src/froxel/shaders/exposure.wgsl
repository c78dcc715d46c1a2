// Auto-exposure (render/passes/exposure.py): luminance histogram bins and the meter.

// Bin of a luminance: 0 for black (and anything below the range), else 1..BINS-1 over
// [min, min + range] stops; `fraction` is the position within the bin.
struct LuminanceBin {
    bin: u32,
    fraction: f32,
}

fn luminance_bin(L: f32) -> LuminanceBin {
    let t = (log2(max(L, 1e-30)) - params.min_log2_luminance) / params.log2_luminance_range;
    if (L <= 0.0 || t < 0.0) {
        return LuminanceBin(0u, 0.0);
    }
    let x = min(t, 1.0) * f32(EXPOSURE_BINS - 1u);
    let bin = min(u32(x), EXPOSURE_BINS - 2u);
    return LuminanceBin(bin + 1u, saturate(x - f32(bin)));
}

// log2 luminance at a position within a bin >= 1.
fn bin_log2_luminance(bin: u32, fraction: f32) -> f32 {
    let x = (f32(bin - 1u) + fraction) / f32(EXPOSURE_BINS - 1u);
    return params.min_log2_luminance + x * params.log2_luminance_range;
}

// Lagarde & de Rousiers 2014, "Moving Frostbite to PBR", sec. 5.1: EV100 of a reflected-light
// meter (K = 12.5) reading average luminance L, and the saturation-based exposure of an EV100.
fn ev100_from_log2_luminance(log2_L: f32) -> f32 {
    return log2_L + log2(100.0 / 12.5);
}

fn exposure_from_ev100(ev100: f32) -> f32 {
    return 1.0 / (1.2 * exp2(ev100));
}
