// Equirectangular radiance map -> mip 0 of a cube map (compute; one invocation per texel).
// Each cube texel averages SUPERSAMPLE^2 bilinear taps so a map much finer than the cube is
// filtered rather than point-sampled. Values are clamped to what the target format holds.

// The largest radiance the cube's format holds (passes/equirect_to_cube.py CUBE_MAX).
override CUBE_MAX: f32 = 65504.0;
override SUPERSAMPLE: u32 = 1u;


// Texel of the map, wrapping in u (longitude) and clamping in v (latitude).
fn equirect_texel(p: vec2i, size: vec2i) -> vec3f {
    let x = ((p.x % size.x) + size.x) % size.x;
    let y = clamp(p.y, 0, size.y - 1);
    return textureLoad(equirect, vec2i(x, y), 0).rgb;
}

// Bilinear interpolation between texel centres at (u, v).
fn equirect_bilinear(uv: vec2f) -> vec3f {
    let size = vec2i(textureDimensions(equirect));
    let p = uv * vec2f(size) - 0.5;
    let p0 = vec2i(floor(p));
    let f = p - floor(p);
    let a = mix(equirect_texel(p0, size), equirect_texel(p0 + vec2i(1, 0), size), f.x);
    let b = mix(equirect_texel(p0 + vec2i(0, 1), size), equirect_texel(p0 + vec2i(1, 1), size), f.x);
    return mix(a, b, f.y);
}

@compute @workgroup_size(8, 8, 1)
fn cs_equirect_to_cube(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(cube).x;
    if (id.x >= size || id.y >= size) {
        return;
    }
    var sum = vec3f(0.0);
    for (var j = 0u; j < SUPERSAMPLE; j++) {
        for (var i = 0u; i < SUPERSAMPLE; i++) {
            let sub = (vec2f(f32(i), f32(j)) + 0.5) / f32(SUPERSAMPLE);
            let st = (vec2f(id.xy) + sub) / f32(size) * 2.0 - 1.0;
            let d = normalize(cube_face_direction(id.z, st.x, st.y));
            sum += equirect_bilinear(equirect_uv(d));
        }
    }
    let L = sum / f32(SUPERSAMPLE * SUPERSAMPLE);
    textureStore(cube, vec2i(id.xy), i32(id.z), vec4f(min(L, vec3f(CUBE_MAX)), 1.0));
}
