// Exact transparency (render/passes/transparent.py, mode "exact"): each fragment of a
// transparent surface into its pixel's linked list; transparent_composite_lists.wgsl sorts them.

// The depth test is the shader's own: a fragment behind the opaque surface must not take a node
// (a depth attachment's test may run after the shader's side effects). A fragment the pool
// cannot hold goes to the weighted blended targets instead (docs/transparency.md).
@fragment
fn fs_exact(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> WeightedLayer {
    let pixel = vec2u(in.clip.xy);
    if (in.clip.z <= textureLoad(opaque_depth, pixel, 0)) {  // reversed Z: nearer is greater
        discard;
    }
    let layer = shade_transparent(in, front_facing);
    if (layer.color.a <= 0.0) {
        discard;
    }
    let index = atomicAdd(&stats[TRANSPARENCY_STAT_FRAGMENTS], 1u);
    if (index >= arrayLength(&nodes)) {
        return weighted(layer);
    }
    let head = pixel.y * u32(view.viewport.x) + pixel.x;
    let next = atomicExchange(&heads[head], index + 1u);
    nodes[index] = FragmentNode(pack_layer(layer.color), layer.view_depth, next);
    return WeightedLayer(vec4f(0.0), 0.0);
}
