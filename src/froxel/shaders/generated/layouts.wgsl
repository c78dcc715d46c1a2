// Generated from froxel/gpu/layouts.py by `python -m froxel.gpu.layouts`. Do not edit.

const TEXTURE_BASE_COLOR: u32 = 0u;
const TEXTURE_METALLIC_ROUGHNESS: u32 = 1u;
const TEXTURE_NORMAL: u32 = 2u;
const TEXTURE_OCCLUSION: u32 = 3u;
const TEXTURE_EMISSIVE: u32 = 4u;
const TEXTURE_TRANSMISSION: u32 = 5u;
const TEXTURE_THICKNESS: u32 = 6u;
const TEXTURE_SPECULAR: u32 = 7u;
const TEXTURE_SPECULAR_COLOR: u32 = 8u;
const TEXTURE_CLEARCOAT: u32 = 9u;
const TEXTURE_CLEARCOAT_ROUGHNESS: u32 = 10u;
const TEXTURE_CLEARCOAT_NORMAL: u32 = 11u;
const TEXTURE_SHEEN_COLOR: u32 = 12u;
const TEXTURE_SHEEN_ROUGHNESS: u32 = 13u;
const TEXTURE_IRIDESCENCE: u32 = 14u;
const TEXTURE_IRIDESCENCE_THICKNESS: u32 = 15u;
const TEXTURE_ANISOTROPY: u32 = 16u;
const MATERIAL_TEXTURE_COUNT: u32 = 17u;
const MATERIAL_LOBE_TRANSMISSION: u32 = 1u;
const MATERIAL_LOBE_VOLUME: u32 = 2u;
const MATERIAL_LOBE_SPECULAR: u32 = 4u;
const MATERIAL_LOBE_CLEARCOAT: u32 = 8u;
const MATERIAL_LOBE_SHEEN: u32 = 16u;
const MATERIAL_LOBE_IRIDESCENCE: u32 = 32u;
const MATERIAL_LOBE_ANISOTROPY: u32 = 64u;
const MATERIAL_LOBE_UNLIT: u32 = 128u;
const MATERIAL_LOBE_DISPERSION: u32 = 256u;
const MATERIAL_LOBES_LAYERED: u32 = 252u;
const TEXTURE_BUCKETS: u32 = 8u;
const TEXTURE_LAYER_RANGE: u32 = 65536u;
const LIGHT_DIRECTIONAL: u32 = 0u;
const LIGHT_POINT: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;
const ALPHA_OPAQUE: u32 = 0u;
const ALPHA_MASK: u32 = 1u;
const ALPHA_BLEND: u32 = 2u;
const INSTANCE_MIRRORED: u32 = 1u;
const INSTANCE_DOUBLE_SIDED: u32 = 2u;
const INSTANCE_MASKED: u32 = 4u;
const INSTANCE_BLEND: u32 = 8u;
const INSTANCE_CASTS_SHADOWS: u32 = 16u;
const INSTANCE_RECEIVES_SHADOWS: u32 = 32u;
const INSTANCE_DEFORMED_MOTION: u32 = 64u;
const CULL_STAT_TOTAL: u32 = 0u;
const CULL_STAT_MAX: u32 = 1u;
const CULL_STAT_OVERFLOW: u32 = 2u;
const CULL_STAT_CELLS: u32 = 3u;
const CULL_STAT_COUNT: u32 = 4u;
const INSTANCE_STAT_FRUSTUM: u32 = 0u;
const INSTANCE_STAT_RETRY: u32 = 1u;
const INSTANCE_STAT_OCCLUDED: u32 = 2u;
const INSTANCE_STAT_FIRST: u32 = 3u;
const INSTANCE_STAT_SECOND: u32 = 4u;
const INSTANCE_STAT_COUNT: u32 = 5u;
const CULL_STATE_CULLED: u32 = 0u;
const CULL_STATE_DRAWN: u32 = 1u;
const CULL_STATE_RETRY: u32 = 2u;
const TILE_SIZE: u32 = 16u;
const CULL_WORKGROUP: u32 = 64u;
const DEFORM_WORKGROUP: u32 = 64u;
const DEFORM_NO_JOB: u32 = 4294967295u;
const BACKGROUND_ENVIRONMENT: u32 = 0u;
const BACKGROUND_COLOR: u32 = 1u;
const BACKGROUND_TRANSPARENT: u32 = 2u;
const CUBE_FACES: u32 = 6u;
const SHADOW_MODE_OFF: u32 = 0u;
const SHADOW_MODE_MAPS: u32 = 1u;
const SHADOW_MODE_RT: u32 = 2u;
const SHADOW_NONE: u32 = 4294967295u;
const SHADOW_CASCADES: u32 = 0u;
const SHADOW_SPOT: u32 = 1u;
const SHADOW_CUBE: u32 = 2u;
const SHADOW_MAX_CASCADES: u32 = 4u;
const SHADOW_IN_CASCADES: u32 = 0u;
const SHADOW_IN_ATLAS: u32 = 1u;
const SHADOW_BLOCKER_GRID: u32 = 5u;
const SHADOW_PCSS_TAPS: u32 = 24u;
const SHADOW_MAX_FILTER_TEXELS: u32 = 12u;
const EXPOSURE_BINS: u32 = 256u;
const EXPOSURE_FRACTION_SCALE: u32 = 256u;
const TRANSPARENCY_LAYERS: u32 = 16u;
const TRANSPARENCY_STAT_FRAGMENTS: u32 = 0u;
const TRANSPARENCY_STAT_TAIL_PIXELS: u32 = 1u;
const TRANSPARENCY_STAT_TAIL_FRAGMENTS: u32 = 2u;
const TRANSPARENCY_STAT_COUNT: u32 = 4u;
const BVH_LEAF: u32 = 2147483648u;
const BVH_NONE: u32 = 4294967295u;
const BVH_STACK_SIZE: u32 = 64u;
const BVH_WORKGROUP: u32 = 256u;
const RADIX_BITS: u32 = 4u;
const RADIX_BUCKETS: u32 = 16u;
const ENV_SAMPLING_WIDTH: u32 = 64u;
const ENV_SAMPLING_HEIGHT: u32 = 32u;

