// The radiance target of compute lighting passes, in rgba32float.

@group(1) @binding(7) var radiance_out: texture_storage_2d<rgba32float, write>;
