// glTF 2.0 metallic-roughness materials at a surface point, shared by raster and compute
// passes: surface_at(material, attributes, uv_gradients) samples the material's textures from
// the scene's texture arrays with explicit gradients, so a compute pass (which has no
// derivatives) filters them exactly as a fragment shader does, and no sample depends on
// implicit derivatives after a storage-buffer load (lavapipe returns garbage for those in
// helper invocations).

// The interpolated attributes of a surface point, in world space.
struct SurfaceAttributes {
    P: vec3f,          // position
    normal: vec3f,     // vertex normal (not normalised)
    tangent: vec4f,    // xyz tangent, w = bitangent sign (handedness, mirroring applied)
    uv0: vec2f,
    uv1: vec2f,
    color: vec4f,      // vertex colour (linear)
    front_facing: bool,
}

// Screen-space derivatives of both texture coordinate sets (per pixel step in x and y).
struct UvGradients {
    uv0_dx: vec2f,
    uv0_dy: vec2f,
    uv1_dx: vec2f,
    uv1_dy: vec2f,
}

fn has_texture(m: MaterialParams, slot: u32) -> bool {
    return (m.texture_mask & (1u << slot)) != 0u;
}

// Material texture `t` (bucket * TEXTURE_LAYER_RANGE + layer: render/scene_gpu/textures.py).
// One case per texture array (TEXTURE_BUCKETS of them).
fn sample_material_texture(t: u32, uv: vec2f, ddx: vec2f, ddy: vec2f) -> vec4f {
    let layer = i32(t % TEXTURE_LAYER_RANGE);
    switch t / TEXTURE_LAYER_RANGE {
        case 0u: {
            return textureSampleGrad(material_textures_0, material_samplers_0, uv, layer, ddx, ddy);
        }
        case 1u: {
            return textureSampleGrad(material_textures_1, material_samplers_1, uv, layer, ddx, ddy);
        }
        case 2u: {
            return textureSampleGrad(material_textures_2, material_samplers_2, uv, layer, ddx, ddy);
        }
        case 3u: {
            return textureSampleGrad(material_textures_3, material_samplers_3, uv, layer, ddx, ddy);
        }
        case 4u: {
            return textureSampleGrad(material_textures_4, material_samplers_4, uv, layer, ddx, ddy);
        }
        case 5u: {
            return textureSampleGrad(material_textures_5, material_samplers_5, uv, layer, ddx, ddy);
        }
        case 6u: {
            return textureSampleGrad(material_textures_6, material_samplers_6, uv, layer, ddx, ddy);
        }
        default: {
            return textureSampleGrad(material_textures_7, material_samplers_7, uv, layer, ddx, ddy);
        }
    }
}

// KHR_texture_transform: uv' = (T R S) (u, v, 1) on the texture's TEXCOORD set; the
// gradients go through the linear part of the same transform. Without a texture: `fallback`.
fn material_texture(m: MaterialParams, slot: u32, a: SurfaceAttributes, g: UvGradients,
                    fallback: vec4f) -> vec4f {
    if (!has_texture(m, slot)) {
        return fallback;
    }
    let t = m.uv[slot];
    let second = t.texcoord == 1u;
    let uv = vec3f(select(a.uv0, a.uv1, second), 1.0);
    let dx = select(g.uv0_dx, g.uv1_dx, second);
    let dy = select(g.uv0_dy, g.uv1_dy, second);
    let linear = mat2x2f(vec2f(t.row0.x, t.row1.x), vec2f(t.row0.y, t.row1.y));
    return sample_material_texture(t.texture, vec2f(dot(t.row0, uv), dot(t.row1, uv)),
                                   linear * dx, linear * dy);
}

// glTF 2.0 sec. 3.9.2: base colour = factor x texture x vertex colour; its alpha is the
// coverage alpha modes test.
fn material_base_color(m: MaterialParams, a: SurfaceAttributes, g: UvGradients) -> vec4f {
    return m.base_color_factor * material_texture(m, TEXTURE_BASE_COLOR, a, g, vec4f(1.0))
        * a.color;
}

