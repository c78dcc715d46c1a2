// Screen-space refraction of the opaque frame for transmissive surfaces (the transparent pass
// composes refraction_off.wgsl instead when the scene has none), as the Khronos Sample
// Renderer's getIBLVolumeRefraction: the view ray refracted through the volume, its exit point
// projected onto the opaque frame, which is sampled at the mip the roughness blurs to, tinted
// by the volume's Beer-Lambert transmittance and the base colour. Pre-exposed, like the frame.
// KHR_materials_dispersion refracts red, green and blue with their own IOR (the Sample
// Renderer's spread of (ior - 1) 0.025 dispersion either side of green).

fn refracted_radiance(s: Surface, ior: f32) -> vec3f {
    let ray = volume_transmission_ray(s.N, s.V, s.thickness, ior);
    let exit = view.view_proj * vec4f(s.P + ray, 1.0);
    let ndc = exit.xy / exit.w;
    let uv = vec2f(0.5 + 0.5 * ndc.x, 0.5 - 0.5 * ndc.y);
    let width = f32(textureDimensions(transmission_source).x);
    let lod = transmission_lod(s.perceptual_roughness, ior, width);
    let L = textureSampleLevel(transmission_source, clamp_sampler, uv, lod).rgb;
    return L * volume_transmittance(length(ray), s.attenuation_color, s.attenuation_distance);
}

fn transmitted_radiance(s: Surface) -> vec3f {
    var L = refracted_radiance(s, s.ior);
    if (has_lobe(s, MATERIAL_LOBE_DISPERSION)) {
        let spread = dispersion_ior_spread(s.ior, s.dispersion);
        L = vec3f(refracted_radiance(s, s.ior - spread).r, L.g,
                  refracted_radiance(s, s.ior + spread).b);
    }
    return L * s.base_color;
}
