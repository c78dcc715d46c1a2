// The sky into mip 0 of the environment's source cube (compute): the sky-view LUT along each
// texel's direction. The sun's disk is not in the map: the renderer adds the sun as a
// directional light and the background draws its disk.

@compute @workgroup_size(8, 8, 1)
fn cs_sky(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(cube).x;
    if (id.x >= size || id.y >= size) {
        return;
    }
    let d = cube_texel_direction(id.z, id.xy, size);
    let uv = sky_view_uv(d, atmosphere.sun_direction);
    let L = textureSampleLevel(sky_view_lut, sky_sampler, uv, 0.0).rgb;
    textureStore(cube, vec2i(id.xy), i32(id.z), vec4f(L, 1.0));
}
