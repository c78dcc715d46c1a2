// Depth pre-pass fragment stage, used only by alpha-tested (MASK) materials.

@fragment
fn fs_alpha_test(in: MeshVaryings, @builtin(front_facing) front_facing: bool) {
    _ = surface_from_mesh(in, front_facing);
}
