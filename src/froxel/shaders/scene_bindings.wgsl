// Group 0, shared by every pass: the view, the lights, the drawn objects and their materials,
// the split-sum LUT, and the environment (irradiance and prefiltered radiance cubes).

@group(0) @binding(0) var<storage, read> frame: FrameUniforms;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
@group(0) @binding(2) var<storage, read> objects: array<ObjectData>;
@group(0) @binding(3) var<storage, read> materials: array<MaterialParams>;
@group(0) @binding(4) var dfg_lut: texture_2d<f32>;
@group(0) @binding(5) var clamp_sampler: sampler;
@group(0) @binding(6) var<storage, read> environment: EnvironmentUniforms;
@group(0) @binding(7) var irradiance_map: texture_cube<f32>;
@group(0) @binding(8) var prefiltered_map: texture_cube<f32>;

// A world-space direction in the environment map's frame (the map turns about +Y).
fn environment_direction(d: vec3f) -> vec3f {
    return (environment.rotation * vec4f(d, 0.0)).xyz;
}

// Irradiance (lux) on a surface facing N.
fn sample_irradiance(N: vec3f) -> vec3f {
    let E = textureSampleLevel(irradiance_map, clamp_sampler, environment_direction(N), 0.0);
    return E.rgb * environment.intensity;
}

// GGX-prefiltered radiance around direction R; mip level = perceptual roughness * max_lod.
fn sample_prefiltered(R: vec3f, perceptual_roughness: f32) -> vec3f {
    let lod = perceptual_roughness * environment.max_lod;
    let L = textureSampleLevel(prefiltered_map, clamp_sampler, environment_direction(R), lod);
    return L.rgb * environment.intensity;
}

// The view vector towards the eye (orthographic cameras look along -Z of the view).
fn view_vector(P: vec3f) -> vec3f {
    if (frame.orthographic != 0u) {
        return normalize(frame.inv_view[2].xyz);
    }
    return normalize(frame.camera_position - P);
}

// Linear view-space distance along the view axis from a reversed-Z depth value.
fn view_depth(depth: f32, uv: vec2f) -> f32 {
    let p = frame.inv_proj * vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return -p.z / p.w;
}

// World position of a pixel (uv in [0,1]^2, y down) at a reversed-Z depth.
fn world_from_depth(depth: f32, uv: vec2f) -> vec3f {
    let p = frame.inv_view_proj * vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return p.xyz / p.w;
}
