// Punctual lights with KHR_lights_punctual semantics and units.

struct LightSample {
    L: vec3f,             // unit vector from the surface towards the light
    illuminance: vec3f,   // lux arriving on a surface facing the light (before NoL)
}

// KHR_lights_punctual, "Range Property": the recommended smooth window over inverse square.
// Without a range, froxel subtracts the cut-off so the falloff reaches 0 at influence_radius
// (docs/shading.md, "Lights without range"): the result differs from 1/d^2 by at most the
// cut-off illuminance.
fn distance_attenuation(distance2: f32, range: f32, influence_radius: f32) -> f32 {
    let d2 = max(distance2, 1e-8);
    if (range > 0.0) {
        let ratio2 = d2 / (range * range);
        return saturate(1.0 - ratio2 * ratio2) / d2;
    }
    return max(1.0 / d2 - 1.0 / (influence_radius * influence_radius), 0.0);
}

// KHR_lights_punctual, "Inner and Outer Cone Angles": smooth angular falloff, squared.
fn spot_attenuation(light: Light, L: vec3f) -> f32 {
    let cd = dot(light.direction, -L);
    let t = saturate(cd * light.spot_scale + light.spot_offset);
    return t * t;
}

fn sample_light(light: Light, P: vec3f) -> LightSample {
    var s: LightSample;
    if (light.kind == LIGHT_DIRECTIONAL) {
        s.L = -light.direction;
        s.illuminance = light.color * light.intensity;
        return s;
    }
    let to_light = light.position - P;
    let d2 = dot(to_light, to_light);
    s.L = to_light * inverseSqrt(max(d2, 1e-16));
    var attenuation = distance_attenuation(d2, light.range, light.influence_radius);
    if (light.kind == LIGHT_SPOT) {
        attenuation *= spot_attenuation(light, s.L);
    }
    s.illuminance = light.color * (light.intensity * attenuation);
    return s;
}
