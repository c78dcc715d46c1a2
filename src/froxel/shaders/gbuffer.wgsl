// Geometry pass: the visible surface's material into the G-buffer (gbuffer_codec.wgsl).

@fragment
fn fs_gbuffer(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> @location(0) vec4u {
    return gbuffer_encode(surface_from_mesh(in, front_facing));
}
