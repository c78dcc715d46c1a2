// What instance culling (instance_cull.wgsl) and the shadow maps' culling (shadow_cull.wgsl)
// share: the frustum test of an instance's world box and the indexed-indirect record of a
// draw group.

const RECORD_WORDS: u32 = 5u;

// Is the world box outside one plane of the clip volume of `view_proj` (reversed Z), with a
// margin for rounding?
fn outside_clip(lo: vec3f, hi: vec3f, view_proj: mat4x4f) -> bool {
    var out_l = true;
    var out_r = true;
    var out_b = true;
    var out_t = true;
    var out_n = true;
    var out_f = true;
    for (var c = 0u; c < 8u; c++) {
        let corner = select(lo, hi, vec3<bool>((c & 1u) != 0u, (c & 2u) != 0u, (c & 4u) != 0u));
        let p = view_proj * vec4f(corner, 1.0);
        let w = p.w + 1e-4 * abs(p.w) + 1e-7;
        out_l = out_l && p.x < -w;
        out_r = out_r && p.x > w;
        out_b = out_b && p.y < -w;
        out_t = out_t && p.y > w;
        out_n = out_n && p.z > w;  // reversed Z: the near plane is z = w
        out_f = out_f && p.z < -(1e-4 * abs(p.w) + 1e-7);
    }
    return out_l || out_r || out_b || out_t || out_n || out_f;
}

// Record `at` of draw_args: `instance_count` instances of group g from `first_instance` on.
fn write_record(at: u32, g: DrawGroup, instance_count: u32, first_instance: u32) {
    let base = at * RECORD_WORDS;
    draw_args[base] = g.index_count;
    draw_args[base + 1u] = instance_count;
    draw_args[base + 2u] = g.first_index;
    draw_args[base + 3u] = g.base_vertex;
    draw_args[base + 4u] = first_instance;
}