// The tangent frame of a surface point (glTF 3.7.2.1): the vertex normal, and the tangent made
// perpendicular to it with bitangent = cross(normal, tangent.xyz) * tangent.w; has_tangent is
// false where the primitive has no tangents.
struct TangentFrame {
    T: vec3f,
    B: vec3f,
    Ng: vec3f,
    has_tangent: bool,
}

fn tangent_frame(a: SurfaceAttributes) -> TangentFrame {
    var f: TangentFrame;
    f.Ng = normalize(a.normal);
    let t_len = length(a.tangent.xyz);
    f.has_tangent = t_len > 0.0;
    if (f.has_tangent) {
        let T0 = a.tangent.xyz / t_len;
        f.T = normalize(T0 - f.Ng * dot(f.Ng, T0));
        f.B = cross(f.Ng, f.T) * a.tangent.w;
    }
    return f;
}

// glTF 3.9.3: the normal of normal texture `slot` (tangent space, xy scaled by `scale`), or the
// vertex normal without that texture or without tangents.
fn mapped_normal(m: MaterialParams, slot: u32, scale: f32, f: TangentFrame,
                 a: SurfaceAttributes, g: UvGradients) -> vec3f {
    if (!has_texture(m, slot) || !f.has_tangent) {
        return f.Ng;
    }
    let nt = material_texture(m, slot, a, g, vec4f(0.5, 0.5, 1.0, 1.0));
    let n = (nt.xyz * 2.0 - 1.0) * vec3f(scale, scale, 1.0);
    let mapped = f.T * n.x + f.B * n.y + f.Ng * n.z;
    if (dot(mapped, mapped) > 0.0) {
        return normalize(mapped);
    }
    return f.Ng;
}

