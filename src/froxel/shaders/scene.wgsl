// Helpers over bind groups 0 (the GPU scene: render/scene_gpu/bindings.py) and 1 (the view:
// render/view.py), whose declarations are generated from their tables.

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
    if (view.orthographic != 0u) {
        return normalize(view.inv_view[2].xyz);
    }
    return normalize(view.camera_position - P);
}

// Linear view-space distance along the view axis from a reversed-Z depth value.
fn view_depth(depth: f32, uv: vec2f) -> f32 {
    let p = view.inv_proj * vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return -p.z / p.w;
}

// World position of a pixel (uv in [0,1]^2, y down) at a reversed-Z depth.
fn world_from_depth(depth: f32, uv: vec2f) -> vec3f {
    let p = view.inv_view_proj * vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return p.xyz / p.w;
}

// KHR_materials_volume: a thickness given in an instance's object space, along world-space
// axes scaled as the Khronos Sample Renderer scales it (the lengths of the model's columns).
fn instance_thickness(instance: u32, thickness: vec3f) -> vec3f {
    let model = instances[instance].model;
    return thickness * vec3f(length(model[0].xyz), length(model[1].xyz), length(model[2].xyz));
}
