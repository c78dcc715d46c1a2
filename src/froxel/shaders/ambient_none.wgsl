// Indirect light without screen-space ambient occlusion (the material's occlusion only).
fn ambient_radiance(s: Surface, c: ShadingContext, pixel: vec2f) -> vec3f {
    return unlit_radiance(s, c);
}
