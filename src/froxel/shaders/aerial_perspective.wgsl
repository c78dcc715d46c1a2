// Aerial perspective (compute; Hillaire 2020, sec. 5.4): a surface at distance t along
// direction d is seen through the air: L T(d, t) + S(d, t), S the light the air scatters
// towards the camera, from the environment's LUT (layers end at aerial_slice_distance; the
// air before the first one is interpolated from zero). Scene units are metres
// (environment.km_per_unit), the observer is at the sky's altitude. RADIANCE_MAX is the
// brightest value the target's format holds (as in background.wgsl).

override RADIANCE_MAX: f32 = 65504.0;

@compute @workgroup_size(8, 8)
fn cs_aerial_perspective(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(radiance);
    if (any(id.xy >= size)) {
        return;
    }
    let p = vec2i(id.xy);
    let c = textureLoad(surfaces, p, 0);
    let depth = textureLoad(depth_texture, p, 0);
    if (depth <= 0.0 || environment.aerial_perspective == 0u) {
        textureStore(radiance, p, c);
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let P = world_from_depth(depth, uv);
    let to_surface = P - select(view.camera_position, world_from_depth(1.0, uv),
                                view.orthographic != 0u);
    let t = length(to_surface) * environment.km_per_unit;
    let d = environment_direction(normalize(to_surface));
    let sun = environment_direction(environment.sun_direction);
    let lut_uv = sky_view_uv(d, sun);
    let slices = f32(textureNumLayers(aerial_perspective_lut));
    // The inverse of aerial_slice_distance: slice k ends at max ((k + 1) / n)^2.
    let x = sqrt(saturate(t / environment.aerial_max_km)) * slices - 1.0;
    let k = clamp(floor(x), -1.0, slices - 2.0);
    let f = saturate(x - k);
    let before = select(
        textureSampleLevel(aerial_perspective_lut, clamp_sampler, lut_uv, i32(max(k, 0.0)), 0.0),
        vec4f(0.0, 0.0, 0.0, 1.0),  // no air at the camera
        k < 0.0);
    let after = textureSampleLevel(aerial_perspective_lut, clamp_sampler, lut_uv, i32(k + 1.0),
                                   0.0);
    let air = mix(before, after, f);
    let L = c.rgb * air.a + air.rgb * environment.intensity * frame.exposure;
    textureStore(radiance, p, vec4f(min(L, vec3f(RADIANCE_MAX)), c.a));
}
