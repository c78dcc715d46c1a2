// Depth-only fragment stage, used only by alpha-tested (MASK) materials.

@fragment
fn fs_alpha_test(in: MeshVaryings, @builtin(front_facing) front_facing: bool) {
    alpha_test_mesh(in, front_facing);
}
