// Mesh vertex stage and glTF metallic-roughness material evaluation (group 2 textures).
// ALPHA_TEST pipelines (alpha mode MASK) discard fragments below the material's alpha cutoff.

override ALPHA_TEST: bool = false;

@group(2) @binding(0) var base_color_texture: texture_2d<f32>;
@group(2) @binding(1) var base_color_sampler: sampler;
@group(2) @binding(2) var metallic_roughness_texture: texture_2d<f32>;
@group(2) @binding(3) var metallic_roughness_sampler: sampler;
@group(2) @binding(4) var normal_texture: texture_2d<f32>;
@group(2) @binding(5) var normal_sampler: sampler;
@group(2) @binding(6) var occlusion_texture: texture_2d<f32>;
@group(2) @binding(7) var occlusion_sampler: sampler;
@group(2) @binding(8) var emissive_texture: texture_2d<f32>;
@group(2) @binding(9) var emissive_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,
    @location(3) uv0: vec2f,
    @location(4) uv1: vec2f,
    @location(5) color: vec4f,
    @builtin(instance_index) object: u32,
}

struct MeshVaryings {
    @builtin(position) clip: vec4f,
    @location(0) world_position: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,
    @location(3) uv0: vec2f,
    @location(4) uv1: vec2f,
    @location(5) color: vec4f,
    @location(6) @interpolate(flat) material: u32,
}

@vertex
fn vs_mesh(v: VertexIn) -> MeshVaryings {
    let obj = objects[v.object];
    var out: MeshVaryings;
    let world = obj.model * vec4f(v.position, 1.0);
    out.clip = frame.view_proj * world;
    out.world_position = world.xyz / world.w;
    out.normal = (obj.normal_matrix * vec4f(v.normal, 0.0)).xyz;
    // A mirroring transform flips the bitangent's handedness.
    let handedness = select(v.tangent.w, -v.tangent.w, obj.mirrored != 0u);
    out.tangent = vec4f((obj.model * vec4f(v.tangent.xyz, 0.0)).xyz, handedness);
    out.uv0 = v.uv0;
    out.uv1 = v.uv1;
    out.color = v.color;
    out.material = obj.material;
    return out;
}

// KHR_texture_transform: uv' = (T R S) (u, v, 1), on the texture's TEXCOORD set.
fn material_uv(m: MaterialParams, slot: u32, in: MeshVaryings) -> vec2f {
    let t = m.uv[slot];
    let uv = vec3f(select(in.uv0, in.uv1, t.texcoord == 1u), 1.0);
    return vec2f(dot(t.row0, uv), dot(t.row1, uv));
}

fn has_texture(m: MaterialParams, slot: u32) -> bool {
    return (m.texture_mask & (1u << slot)) != 0u;
}

// glTF 2.0 sec. 3.9: material inputs at a fragment. Back faces of double-sided materials
// shade with reversed normals (sec. 3.9.6).
fn surface_from_mesh(in: MeshVaryings, front_facing: bool) -> Surface {
    let m = materials[in.material];
    let base = textureSample(base_color_texture, base_color_sampler,
                             material_uv(m, TEXTURE_BASE_COLOR, in));
    let mr = textureSample(metallic_roughness_texture, metallic_roughness_sampler,
                           material_uv(m, TEXTURE_METALLIC_ROUGHNESS, in));
    let nt = textureSample(normal_texture, normal_sampler, material_uv(m, TEXTURE_NORMAL, in));
    let ao = textureSample(occlusion_texture, occlusion_sampler,
                           material_uv(m, TEXTURE_OCCLUSION, in));
    let em = textureSample(emissive_texture, emissive_sampler,
                           material_uv(m, TEXTURE_EMISSIVE, in));

    var s: Surface;
    let color = m.base_color_factor * base * in.color;
    s.alpha = color.a;
    if (ALPHA_TEST && s.alpha < m.alpha_cutoff) {
        discard;
    }
    s.base_color = color.rgb;
    s.metallic = saturate(m.metallic * mr.b);
    s.perceptual_roughness = clamp(m.roughness * mr.g, MIN_PERCEPTUAL_ROUGHNESS, 1.0);
    s.occlusion = 1.0 + m.occlusion_strength * (ao.r - 1.0);
    s.emissive = m.emissive * em.rgb;
    s.P = in.world_position;
    s.V = view_vector(s.P);

    let face = select(-1.0, 1.0, front_facing);
    let Ng = normalize(in.normal);
    var N = Ng * face;
    let t_len = length(in.tangent.xyz);
    if (has_texture(m, TEXTURE_NORMAL) && t_len > 0.0) {
        // glTF 3.7.2.1: bitangent = cross(normal, tangent.xyz) * tangent.w.
        let T0 = in.tangent.xyz / t_len;
        let T = normalize(T0 - Ng * dot(Ng, T0));
        let B = cross(Ng, T) * in.tangent.w;
        let n = (nt.xyz * 2.0 - 1.0) * vec3f(m.normal_scale, m.normal_scale, 1.0);
        let mapped = T * n.x + B * n.y + Ng * n.z;
        if (dot(mapped, mapped) > 0.0) {
            N = normalize(mapped) * face;
        }
    }
    s.N = N;
    return s;
}