// One view (a camera and its viewport): bound at group 1 with a dynamic offset.
struct ViewUniforms {
    view: mat4x4f,  // @0 world -> view (right handed, camera looks down -Z)
    proj: mat4x4f,  // @64 view -> clip, reversed Z
    view_proj: mat4x4f,  // @128
    inv_view: mat4x4f,  // @192
    inv_proj: mat4x4f,  // @256
    inv_view_proj: mat4x4f,  // @320
    previous_view_proj: mat4x4f,  // @384 the same view's view_proj a frame earlier
    camera_position: vec3f,  // @448 world space
    orthographic: u32,  // @460
    viewport: vec4f,  // @464 width, height, 1/width, 1/height in pixels
    jitter: vec2f,  // @480 sub-pixel offset of the projection, in pixels
    near: f32,  // @488 view-space distance of the near plane
    far: f32,  // @492 view-space distance of the far plane; 0 = infinite
}  // 496 bytes

// Per-frame scene constants, bound at group 0 binding 0 by every scene-aware pass.
struct FrameUniforms {
    exposure: f32,  // @0 pre-exposure: radiance targets hold radiance * exposure
    frame_index: u32,  // @4
    time: f32,  // @8 seconds
    light_cutoff: f32,  // @12 lux below which a light without range is dropped
    light_count: u32,  // @16 all lights (ordered: see LIGHT_DIRECTIONAL)
    directional_count: u32,  // @20
    point_count: u32,  // @24
    spot_count: u32,  // @28
    instance_count: u32,  // @32
    _pad0: u32,  // @36
    _pad1: u32,  // @40
    _pad2: u32,  // @44
}  // 48 bytes

// Vertex stream 0 (vertex and storage buffer): positions, 12 bytes a vertex.
struct VertexPosition {
    position: array<f32, 3>,  // @0 object space
}  // 12 bytes

// Vertex stream 1 (vertex and storage buffer): the other attributes, interleaved.
struct VertexAttributes {
    normal: array<f32, 3>,  // @0 object space
    tangent: array<f32, 4>,  // @12 xyz object space, w handedness
    uv0: array<f32, 2>,  // @28
    uv1: array<f32, 2>,  // @36
    color: array<f32, 4>,  // @44 linear RGBA (COLOR_0, else white)
}  // 60 bytes

