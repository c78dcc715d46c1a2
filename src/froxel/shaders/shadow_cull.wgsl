// GPU culling of the shadow views drawn this frame (render/passes/shadow_maps.py): one
// dispatch tests every instance against every such view (global_invocation_id.z: the view's
// slot, shadow_slots[slot] its ShadowView record) and appends the casters that meet it to its
// group's region of the slot's part of the instance list; a second writes one
// indexed-indirect record per slot and draw group. Slot s's regions start at
// instance_count * (1 + s) (the identity comes first, render/draw_list.py), its records at
// s * group_count.

@compute @workgroup_size(64)
fn cs_shadow_cull(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x + id.y * 65535u * 64u;
    let n = frame.instance_count;
    if (i >= n) {
        return;
    }
    let slot = id.z;
    if (slot == 0u) {
        draw_instances[i] = i;
    }
    let inst = instances[i];
    let g = inst.group;
    // Transparent surfaces cast no maps (docs/shadows.md), nor nodes that cast no shadows.
    if ((inst.flags & INSTANCE_CASTS_SHADOWS) == 0u || draw_groups[g].transparent != 0u) {
        return;
    }
    if (outside_clip(inst.bounds_min, inst.bounds_max, shadow_views[shadow_slots[slot]].view_proj)) {
        return;
    }
    let at = atomicAdd(&group_counts[slot * cull.group_count + g], 1u);
    draw_instances[n * (1u + slot) + draw_groups[g].first + at] = i;
}

@compute @workgroup_size(64)
fn cs_shadow_draw_args(@builtin(global_invocation_id) id: vec3u) {
    let g = id.x + id.y * 65535u * 64u;
    if (g >= cull.group_count) {
        return;
    }
    let slot = id.z;
    let group = draw_groups[g];
    let count = atomicLoad(&group_counts[slot * cull.group_count + g]);
    write_record(slot * cull.group_count + g, group, count,
                 frame.instance_count * (1u + slot) + group.first);
}
