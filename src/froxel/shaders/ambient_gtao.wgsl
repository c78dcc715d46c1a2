// Indirect light with GTAO (render/passes/gtao.py): its visibility multiplies the material's
// occlusion and its bent normal (world space, in the `ao` texture's xyz) gathers the diffuse
// irradiance. Direct light and emission are untouched.
fn ambient_radiance(s: Surface, c: ShadingContext, pixel: vec2f) -> vec3f {
    let visibility = textureLoad(ao, vec2i(pixel), 0);
    var occluded = s;
    occluded.occlusion = s.occlusion * saturate(visibility.w);
    let bent = select(s.N, normalize(visibility.xyz), dot(visibility.xyz, visibility.xyz) > 1e-6);
    return s.emissive + ibl_radiance_bent(occluded, c, bent);
}
