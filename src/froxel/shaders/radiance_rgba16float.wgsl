// The radiance target of compute lighting passes, in rgba16float.

@group(1) @binding(7) var radiance_out: texture_storage_2d<rgba16float, write>;
