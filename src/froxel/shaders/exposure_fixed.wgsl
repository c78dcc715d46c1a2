// Manual exposure: the radiance targets are already exposed (FrameUniforms.exposure).
fn exposure_multiplier() -> f32 {
    return 1.0;
}