// The rest pose of a deformed primitive's vertex, kept apart from the vertex store.
struct RestVertex {
    position: array<f32, 3>,  // @0 mesh space, bind pose and base shape
    normal: array<f32, 3>,  // @12
    tangent: array<f32, 4>,  // @24 xyz, w handedness
}  // 40 bytes

// Up to 8 joint influences of one vertex.
struct SkinInfluences {
    joints: vec4u,  // @0 8 joint indices, two u16 a word: JOINTS_0 then JOINTS_1
    weights0: vec4f,  // @16 WEIGHTS_0
    weights1: vec4f,  // @32 WEIGHTS_1 (0 with 4 influences)
}  // 48 bytes

// One morph target's displacement of one vertex (0 where the target has none).
struct MorphDelta {
    position: array<f32, 3>,  // @0
    normal: array<f32, 3>,  // @12
    tangent: array<f32, 3>,  // @24 xyz: glTF morphs no handedness
}  // 36 bytes

// One deformed primitive of one node: morph targets, then the skin (render/scene_gpu/deform.py).
struct DeformJob {
    first_group: u32,  // @0 its first workgroup in the deformation dispatch
    vertex_count: u32,  // @4
    rest_base: u32,  // @8 first RestVertex of the primitive
    out_base: u32,  // @12 first vertex of the node's copy in the vertex store
    influence_base: u32,  // @16 first SkinInfluences of the primitive
    skinned: u32,  // @20 1 when the node's skin applies
    joint_base: u32,  // @24 first skinning matrix of the node
    target_base: u32,  // @28 first MorphDelta: target k, vertex v at + k * count + v
    target_count: u32,  // @32
    weight_base: u32,  // @36 first morph weight of the node
    _pad0: u32,  // @40
    _pad1: u32,  // @44
}  // 48 bytes

// A punctual light in KHR_lights_punctual units.
struct Light {
    position: vec3f,  // @0 world space (point, spot)
    range: f32,  // @12 glTF range; 0 = none given
    direction: vec3f,  // @16 world space direction the light travels (spot, directional)
    kind: u32,  // @28 LIGHT_DIRECTIONAL, LIGHT_POINT or LIGHT_SPOT
    color: vec3f,  // @32 linear RGB
    intensity: f32,  // @44 candela (point, spot) or lux (directional)
    spot_scale: f32,  // @48 1 / max(cos(inner) - cos(outer), 0.001)
    spot_offset: f32,  // @52 -cos(outer) * spot_scale
    influence_radius: f32,  // @56 distance beyond which the light adds nothing
    shadow: u32,  // @60 index into the ShadowParams array, or SHADOW_NONE
    source_radius: f32,  // @64 ray-traced soft shadows: sphere radius (m), or angular radius (rad) of a directional light; 0 = a point
}  // 80 bytes

// How one light's shadow maps are read (docs/shadows.md); indexed by Light.shadow.
struct ShadowParams {
    kind: u32,  // @0 SHADOW_CASCADES, SHADOW_SPOT or SHADOW_CUBE
    first_view: u32,  // @4 its first record in the ShadowView array
    view_count: u32,  // @8 cascades, 1 (spot) or 6 (cube faces)
    kernel: u32,  // @12 PCF grid width in taps (odd)
    splits: vec4f,  // @16 cascades: camera view depth where cascade i ends (the last: 3e38 unless max_distance ends shadows before the scene, where they fade out)
    normal_bias: f32,  // @32 receiver offset along its normal, in texels
    depth_bias: f32,  // @36 receiver offset towards the light, in texels
    source_radius: f32,  // @40 PCSS: metres (point, spot) or tan(angular radius) (directional); 0 = hard
    blend: f32,  // @44 cascades: fraction of each cascade blended into the next
}  // 48 bytes

// One rendered shadow view (a cascade, a spot map or a cube face) as shading reads it.
struct ShadowView {
    view_proj: mat4x4f,  // @0 world -> the light view's reversed-Z clip space
    inv_view_proj: mat4x4f,  // @64 its inverse (maps world planes to clip planes)
    rect: vec4f,  // @128 texture uv of the view's tile: offset xy, scale zw
    layer: u32,  // @144 array layer of the tile
    texture: u32,  // @148 SHADOW_IN_CASCADES or SHADOW_IN_ATLAS
    resolution: f32,  // @152 texels across the tile
    texel: f32,  // @156 world size of a texel: orthographic absolute, perspective at distance 1
    near: f32,  // @160 distance of the near plane from the light
    far: f32,  // @164 orthographic: distance of the far plane (perspective: inf)
    orthographic: u32,  // @168
    _pad0: u32,  // @172
}  // 176 bytes

