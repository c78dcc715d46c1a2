// Shadow maps: casters are drawn depth-only through vs_mesh (mesh.wgsl) from each light view,
// alpha-tested ones with fs_alpha_test (depth_prepass.wgsl). An atlas tile drawn again is
// first cleared by this triangle over its viewport at the reversed-Z far depth 0: a render
// pass's clear would wipe the whole layer and the cached tiles in it.

@vertex
fn vs_shadow_clear(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    let corner = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4f(corner * 2.0 - 1.0, 0.0, 1.0);
}
