// Visibility-buffer raster: the 32-bit id of the visible triangle, Instance.first_id plus its
// index in the draw (every instance of an instanced draw counts from 0); alpha-tested
// pipelines discard below the material's cutoff first. The resolve pass turns ids back into
// surfaces (visibility_resolve.wgsl).

@fragment
fn fs_visibility(in: MeshVaryings, @builtin(front_facing) front_facing: bool,
                 @builtin(primitive_index) triangle: u32) -> @location(0) u32 {
    if (ALPHA_TEST) {
        alpha_test_mesh(in, front_facing);
    }
    return instances[in.instance].first_id + triangle;
}