struct ShadowAovParams {
    light: u32,  // @0 the light whose visibility the AOV shows; SHADOW_NONE: at each pixel, the light that adds the most illuminance there
    _pad0: u32,  // @4
    _pad1: u32,  // @8
    _pad2: u32,  // @12
}  // 16 bytes

// One drawn primitive (node x primitive), in Scene.walk order; draws reach it through their draw list's instance list, and its instance id (AOV) is its index + 1.
struct Instance {
    model: mat4x4f,  // @0 object -> world
    normal_matrix: mat4x4f,  // @64 inverse transpose of model (upper 3x3 used)
    previous_model: mat4x4f,  // @128 model a frame earlier (motion vectors)
    bounds_min: vec3f,  // @192 world-space AABB of the primitive (as deformed)
    material: u32,  // @204 index into the material table
    bounds_max: vec3f,  // @208
    flags: u32,  // @220 INSTANCE_* bits
    first_index: u32,  // @224 the primitive's range in the index store
    index_count: u32,  // @228
    base_vertex: u32,  // @232 added to its indices: position in the vertex store
    mesh: u32,  // @236 glTF mesh index
    node: u32,  // @240 glTF node index
    primitive: u32,  // @244 primitive index within the mesh
    first_id: u32,  // @248 visibility-buffer id of its triangle 0: the triangles of the instances before it
    group: u32,  // @252 its draw group (DrawGroup)
    semantic: u32,  // @256 semantic id (scene/semantics.py); 0 = none
    _pad0: u32,  // @260
    _pad1: u32,  // @264
    _pad2: u32,  // @268
}  // 272 bytes

// Instances of one primitive, material and pipeline state: one instanced draw.
struct DrawGroup {
    index_count: u32,  // @0 the primitive's range in the index store
    first_index: u32,  // @4
    base_vertex: u32,  // @8
    first: u32,  // @12 its region in the instance list, after the identity part
    count: u32,  // @16 instances in the group
    bucket: u32,  // @20 its pipeline state's bucket
    bucket_first: u32,  // @24 the bucket's first group
    transparent: u32,  // @28 1: drawn by the transparent pass, never into culling's depth or visibility
}  // 32 bytes

// Per-frame constants of instance culling (render/passes/instance_cull.py).
struct CullParams {
    group_count: u32,  // @0
    bucket_count: u32,  // @4
    hiz_levels: u32,  // @8 levels of the depth pyramid (0: no occlusion test)
    _pad0: u32,  // @12
}  // 16 bytes

struct TextureTransform {
    row0: vec3f,  // @0 KHR_texture_transform matrix, first row
    texcoord: u32,  // @12 TEXCOORD_n set the texture reads
    row1: vec3f,  // @16
    texture: u32,  // @28 bucket * TEXTURE_LAYER_RANGE + array layer
}  // 32 bytes

// glTF metallic-roughness material and its extension lobes; indexed by Instance.material.
struct MaterialParams {
    base_color_factor: vec4f,  // @0 linear RGBA
    emissive: vec3f,  // @16 emissiveFactor * KHR_materials_emissive_strength
    metallic: f32,  // @28
    roughness: f32,  // @32 perceptual roughness
    normal_scale: f32,  // @36
    occlusion_strength: f32,  // @40
    alpha_cutoff: f32,  // @44
    alpha_mode: u32,  // @48
    texture_mask: u32,  // @52 bit TEXTURE_* set when that texture is present
    lobes: u32,  // @56 MATERIAL_LOBE_* bits of the extension lobes below
    ior: f32,  // @60 KHR_materials_ior (1.5 without it)
    attenuation_color: vec3f,  // @64 volume: linear colour at attenuation_distance
    transmission: f32,  // @76 transmissionFactor
    thickness: f32,  // @80 volume: thicknessFactor, object-space units
    attenuation_distance: f32,  // @84 volume: distance; 0 = infinite (no tint)
    specular: f32,  // @88 specularFactor (1 without it)
    anisotropy: f32,  // @92 anisotropyStrength
    specular_color: vec3f,  // @96 specularColorFactor (may exceed 1)
    clearcoat: f32,  // @108 clearcoatFactor
    clearcoat_roughness: f32,  // @112 clearcoatRoughnessFactor (perceptual)
    clearcoat_normal_scale: f32,  // @116 clearcoatNormalTexture.scale
    anisotropy_rotation: f32,  // @120 anisotropyRotation, radians
    dispersion: f32,  // @124 KHR_materials_dispersion (20 / Abbe number)
    sheen_color: vec3f,  // @128 sheenColorFactor (linear)
    sheen_roughness: f32,  // @140 sheenRoughnessFactor
    iridescence: f32,  // @144 iridescenceFactor
    iridescence_ior: f32,  // @148 iridescenceIor of the film
    iridescence_thickness_min: f32,  // @152 nm, at thickness texel 0
    iridescence_thickness_max: f32,  // @156 nm, at texel 1 and without a texture
    uv: array<TextureTransform, 17>,  // @160
}  // 704 bytes

