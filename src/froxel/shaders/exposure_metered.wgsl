// Auto-exposure (exposure.wgsl): the adapted scale that replaces the targets' pre-exposure.
fn exposure_multiplier() -> f32 {
    return exposure_state.scale;
}
