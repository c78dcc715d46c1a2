// Full-precision surface outputs (AOVs) of the visible surface: world position and view depth,
// shading normal, base colour, metallic / roughness / occlusion / alpha, the ids of what was
// drawn (scene/semantics.py numbering, 0 = background) and the texture coordinates. Drawn at
// pixel centres with the unjittered view, never blended.

struct SurfaceAovs {
    @location(0) position_depth: vec4f,  // world xyz, view-space depth along the view axis
    @location(1) normal: vec4f,          // world shading normal, w = 1 where a surface was drawn
    @location(2) base_color: vec4f,      // linear rgb, alpha
    @location(3) material: vec4f,        // metallic, perceptual roughness, occlusion, alpha
    @location(4) ids: vec4u,             // instance id, mesh id, material id, semantic id
    @location(5) uv: vec4f,              // TEXCOORD_0, TEXCOORD_1
}

@fragment
fn fs_surface_aov(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> SurfaceAovs {
    let s = surface_from_mesh(in, front_facing);
    let inst = instances[in.instance];
    var out: SurfaceAovs;
    let view_position = view.view * vec4f(s.P, 1.0);
    out.position_depth = vec4f(s.P, -view_position.z);
    out.normal = vec4f(s.N, 1.0);
    out.base_color = vec4f(s.base_color, s.alpha);
    out.material = vec4f(s.metallic, s.perceptual_roughness, s.occlusion, s.alpha);
    out.ids = vec4u(in.instance + 1u, inst.mesh + 1u, in.material + 1u, inst.semantic);
    out.uv = vec4f(in.uv0, in.uv1);
    return out;
}