// One transparent fragment of a per-pixel linked list (exact transparency).
struct FragmentNode {
    color: vec2u,  // @0 premultiplied pre-exposed RGBA, pack2x16float x 2
    view_depth: f32,  // @8 view-space distance along the view axis
    next: u32,  // @12 index + 1 of the pixel's next fragment; 0 ends the list
}  // 16 bytes

// A local light as the culling kernels see it, made per frame by light_setup.
struct LightBounds {
    center_vs: vec3f,  // @0 view-space position
    radius: f32,  // @12 influence radius; 0 = culled everywhere
    axis_vs: vec3f,  // @16 view-space spot direction
    is_spot: u32,  // @28
    cos_outer: f32,  // @32
    sin_outer: f32,  // @36
    _pad0: f32,  // @40
    _pad1: f32,  // @44
}  // 48 bytes

struct ClusterBounds {
    min_vs: vec3f,  // @0 view-space AABB of the cluster
    _pad0: f32,  // @12
    max_vs: vec3f,  // @16
    _pad1: f32,  // @28
}  // 32 bytes

// The four side planes of one screen tile's frustum (shared by its depth slices).
struct ColumnPlanes {
    planes: array<vec4f, 4>,  // @0 view-space side planes (n.xyz, d), normals inward
}  // 64 bytes

// A screen-space grid of light lists: tiles (one slice) or froxel clusters.
struct LightGrid {
    dims: vec4u,  // @0 cells in x, y, z (depth slices), and x * y * z
    tile_size: vec2f,  // @16 pixels per cell in x and y
    slice_scale: f32,  // @24 slice = log(view depth) * scale + bias
    slice_bias: f32,  // @28
    depth_near: f32,  // @32 view depth where slice 0 starts
    depth_far: f32,  // @36 view depth where the last slice starts to extend to inf
    capacity: u32,  // @40 length of the light index list
    first_local: u32,  // @44 index of the first point/spot light
}  // 48 bytes

// Image-based lighting and background, bound at group 0 binding 6 (docs/ibl.md).
struct EnvironmentUniforms {
    rotation: mat4x4f,  // @0 world -> environment-map directions (about +Y)
    intensity: f32,  // @64 scale of the map's radiance
    max_lod: f32,  // @68 prefiltered mip of perceptual roughness 1 (levels - 1)
    enabled: u32,  // @72 1 when an environment lights the scene
    background: u32,  // @76 BACKGROUND_ENVIRONMENT, _COLOR or _TRANSPARENT
    background_color: vec3f,  // @80 linear radiance of a colour background
    sun_cos_radius: f32,  // @92 cosine of the sun disk's angular radius; > 1: none
    sun_direction: vec3f,  // @96 world-space unit vector towards the sun
    sun_sin_radius: f32,  // @108 sine of the sun disk's angular radius
    sun_radiance: vec3f,  // @112 radiance at the sun disk's centre (limb darkened)
    aerial_perspective: u32,  // @124 1: the sky's aerial perspective applies
    km_per_unit: f32,  // @128 kilometres per scene unit (aerial perspective)
    aerial_max_km: f32,  // @132 distance of the aerial-perspective LUT's last slice
    _pad0: f32,  // @136
    _pad1: f32,  // @140
}  // 144 bytes

