// The mesh vertex stage (instances from the scene's instance table through the draw list's
// instance list, render/draw_list.py, transformed by the bound view) and the fragment-side entry to surface_at (surface.wgsl): attributes are the
// varyings, UV gradients their screen-space derivatives. ALPHA_TEST pipelines (alpha mode
// MASK) discard fragments below the material's alpha cutoff.

override ALPHA_TEST: bool = false;

struct MeshVaryings {
    @builtin(position) clip: vec4f,
    @location(0) world_position: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,
    @location(3) uv0: vec2f,
    @location(4) uv1: vec2f,
    @location(5) color: vec4f,
    @location(6) @interpolate(flat) material: u32,
    @location(7) @interpolate(flat) instance: u32,
}

@vertex
fn vs_mesh(v: VertexIn) -> MeshVaryings {
    let instance = draw_instances[v.instance];
    let inst = instances[instance];
    var out: MeshVaryings;
    let world = inst.model * vec4f(v.position, 1.0);
    out.clip = view.view_proj * world;
    out.world_position = world.xyz / world.w;
    out.normal = (inst.normal_matrix * vec4f(v.normal, 0.0)).xyz;
    // A mirroring transform flips the bitangent's handedness.
    let mirrored = (inst.flags & INSTANCE_MIRRORED) != 0u;
    let handedness = select(v.tangent.w, -v.tangent.w, mirrored);
    out.tangent = vec4f((inst.model * vec4f(v.tangent.xyz, 0.0)).xyz, handedness);
    out.uv0 = v.uv0;
    out.uv1 = v.uv1;
    out.color = v.color;
    out.material = inst.material;
    out.instance = instance;
    return out;
}

fn mesh_attributes(in: MeshVaryings, front_facing: bool) -> SurfaceAttributes {
    return SurfaceAttributes(in.world_position, in.normal, in.tangent, in.uv0, in.uv1, in.color,
                             front_facing);
}

// Derivatives of the interpolated texture coordinates (never of values loaded from storage).
fn mesh_gradients(in: MeshVaryings) -> UvGradients {
    return UvGradients(dpdx(in.uv0), dpdy(in.uv0), dpdx(in.uv1), dpdy(in.uv1));
}

// The material at a fragment; alpha-tested pipelines discard below the cutoff.
fn surface_from_mesh(in: MeshVaryings, front_facing: bool) -> Surface {
    var s = surface_at(in.material, mesh_attributes(in, front_facing), mesh_gradients(in));
    if (ALPHA_TEST && s.alpha < materials[in.material].alpha_cutoff) {
        discard;
    }
    s.receives_shadows = (instances[in.instance].flags & INSTANCE_RECEIVES_SHADOWS) != 0u;
    return s;
}

// Alpha only, for depth-only passes of MASK materials.
fn alpha_test_mesh(in: MeshVaryings, front_facing: bool) {
    let m = materials[in.material];
    let a = mesh_attributes(in, front_facing);
    if (material_base_color(m, a, mesh_gradients(in)).a < m.alpha_cutoff) {
        discard;
    }
}
