// No transmissive surface in the scene: nothing is refracted (refraction.wgsl otherwise).

fn transmitted_radiance(s: Surface) -> vec3f {
    return vec3f(0.0);
}