// One mip level of the GGX-prefiltered radiance cube.
struct PrefilterLevel {
    perceptual_roughness: f32,  // @0 of this mip level: level / (levels - 1)
    source_size: f32,  // @4 face size of the source cube's mip 0
    sample_count: u32,  // @8 GGX samples per texel
    _pad0: f32,  // @12
}  // 16 bytes

// The sky's atmosphere (Hillaire 2020, parameters of Bruneton 2017).
struct AtmosphereParams {
    sun_direction: vec3f,  // @0 environment-space unit vector towards the sun
    sun_illuminance: f32,  // @12 lux at the top of the atmosphere
    rayleigh_scattering: vec3f,  // @16 per km at sea level
    rayleigh_scale_height: f32,  // @28 km
    mie_scattering: vec3f,  // @32 per km at sea level, aerosol density applied
    mie_scale_height: f32,  // @44 km
    mie_absorption: vec3f,  // @48 per km at sea level, aerosol density applied
    mie_g: f32,  // @60 Cornette-Shanks asymmetry
    ozone_absorption: vec3f,  // @64 per km at the layer's peak
    ozone_center: f32,  // @76 km above ground
    ground_albedo: vec3f,  // @80
    ozone_half_width: f32,  // @92 km
    ground_radius: f32,  // @96 km
    top_radius: f32,  // @100 km
    observer_altitude: f32,  // @104 km above ground
    multiple_scattering: f32,  // @108 scale of the multiple-scattering term (1)
    aerial_max_km: f32,  // @112 distance of the aerial-perspective LUT's last slice
    _pad0: f32,  // @116
    _pad1: f32,  // @120
    _pad2: f32,  // @124
}  // 128 bytes

// Supersampling: the running mean of jittered frames (render/passes/accumulate.py).
struct AccumulateParams {
    sample_index: u32,  // @0 0 for the first sample: it replaces the mean
    _pad0: u32,  // @4
    _pad1: u32,  // @8
    _pad2: u32,  // @12
}  // 16 bytes

// Temporal antialiasing (render/passes/taa.py).
struct TaaParams {
    history_valid: u32,  // @0 0: the history is discarded (first frame, resize)
    max_samples: f32,  // @4 cap of the per-pixel sample count (1 / minimum blend)
    disocclusion: f32,  // @8 relative view-depth change that drops the history
    _pad0: f32,  // @12
}  // 16 bytes

// Energy-conserving bloom (render/passes/bloom.py).
struct BloomParams {
    strength: f32,  // @0 share of the image replaced by its blur
    levels: u32,  // @4 mip levels of the chain
    _pad0: f32,  // @8
    _pad1: f32,  // @12
}  // 16 bytes

// Auto-exposure from a luminance histogram (render/passes/exposure.py).
struct ExposureParams {
    min_log2_luminance: f32,  // @0 histogram range: first bin's log2 luminance
    log2_luminance_range: f32,  // @4 histogram range in stops
    pre_exposure: f32,  // @8 the radiance targets' exposure (undone by the meter)
    compensation: f32,  // @12 EV added to the metered exposure (brighter when > 0)
    min_ev100: f32,  // @16
    max_ev100: f32,  // @20
    low_percent: f32,  // @24 fraction of darkest pixels the average ignores
    high_percent: f32,  // @28 fraction of pixels below the brightest ignored ones
    speed_up: f32,  // @32 adaptation rate (1/s) towards a brighter scene
    speed_down: f32,  // @36 adaptation rate (1/s) towards a darker scene
    delta_time: f32,  // @40 seconds since the last frame
    reset: u32,  // @44 1: jump to the target (first frame, still renders)
    pixel_count: u32,  // @48
    _pad0: u32,  // @52
    _pad1: u32,  // @56
    _pad2: u32,  // @60
}  // 64 bytes

// Auto-exposure's state, kept across frames.
struct ExposureState {
    ev100: f32,  // @0 the adapted exposure value
    scale: f32,  // @4 what the tone mapper multiplies pre-exposed radiance by
    average_luminance: f32,  // @8 the metered scene luminance (cd/m^2)
    target_ev100: f32,  // @12 the EV this frame's histogram asks for
}  // 16 bytes

// Tone mapping and colour grading (render/passes/tonemap.py).
struct TonemapParams {
    lut_domain_min: vec3f,  // @0 colour-grading LUT input range (.cube DOMAIN_MIN)
    lut_size: f32,  // @12 texels along each LUT axis; 0 = no LUT
    lut_domain_max: vec3f,  // @16
    _pad0: f32,  // @28
}  // 32 bytes