// The extension lobes' inputs (MaterialParams.lobes; docs/shading.md, "Material extensions"),
// after the shading normal s.N is known: KHR_materials_ior's F0 and KHR_materials_specular's
// weight and colour; transmission and volume (thickness still in object space:
// instance_thickness); clearcoat (its own normal map, or the vertex normal), sheen,
// iridescence, anisotropy (its direction in the tangent frame, made perpendicular to s.N) and
// dispersion; KHR_materials_unlit makes the base colour the surface's only radiance.
fn material_lobes(m: MaterialParams, a: SurfaceAttributes, g: UvGradients, f: TangentFrame,
                  face: f32, s: ptr<function, Surface>) {
    (*s).lobes = m.lobes;
    (*s).ior = m.ior;
    var specular_color = vec3f(1.0);
    (*s).specular = m.specular;
    if ((m.lobes & MATERIAL_LOBE_SPECULAR) != 0u) {
        (*s).specular *= material_texture(m, TEXTURE_SPECULAR, a, g, vec4f(1.0)).a;
        specular_color = m.specular_color
            * material_texture(m, TEXTURE_SPECULAR_COLOR, a, g, vec4f(1.0)).rgb;
    }
    (*s).f0 = min(vec3f(F0_from_ior(m.ior, 1.0)) * specular_color, vec3f(1.0));
    if ((m.lobes & MATERIAL_LOBE_TRANSMISSION) != 0u) {
        (*s).transmission = m.transmission
            * material_texture(m, TEXTURE_TRANSMISSION, a, g, vec4f(1.0)).r;
    }
    if ((m.lobes & MATERIAL_LOBE_VOLUME) != 0u) {
        (*s).thickness = vec3f(m.thickness
            * material_texture(m, TEXTURE_THICKNESS, a, g, vec4f(1.0)).g);
        (*s).attenuation_color = m.attenuation_color;
        (*s).attenuation_distance = m.attenuation_distance;
    }
    if ((m.lobes & MATERIAL_LOBE_CLEARCOAT) != 0u) {
        (*s).clearcoat = m.clearcoat * material_texture(m, TEXTURE_CLEARCOAT, a, g, vec4f(1.0)).r;
        (*s).clearcoat_roughness = saturate(m.clearcoat_roughness
            * material_texture(m, TEXTURE_CLEARCOAT_ROUGHNESS, a, g, vec4f(1.0)).g);
        (*s).clearcoat_N = mapped_normal(m, TEXTURE_CLEARCOAT_NORMAL, m.clearcoat_normal_scale,
                                         f, a, g) * face;
    }
    if ((m.lobes & MATERIAL_LOBE_SHEEN) != 0u) {
        (*s).sheen_color = m.sheen_color
            * material_texture(m, TEXTURE_SHEEN_COLOR, a, g, vec4f(1.0)).rgb;
        (*s).sheen_roughness = saturate(m.sheen_roughness
            * material_texture(m, TEXTURE_SHEEN_ROUGHNESS, a, g, vec4f(1.0)).a);
    }
    if ((m.lobes & MATERIAL_LOBE_IRIDESCENCE) != 0u) {
        (*s).iridescence = m.iridescence
            * material_texture(m, TEXTURE_IRIDESCENCE, a, g, vec4f(1.0)).r;
        (*s).iridescence_ior = m.iridescence_ior;
        // Without a thickness texture the film is iridescenceThicknessMaximum thick.
        (*s).iridescence_thickness = mix(m.iridescence_thickness_min, m.iridescence_thickness_max,
            material_texture(m, TEXTURE_IRIDESCENCE_THICKNESS, a, g, vec4f(1.0)).g);
    }
    if ((m.lobes & MATERIAL_LOBE_ANISOTROPY) != 0u) {
        // Texel (1, 0.5) points along the tangent; without a texture, strength is the factor.
        let t = material_texture(m, TEXTURE_ANISOTROPY, a, g, vec4f(1.0, 0.5, 1.0, 1.0));
        (*s).anisotropy = saturate(m.anisotropy * t.b);
        var T = f.T;
        var B = f.B;
        if (!f.has_tangent) {
            // No tangents to orient it: an arbitrary direction in the surface (glTF requires
            // tangents here; the loader makes them).
            let basis = orthonormal_basis(f.Ng);
            T = basis[0];
            B = basis[1];
        }
        let d = anisotropic_direction(T, B, m.anisotropy_rotation, t.rg);
        let in_plane = d - (*s).N * dot((*s).N, d);
        if (dot(in_plane, in_plane) > 1e-12) {
            (*s).anisotropy_T = normalize(in_plane);
        } else {
            (*s).anisotropy_T = orthonormal_basis((*s).N)[0];  // normal mapped onto T
        }
    }
    if ((m.lobes & MATERIAL_LOBE_DISPERSION) != 0u) {
        (*s).dispersion = m.dispersion;
    }
    if ((m.lobes & MATERIAL_LOBE_UNLIT) != 0u) {
        // KHR_materials_unlit: radiance = base colour; every reflecting and transmitting lobe
        // is zero (F0 = F90 = 0, black base), so every technique's lighting adds nothing.
        (*s).emissive = (*s).base_color;
        (*s).base_color = vec3f(0.0);
        (*s).metallic = 0.0;
        (*s).f0 = vec3f(0.0);
        (*s).specular = 0.0;
        (*s).transmission = 0.0;
        (*s).lobes = MATERIAL_LOBE_UNLIT;
    }
}

// glTF 2.0 sec. 3.9: material inputs at a surface point. Back faces of double-sided materials
// shade with reversed normals (sec. 3.9.6).
fn surface_at(material: u32, a: SurfaceAttributes, g: UvGradients) -> Surface {
    let m = materials[material];
    let color = material_base_color(m, a, g);
    let mr = material_texture(m, TEXTURE_METALLIC_ROUGHNESS, a, g, vec4f(1.0));
    let ao = material_texture(m, TEXTURE_OCCLUSION, a, g, vec4f(1.0));
    let em = material_texture(m, TEXTURE_EMISSIVE, a, g, vec4f(1.0));

    var s: Surface;
    s.alpha = color.a;
    s.base_color = color.rgb;
    s.metallic = saturate(m.metallic * mr.b);
    s.perceptual_roughness = saturate(m.roughness * mr.g);
    s.occlusion = 1.0 + m.occlusion_strength * (ao.r - 1.0);
    s.emissive = m.emissive * em.rgb;
    s.P = a.P;
    s.V = view_vector(s.P);
    s.receives_shadows = true;  // mesh passes apply the instance's flag (mesh.wgsl)
    let face = select(-1.0, 1.0, a.front_facing);
    let frame = tangent_frame(a);
    s.N = mapped_normal(m, TEXTURE_NORMAL, m.normal_scale, frame, a, g) * face;
    material_lobes(m, a, g, frame, face, &s);
    return s;
}
