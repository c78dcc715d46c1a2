// Forward shading: every light evaluated per fragment (the reference technique).

@fragment
fn fs_forward(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> @location(0) vec4f {
    let s = surface_from_mesh(in, front_facing);
    let c = shading_context(s);
    var radiance = unlit_radiance(s, c);
    for (var i = 0u; i < frame.light_count; i++) {
        radiance += shade_light(s, c, lights[i]);
    }
    return vec4f(radiance * frame.exposure, 1.0);
}