// Ground-truth ambient occlusion (render/passes/gtao.py).
struct GtaoParams {
    radius: f32,  // @0 world-space radius of the horizon search
    max_pixel_radius: f32,  // @4 cap of the projected radius in pixels
    _pad0: f32,  // @8
    _pad1: f32,  // @12
}  // 16 bytes

// An interior node of a binary BVH holding both children's boxes (one fetch tests both).
struct BvhNode {
    lo_a: vec3f,  // @0 bounds of child a
    child_a: u32,  // @12 node index, or BVH_LEAF | leaf, or BVH_NONE
    hi_a: vec3f,  // @16
    child_b: u32,  // @28
    lo_b: vec3f,  // @32 bounds of child b
    _pad0: u32,  // @44
    hi_b: vec3f,  // @48
    _pad1: u32,  // @60
}  // 64 bytes

// A bottom-level leaf: one triangle, in leaf order (a contiguous load per test).
struct BvhTriangle {
    p0: vec3f,  // @0 object-space corners
    triangle: u32,  // @12 the triangle's index in its primitive
    p1: vec3f,  // @16
    _pad0: u32,  // @28
    p2: vec3f,  // @32
    _pad1: u32,  // @44
}  // 48 bytes

// One BVH built in a batch: a bottom-level BVH per primitive, or the top level.
struct BvhSegment {
    bounds_min: vec3f,  // @0 box of the leaves' centroids (Morton-code frame)
    leaf_offset: u32,  // @12 first leaf; also the segment's root node
    bounds_max: vec3f,  // @16
    leaf_count: u32,  // @28
    first_index: u32,  // @32 bottom level: the primitive's range in the stores
    base_vertex: u32,  // @36
    _pad0: u32,  // @40
    _pad1: u32,  // @44
}  // 48 bytes

// Constants of one dispatch of the BVH builder (a record every 256 bytes).
struct BvhBuildParams {
    leaf_count: u32,  // @0 leaves of every segment of the batch
    block_count: u32,  // @4 radix-sort workgroups
    shift: u32,  // @8 radix pass: first key bit
    digit_source: u32,  // @12 radix pass: 0 Morton code, 1 segment index
    _pad0: u32,  // @16
    _pad1: u32,  // @20
    _pad2: u32,  // @24
    _pad3: u32,  // @28
}  // 32 bytes

// A triangle of an emissive material, chosen by emitted power for light sampling.
struct EmissiveTriangle {
    instance: u32,  // @0
    triangle: u32,  // @4
    cdf: f32,  // @8 probability of choosing this or an earlier triangle
    pdf: f32,  // @12 probability of choosing this triangle
}  // 16 bytes

// One frame of the progressive path tracer.
struct PathTraceParams {
    sample_offset: u32,  // @0 samples accumulated before this frame
    samples: u32,  // @4 samples per pixel this frame
    max_bounces: u32,  // @8 surface scatterings (1 = direct light only)
    emissive_count: u32,  // @12 entries of emissive_triangles
    seed: u32,  // @16
    emissive_total: f32,  // @20 sum of the emissive triangles' weights (pdf scale)
    reset: u32,  // @24 1: start the accumulation over
    _pad0: u32,  // @28
}  // 32 bytes

// Constants of the hybrid ray-traced effects and their denoiser.
struct HybridParams {
    ao_rays: u32,  // @0
    ao_radius: f32,  // @4 metres: occluders further away do not count
    reflection_roughness: f32,  // @8 perceptual roughness above which IBL takes over
    step: u32,  // @12 a-trous: pixel step of this iteration (1, 2, 4, ...)
    temporal_alpha: f32,  // @16 smallest weight of the new frame
    reset: u32,  // @20 1: drop the history
    _pad0: u32,  // @24
    _pad1: u32,  // @28
}  // 32 bytes

// The vertex streams as vertex-stage inputs.
struct VertexIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) tangent: vec4f,
    @location(3) uv0: vec2f,
    @location(4) uv1: vec2f,
    @location(5) color: vec4f,
    @builtin(instance_index) instance: u32,
    @builtin(vertex_index) vertex: u32,  // includes the draw's base vertex
}
