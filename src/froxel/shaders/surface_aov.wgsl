// Full-precision surface outputs (AOVs) of the visible surface: world position and view depth,
// shading normal, base colour and metallic / roughness / occlusion.

struct SurfaceAovs {
    @location(0) position_depth: vec4f,  // world xyz, view-space depth along the view axis
    @location(1) normal: vec4f,          // world shading normal, w = 1 where a surface was drawn
    @location(2) base_color: vec4f,      // linear rgb, alpha
    @location(3) material: vec4f,        // metallic, perceptual roughness, occlusion, receives shadows
}

@fragment
fn fs_surface_aov(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> SurfaceAovs {
    let s = surface_from_mesh(in, front_facing);
    var out: SurfaceAovs;
    let view_position = view.view * vec4f(s.P, 1.0);
    out.position_depth = vec4f(s.P, -view_position.z);
    out.normal = vec4f(s.N, 1.0);
    out.base_color = vec4f(s.base_color, s.alpha);
    out.material = vec4f(s.metallic, s.perceptual_roughness, s.occlusion,
                         f32(s.receives_shadows));
    return out;
}
