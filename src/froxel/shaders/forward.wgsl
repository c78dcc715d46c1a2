// Forward shading: the mesh's surface lit by the lights direct_radiance() provides
// (lights_all.wgsl: every light; lights_culled.wgsl: the pixel's tile or cluster list).

@fragment
fn fs_forward(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> @location(0) vec4f {
    let s = surface_from_mesh(in, front_facing);
    let c = shading_context(s);
    let view_depth = -(view.view * vec4f(s.P, 1.0)).z;
    let radiance = s.emissive + indirect_light(s, c, in.clip.xy)
        + direct_radiance(s, c, in.clip.xy, view_depth);
    return vec4f(radiance * frame.exposure, 1.0);
}
