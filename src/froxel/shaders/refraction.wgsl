// Screen-space refraction of the opaque frame for transmissive surfaces (the transparent pass
// composes refraction_off.wgsl instead when the scene has none), as the Khronos Sample
// Renderer's getIBLVolumeRefraction: the view ray refracted through the volume, its exit point
// projected onto the opaque frame, which is sampled at the mip the roughness blurs to, tinted
// by the volume's Beer-Lambert transmittance and the base colour. Pre-exposed, like the frame.

fn transmitted_radiance(s: Surface) -> vec3f {
    let ray = volume_transmission_ray(s.N, s.V, s.thickness, s.ior);
    let exit = view.view_proj * vec4f(s.P + ray, 1.0);
    let ndc = exit.xy / exit.w;
    let uv = vec2f(0.5 + 0.5 * ndc.x, 0.5 - 0.5 * ndc.y);
    let width = f32(textureDimensions(transmission_source).x);
    let lod = transmission_lod(s.perceptual_roughness, s.ior, width);
    let L = textureSampleLevel(transmission_source, clamp_sampler, uv, lod).rgb;
    return L * volume_transmittance(length(ray), s.attenuation_color, s.attenuation_distance)
        * s.base_color;
}
