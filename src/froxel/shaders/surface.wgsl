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

// The extension lobes' inputs (MaterialParams.lobes): KHR_materials_ior's F0, and
// KHR_materials_transmission / _volume (thickness still in object space: instance_thickness).
fn material_lobes(m: MaterialParams, a: SurfaceAttributes, g: UvGradients,
                  s: ptr<function, Surface>) {
    (*s).ior = m.ior;
    (*s).f0 = F0_from_ior(m.ior, 1.0);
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
    s.specular = m.specular;
    s.perceptual_roughness = saturate(m.roughness * mr.g);
    s.occlusion = 1.0 + m.occlusion_strength * (ao.r - 1.0);
    s.emissive = m.emissive * em.rgb;
    s.P = a.P;
    s.V = view_vector(s.P);
    s.receives_shadows = true;  // mesh passes apply the instance's flag (mesh.wgsl)
    material_lobes(m, a, g, &s);

    let face = select(-1.0, 1.0, a.front_facing);
    let Ng = normalize(a.normal);
    var N = Ng * face;
    let t_len = length(a.tangent.xyz);
    if (has_texture(m, TEXTURE_NORMAL) && t_len > 0.0) {
        let nt = material_texture(m, TEXTURE_NORMAL, a, g, vec4f(0.5, 0.5, 1.0, 1.0));
        // glTF 3.7.2.1: bitangent = cross(normal, tangent.xyz) * tangent.w.
        let T0 = a.tangent.xyz / t_len;
        let T = normalize(T0 - Ng * dot(Ng, T0));
        let B = cross(Ng, T) * a.tangent.w;
        let n = (nt.xyz * 2.0 - 1.0) * vec3f(m.normal_scale, m.normal_scale, 1.0);
        let mapped = T * n.x + B * n.y + Ng * n.z;
        if (dot(mapped, mapped) > 0.0) {
            N = normalize(mapped) * face;
        }
    }
    s.N = N;
    return s;
}
