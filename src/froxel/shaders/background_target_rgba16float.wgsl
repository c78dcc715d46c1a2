// The radiance target of the background pass, for rgba16float HDR targets.

@group(1) @binding(1) var radiance: texture_storage_2d<rgba16float, write>;

// The brightest pre-exposed radiance the target holds (the largest float16).
const RADIANCE_MAX: f32 = 65504.0;
