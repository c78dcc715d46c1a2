// The shadow AOV (render/passes/shadow_aov.py): the visibility shadow_visibility() gives a
// light at each pixel's surface (position and normal from the surface AOVs), and the cascade
// debug view: the cascade the first shadowed directional light reads there, in colour, blended
// as shading blends them, and darkened where that light is blocked.

const CASCADE_COLORS = array<vec3f, 4>(
    vec3f(1.0, 0.25, 0.2), vec3f(0.25, 0.85, 0.25), vec3f(0.25, 0.45, 1.0), vec3f(1.0, 0.85, 0.2)
);

fn luminance(c: vec3f) -> f32 {
    return dot(c, vec3f(0.2126, 0.7152, 0.0722));  // ITU-R BT.709
}

// The light adding the most illuminance (luminance, cosine-weighted) at P with normal N.
fn strongest_light(P: vec3f, N: vec3f) -> u32 {
    var best = SHADOW_NONE;
    var most = 0.0;
    for (var i = 0u; i < frame.light_count; i++) {
        let ls = sample_light(lights[i], P);
        let value = luminance(ls.illuminance) * dot(N, ls.L);
        if (value > most) {
            best = i;
            most = value;
        }
    }
    return best;
}

fn cascade_color(P: vec3f, N: vec3f) -> vec3f {
    for (var i = 0u; i < frame.directional_count; i++) {
        let shadow = lights[i].shadow;
        if (shadow == SHADOW_NONE) {
            continue;
        }
        let at = shadow_cascade_at(shadows[shadow], P);
        if (at.x < 0.0) {
            return vec3f(0.5);
        }
        let c = u32(at.x);
        let next = CASCADE_COLORS[min(c + 1u, 3u)];
        let color = mix(CASCADE_COLORS[c], next, at.y);
        return color * (0.3 + 0.7 * shadow_visibility(i, P, N));
    }
    return vec3f(0.5);
}

@compute @workgroup_size(8, 8)
fn cs_shadow_aov(@builtin(global_invocation_id) id: vec3u) {
    let size = vec2u(view.viewport.xy);
    if (any(id.xy >= size)) {
        return;
    }
    let texel = vec2i(id.xy);
    let n = textureLoad(normal, texel, 0);
    if (n.w < 0.5) {
        textureStore(shadow_out, texel, vec4f(1.0));
        textureStore(cascades_out, texel, vec4f(0.0));
        return;
    }
    let P = textureLoad(position_depth, texel, 0).xyz;
    let N = normalize(n.xyz);
    var light = params.light;
    if (light == SHADOW_NONE) {
        light = strongest_light(P, N);
    }
    var visibility = 1.0;
    let instance = textureLoad(ids, texel, 0).x;
    let receives = instance > 0u
        && (instances[instance - 1u].flags & INSTANCE_RECEIVES_SHADOWS) != 0u;
    if (light < frame.light_count && receives) {
        visibility = shadow_visibility(light, P, N);
    }
    textureStore(shadow_out, texel, vec4f(visibility, 0.0, 0.0, 1.0));
    textureStore(cascades_out, texel, vec4f(cascade_color(P, N), 1.0));
}
