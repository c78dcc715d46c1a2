// Depth pyramid levels (hiz.wgsl) from the view's depth or from a finer level: one workgroup
// reduces a 64x64 block of level HIZ_BASE to levels HIZ_BASE + 1 .. HIZ_BASE + 6 in workgroup
// memory, so a 1080p pyramid takes two dispatches (a single-pass downsampler after AMD's
// FidelityFX SPD, without its atomics).

// The level read: 0 reads the view's depth (load_scene_depth: a depth texture or the compute
// rasteriser's buffer) and writes level 0 as a copy of it.
override HIZ_BASE: u32 = 0u;

var<workgroup> reduced: array<f32, 256>;

fn hiz_source(xy: vec2u, size: vec2u) -> f32 {
    let s = hiz_level_size(size, HIZ_BASE);
    if (any(xy >= s)) {
        return HIZ_NONE;
    }
    if (HIZ_BASE == 0u) {
        return load_scene_depth(vec2i(xy));
    }
    return hiz[hiz_level_offset(size, HIZ_BASE) + xy.y * s.x + xy.x];
}

fn hiz_store(level: u32, xy: vec2u, size: vec2u, value: f32) {
    let s = hiz_level_size(size, level);
    if (level < cull.hiz_levels && all(xy < s)) {
        hiz[hiz_level_offset(size, level) + xy.y * s.x + xy.x] = value;
    }
}

fn min4(a: f32, b: f32, c: f32, d: f32) -> f32 {
    return min(min(a, b), min(c, d));
}

@compute @workgroup_size(16, 16)
fn cs_hiz_build(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u) {
    let size = vec2u(view.viewport.xy);
    let origin = wg.xy * 64u + lid.xy * 4u;  // this thread's 4x4 texels of level HIZ_BASE
    var v: array<f32, 16>;
    for (var k = 0u; k < 16u; k++) {
        let xy = origin + vec2u(k % 4u, k / 4u);
        v[k] = hiz_source(xy, size);
        if (HIZ_BASE == 0u) {
            hiz_store(0u, xy, size, v[k]);
        }
    }
    var quads: array<f32, 4>;
    for (var q = 0u; q < 4u; q++) {
        let c = (q / 2u) * 8u + (q % 2u) * 2u;  // top-left of quad q in the 4x4 block
        quads[q] = min4(v[c], v[c + 1u], v[c + 4u], v[c + 5u]);
        hiz_store(HIZ_BASE + 1u, origin / 2u + vec2u(q % 2u, q / 2u), size, quads[q]);
    }
    var value = min4(quads[0], quads[1], quads[2], quads[3]);
    hiz_store(HIZ_BASE + 2u, wg.xy * 16u + lid.xy, size, value);
    reduced[lid.y * 16u + lid.x] = value;
    workgroupBarrier();
    var n = 8u;
    for (var level = HIZ_BASE + 3u; level <= HIZ_BASE + 6u; level++) {
        let reducing = all(lid.xy < vec2u(n));
        if (reducing) {
            let c = lid.y * 32u + lid.x * 2u;  // (2y, 2x) in the 16-wide array
            value = min4(reduced[c], reduced[c + 1u], reduced[c + 16u], reduced[c + 17u]);
        }
        workgroupBarrier();
        if (reducing) {
            reduced[lid.y * 16u + lid.x] = value;
            hiz_store(level, wg.xy * n + lid.xy, size, value);
        }
        workgroupBarrier();
        n = n / 2u;
    }
}
