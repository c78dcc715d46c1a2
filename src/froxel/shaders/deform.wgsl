// Vertex deformation (render/scene_gpu/deform.py): every vertex of every deformed node's copy
// in the vertex store, from the rest pose. glTF 2.0 sec. 3.7.2.2 and 3.7.3: morph targets
// first (the weighted sum of each target's displacements, with the node's weights), then the
// skin (the weighted sum of up to 8 joint matrices, in the node's space). Positions and
// tangents transform with the blended matrix, normals with its inverse transpose; both are
// renormalised. The tangent's handedness is kept: a skin that mirrors flips the instance's
// INSTANCE_MIRRORED flag instead, which raster and compute passes already apply.

// The blended skinning matrix of one vertex: sum over its 8 influences of weight * joint.
fn skin_matrix(job: DeformJob, v: u32) -> mat4x4f {
    let s = influences[job.influence_base + v];
    var m = mat4x4f(vec4f(0.0), vec4f(0.0), vec4f(0.0), vec4f(0.0));
    for (var k = 0u; k < 8u; k++) {
        let w = select(s.weights0[k & 3u], s.weights1[k & 3u], k >= 4u);
        if (w != 0.0) {
            let joint = (s.joints[k / 2u] >> (16u * (k & 1u))) & 0xffffu;
            m += joint_matrices[job.joint_base + joint] * w;
        }
    }
    return m;
}

// Inverse transpose of m applied to a normal, up to a positive scale: the cofactor matrix
// (columns c1 x c2, c2 x c0, c0 x c1) times the sign of the determinant. Unlike the inverse it
// stays finite for singular matrices.
fn transform_normal(m: mat3x3f, n: vec3f) -> vec3f {
    let cofactor = mat3x3f(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
    return select(1.0, -1.0, determinant(m) < 0.0) * (cofactor * n);
}

// v / |v|, or 0 for a zero vector (primitives without normals or tangents store zeros).
fn normalize_or_zero(v: vec3f) -> vec3f {
    let length2 = dot(v, v);
    return select(vec3f(0.0), v * inverseSqrt(length2), length2 > 1e-30);
}

@compute @workgroup_size(DEFORM_WORKGROUP)
fn cs_deform(@builtin(workgroup_id) group_id: vec3u, @builtin(num_workgroups) groups: vec3u,
             @builtin(local_invocation_index) lane: u32) {
    let job_index = group_jobs[group_id.x + group_id.y * groups.x];
    if (job_index == DEFORM_NO_JOB) {
        return;
    }
    let job = jobs[job_index];
    let v = (group_id.x + group_id.y * groups.x - job.first_group) * DEFORM_WORKGROUP + lane;
    if (v >= job.vertex_count) {
        return;
    }
    let rest = rest_vertices[job.rest_base + v];
    var p = vec3_of(rest.position);
    var n = vec3_of(rest.normal);
    var t = vec3f(rest.tangent[0], rest.tangent[1], rest.tangent[2]);
    for (var k = 0u; k < job.target_count; k++) {
        let w = morph_weights[job.weight_base + k];
        if (w != 0.0) {
            let d = morph_deltas[job.target_base + k * job.vertex_count + v];
            p += w * vec3_of(d.position);
            n += w * vec3_of(d.normal);
            t += w * vec3_of(d.tangent);
        }
    }
    if (job.skinned != 0u) {
        let m = skin_matrix(job, v);
        let linear = mat3x3f(m[0].xyz, m[1].xyz, m[2].xyz);
        p = linear * p + m[3].xyz;
        n = transform_normal(linear, n);
        t = linear * t;
    }
    let out = job.out_base + v;
    vertex_positions[out].position = array<f32, 3>(p.x, p.y, p.z);
    n = normalize_or_zero(n);
    t = normalize_or_zero(t);
    vertex_attributes[out].normal = array<f32, 3>(n.x, n.y, n.z);
    vertex_attributes[out].tangent = array<f32, 4>(t.x, t.y, t.z, rest.tangent[3]);
}
