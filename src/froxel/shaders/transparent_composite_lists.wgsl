// Exact transparency's composite (render/passes/transparent_composite.py, mode "exact"): the
// pixel's linked list sorted, its nearest TRANSPARENCY_LAYERS fragments composited back to front
// "over" the frame, after the rest (the fragments past those layers, and those the node pool
// could not hold) resolved order-independently right over the frame.

@compute @workgroup_size(8, 8)
fn cs_exact(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(opaque);
    if (any(id.xy >= size)) {
        return;
    }
    let p = vec2i(id.xy);
    // The nearest layers, ascending in view depth (insertion sort while walking the list).
    var depth: array<f32, TRANSPARENCY_LAYERS>;
    var color: array<vec4f, TRANSPARENCY_LAYERS>;
    var n = 0u;
    var tail_accum = textureLoad(accum, p, 0);  // the pool's overflow, from the fragment stage
    var tail_revealage = textureLoad(revealage, p, 0).r;
    var tail = 0u;
    var node = heads[id.y * size.x + id.x];
    let capacity = arrayLength(&nodes);
    for (var step = 0u; node != 0u && step < capacity; step++) {
        let f = nodes[node - 1u];
        node = f.next;
        var c = unpack_layer(f.color);
        var d = f.view_depth;
        if (n == TRANSPARENCY_LAYERS) {
            if (d >= depth[n - 1u]) {
                tail_accum += c * oit_weight(d, c.a);
                tail_revealage *= 1.0 - c.a;
                tail++;
                continue;
            }
            // The farthest kept layer makes room for this nearer one.
            n--;
            tail_accum += color[n] * oit_weight(depth[n], color[n].a);
            tail_revealage *= 1.0 - color[n].a;
            tail++;
        }
        var j = n;
        while (j > 0u && depth[j - 1u] > d) {
            depth[j] = depth[j - 1u];
            color[j] = color[j - 1u];
            j--;
        }
        depth[j] = d;
        color[j] = c;
        n++;
    }
    var out = resolve_weighted(tail_accum, tail_revealage, textureLoad(opaque, p, 0));
    for (var k = n; k > 0u; k--) {
        out = over(color[k - 1u], out);
    }
    textureStore(radiance_out, p, out);
    if (tail > 0u) {
        atomicAdd(&stats[TRANSPARENCY_STAT_TAIL_PIXELS], 1u);
        atomicAdd(&stats[TRANSPARENCY_STAT_TAIL_FRAGMENTS], tail);
    }
}
