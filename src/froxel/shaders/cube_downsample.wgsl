// One mip level of a cube map from the level above it: the mean of each 2x2 block, per face
// (compute). Faces are filtered independently; seams are left to the sampler's seamless
// cube filtering.


@compute @workgroup_size(8, 8, 1)
fn cs_cube_downsample(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(destination).x;
    if (id.x >= size || id.y >= size) {
        return;
    }
    let p = vec2i(id.xy) * 2;
    let layer = i32(id.z);
    let sum = textureLoad(source, p, layer, 0) + textureLoad(source, p + vec2i(1, 0), layer, 0)
            + textureLoad(source, p + vec2i(0, 1), layer, 0)
            + textureLoad(source, p + vec2i(1, 1), layer, 0);
    textureStore(destination, vec2i(id.xy), layer, sum * 0.25);
}
