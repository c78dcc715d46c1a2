// Background behind an MSAA-resolved image (compute): the resolved `surfaces` hold the
// coverage-weighted radiance of the samples that hit a surface (alpha = coverage), so the
// background fills the rest of each pixel: L = surfaces + (1 - coverage) background; a
// transparent background keeps the premultiplied colour and its coverage.

@compute @workgroup_size(8, 8)
fn cs_background_coverage(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(radiance);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let p = vec2i(id.xy);
    let surface = textureLoad(surfaces, p, 0);
    let coverage = saturate(surface.a);
    if (coverage >= 1.0 || environment.background == BACKGROUND_TRANSPARENT) {
        textureStore(radiance, p, vec4f(surface.rgb, coverage));
        return;
    }
    let uv = (vec2f(id.xy) + 0.5) / vec2f(size);
    let L = min(background_radiance(view_ray_direction(uv)) * frame.exposure, vec3f(RADIANCE_MAX));
    textureStore(radiance, p, vec4f(surface.rgb + (1.0 - coverage) * L, 1.0));
}
