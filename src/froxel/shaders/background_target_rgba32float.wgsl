// The radiance target of the background pass, for rgba32float HDR targets.

@group(1) @binding(1) var radiance: texture_storage_2d<rgba32float, write>;
