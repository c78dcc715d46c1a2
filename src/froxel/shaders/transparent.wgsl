// Transparent surfaces (render/passes/transparent.py): the fragment's surface_at shaded as an
// opaque one would be (IBL, emission, the cluster's lights through shade_light), plus the
// transmitted opaque frame (refraction.wgsl); alpha (coverage, alpha mode BLEND only) scales
// all of it. fs_sorted blends it "over" the frame, fs_weighted into the weighted blended
// targets (fs_exact of transparent_lists.wgsl into the pixel's linked list). Lights reach a
// transparent surface only through shade_light(), as they reach opaque ones: a shadow term
// there applies to both.

struct TransparentLayer {
    color: vec4f,     // premultiplied: pre-exposed radiance x alpha, alpha
    view_depth: f32,
}

fn shade_transparent(in: MeshVaryings, front_facing: bool) -> TransparentLayer {
    var s = surface_from_mesh(in, front_facing);
    s.thickness = instance_thickness(in.instance, s.thickness);
    let c = shading_context(s);
    let view_depth = -(view.view * vec4f(s.P, 1.0)).z;
    var L = (s.emissive + indirect_light(s, c, in.clip.xy)
        + direct_radiance(s, c, in.clip.xy, view_depth)) * frame.exposure;
    if (s.transmission > 0.0) {
        // The part of the dielectric base layer that transmits (ibl.wgsl ibl_weights), under
        // what a sheen or clearcoat over it lets through.
        L += s.transmission * ibl_weights(s, c).base * transmitted_radiance(s)
            * layer_transmittance(s, c);
    }
    var alpha = 1.0;
    if (materials[in.material].alpha_mode == ALPHA_BLEND) {
        alpha = s.alpha;
    }
    return TransparentLayer(vec4f(L * alpha, alpha), view_depth);
}

struct WeightedLayer {
    @location(0) accum: vec4f,
    @location(1) revealage: f32,
}

fn weighted(layer: TransparentLayer) -> WeightedLayer {
    let w = oit_weight(layer.view_depth, layer.color.a);
    return WeightedLayer(layer.color * w, layer.color.a);
}

@fragment
fn fs_sorted(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> @location(0) vec4f {
    return shade_transparent(in, front_facing).color;
}

@fragment
fn fs_weighted(in: MeshVaryings, @builtin(front_facing) front_facing: bool) -> WeightedLayer {
    return weighted(shade_transparent(in, front_facing));
}
