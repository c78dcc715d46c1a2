// The radiance target of the background pass, for rgba32float HDR targets.

@group(1) @binding(1) var radiance: texture_storage_2d<rgba32float, write>;

// The brightest pre-exposed radiance the target holds (about the largest float32).
const RADIANCE_MAX: f32 = 3.0e38;
