// Moving objects' velocity (raster): vertices through this frame's model and view-projection
// and last frame's (Instance.previous_model, ViewUniforms.previous_view_proj); a deformed
// node's vertices also from where its last pose put them (previous_vertex_positions).

struct VelocityVaryings {
    @builtin(position) clip: vec4f,
    @location(0) now: vec4f,
    @location(1) before: vec4f,
}

@vertex
fn vs_object_velocity(v: VertexIn) -> VelocityVaryings {
    let inst = instances[draw_instances[v.instance]];
    let p = vec4f(v.position, 1.0);
    var before = p;
    if ((inst.flags & INSTANCE_DEFORMED_MOTION) != 0u) {
        let q = previous_vertex_positions[v.vertex].position;
        before = vec4f(q[0], q[1], q[2], 1.0);
    }
    var out: VelocityVaryings;
    out.clip = view.view_proj * (inst.model * p);
    out.now = out.clip;
    out.before = view.previous_view_proj * (inst.previous_model * before);
    return out;
}

@fragment
fn fs_object_velocity(in: VelocityVaryings) -> @location(0) vec4f {
    return vec4f(motion_pixels(in.now, in.before), 0.0, 0.0);
}
