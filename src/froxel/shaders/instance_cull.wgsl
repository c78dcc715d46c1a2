// GPU-driven drawing (render/passes/instance_cull.py): per frame and view, every instance is
// tested against the view frustum and, with occlusion culling, against depth pyramids in two
// phases (after Haar & Aaltonen 2015, "GPU-Driven Rendering Pipelines", and Karis 2021,
// "Nanite"): phase 1 draws what last frame's pyramid does not hide, phase 2 tests the rest
// against the pyramid of phase 1's depth and draws what it does not hide. Survivors are
// appended to their draw group's region of the instance list; cs_draw_args turns the group
// counters into indexed-indirect records.

// 0: frustum, then last frame's pyramid (hiz_prev) through last frame's view-projection;
// 1: this frame's phase-1 pyramid (hiz) for the instances phase 0 left to retry.
override PHASE: u32 = 0u;
override FRUSTUM: bool = true;  // false: every instance survives (drawing without culling)
override OCCLUSION: bool = false;
// Records cs_draw_args writes: 0 phase 1 (and the frame's, without occlusion), 1 phase 2.
override ARGS: u32 = 0u;
// The compute rasteriser's work (raster.wgsl): a chunk of 64 triangles per surviving instance.
override RASTER_CHUNKS: bool = false;
const CHUNK_TRIANGLES: u32 = 64u;

fn add_stat(slot: u32) {
    atomicAdd(&instance_stats[slot], 1u);
}

fn outside_frustum(lo: vec3f, hi: vec3f) -> bool {
    return outside_clip(lo, hi, view.view_proj);  // cull_box.wgsl
}

fn pyramid_texel(level: u32, xy: vec2u, size: vec2u) -> f32 {
    let s = hiz_level_size(size, level);
    let i = hiz_level_offset(size, level) + xy.y * s.x + xy.x;
    if (PHASE == 0u) {
        return hiz_prev[i];
    }
    return hiz[i];
}

// Behind the pyramid's farthest depth over the box's whole screen rectangle?
fn occluded(lo: vec3f, hi: vec3f, view_proj: mat4x4f) -> bool {
    let size = vec2u(view.viewport.xy);
    let b = project_box(lo, hi, view_proj, size);
    if (!b.valid) {
        return false;
    }
    let span = vec2u(b.rect.zw - b.rect.xy) + 1u;
    let widest = max(span.x, span.y);
    // The level whose texels are at least as wide as the rectangle: it touches <= 2x2 of them.
    let level = min(select(firstLeadingBit(widest - 1u) + 1u, 0u, widest <= 1u),
                    cull.hiz_levels - 1u);
    let t0 = vec2u(b.rect.xy) >> vec2u(level);
    let t1 = vec2u(b.rect.zw) >> vec2u(level);
    var farthest = HIZ_NONE;
    for (var y = t0.y; y <= t1.y; y++) {
        for (var x = t0.x; x <= t1.x; x++) {
            farthest = min(farthest, pyramid_texel(level, vec2u(x, y), size));
        }
    }
    return b.depth < farthest;
}

@compute @workgroup_size(64)
fn cs_cull(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x + id.y * 65535u * 64u;
    if (i >= frame.instance_count) {
        return;
    }
    let inst = instances[i];
    if (PHASE == 0u) {
        draw_instances[i] = i;  // the identity part of the instance list
        if (FRUSTUM && outside_frustum(inst.bounds_min, inst.bounds_max)) {
            cull_state[i] = CULL_STATE_CULLED;
            add_stat(INSTANCE_STAT_FRUSTUM);
            return;
        }
        if (OCCLUSION && occluded(inst.bounds_min, inst.bounds_max, view.previous_view_proj)) {
            cull_state[i] = CULL_STATE_RETRY;
            add_stat(INSTANCE_STAT_RETRY);
            return;
        }
        cull_state[i] = CULL_STATE_DRAWN;
        add_stat(INSTANCE_STAT_FIRST);
    } else {
        if (cull_state[i] != CULL_STATE_RETRY) {
            return;
        }
        if (occluded(inst.bounds_min, inst.bounds_max, view.view_proj)) {
            add_stat(INSTANCE_STAT_OCCLUDED);
            return;
        }
        cull_state[i] = CULL_STATE_DRAWN;
        add_stat(INSTANCE_STAT_SECOND);
    }
    let g = inst.group;
    let slot = atomicAdd(&group_counts[g], 1u);
    draw_instances[frame.instance_count + draw_groups[g].first + slot] = i;
    // Transparent groups are drawn by the transparent pass, never into depth or ids.
    if (RASTER_CHUNKS && draw_groups[g].transparent == 0u) {
        let chunks = (inst.index_count / 3u + CHUNK_TRIANGLES - 1u) / CHUNK_TRIANGLES;
        // Phase 2's chunks follow all of phase 1's.
        let base = select(0u, atomicLoad(&raster_chunk_counts[0]), PHASE == 1u);
        let at = base + atomicAdd(&raster_chunk_counts[PHASE], chunks);
        for (var c = 0u; c < chunks; c++) {
            raster_chunks[at + c] = vec2u(i, c * CHUNK_TRIANGLES);
        }
    }
}

// Records of one record set (phase 1, phase 2, the frame's): fixed, one per group at
// records * group_count + g; and packed, the non-empty ones of each bucket from the bucket's
// first group on (after the fixed records of all three sets), counted in bucket_counts.
fn emit(records: u32, g: u32, group: DrawGroup, instance_count: u32, first_instance: u32) {
    write_record(records * cull.group_count + g, group, instance_count, first_instance);
    if (instance_count > 0u) {
        let k = atomicAdd(&bucket_counts[records * cull.bucket_count + group.bucket], 1u);
        write_record((3u + records) * cull.group_count + group.bucket_first + k, group,
                     instance_count, first_instance);
    }
}

@compute @workgroup_size(64)
fn cs_draw_args(@builtin(global_invocation_id) id: vec3u) {
    let g = id.x + id.y * 65535u * 64u;
    if (g >= cull.group_count) {
        return;
    }
    let group = draw_groups[g];
    let total = atomicLoad(&group_counts[g]);
    let start = frame.instance_count + group.first;
    if (ARGS == 0u) {
        emit(0u, g, group, total, start);
        if (!OCCLUSION) {
            emit(2u, g, group, total, start);
        }
    } else {
        let first = draw_args[g * RECORD_WORDS + 1u];  // phase 1's instance count
        emit(1u, g, group, total - first, start + first);
        emit(2u, g, group, total, start);
    }
}
