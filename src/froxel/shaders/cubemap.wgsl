// Cube-map and equirectangular direction mappings (docs/ibl.md, "Conventions").
// Faces in WebGPU layer order +X, -X, +Y, -Y, +Z, -Z; each face is seen from the cube's centre
// with texel row 0 at the top, as the Vulkan / OpenGL cube-map selection table defines.

// Largest finite float16: cube maps and radiance targets store rgba16float.
const HALF_MAX: f32 = 65504.0;

// Direction through face coordinates (s, t) in [-1, 1]^2 (t grows downwards) of a face.
fn cube_face_direction(face: u32, s: f32, t: f32) -> vec3f {
    switch face {
        case 0u: { return vec3f(1.0, -t, -s); }
        case 1u: { return vec3f(-1.0, -t, s); }
        case 2u: { return vec3f(s, 1.0, t); }
        case 3u: { return vec3f(s, -1.0, -t); }
        case 4u: { return vec3f(s, -t, 1.0); }
        default: { return vec3f(-s, -t, -1.0); }
    }
}

// Face coordinates of the centre of texel (x, y) of a size x size face.
fn cube_texel_coords(texel: vec2u, size: u32) -> vec2f {
    return (vec2f(texel) + 0.5) / f32(size) * 2.0 - 1.0;
}

// Unit direction through the centre of a texel.
fn cube_texel_direction(face: u32, texel: vec2u, size: u32) -> vec3f {
    let st = cube_texel_coords(texel, size);
    return normalize(cube_face_direction(face, st.x, st.y));
}

// Solid angle of the face-space rectangle from the face's centre to (s, t).
fn cube_area_element(s: f32, t: f32) -> f32 {
    return atan2(s * t, sqrt(s * s + t * t + 1.0));
}

// Solid angle of a texel (Driscoll 2012, "Cubemap texel solid angle").
fn cube_texel_solid_angle(texel: vec2u, size: u32) -> f32 {
    let inv = 1.0 / f32(size);
    let lo = vec2f(texel) * 2.0 * inv - 1.0;
    let hi = lo + 2.0 * inv;
    return cube_area_element(lo.x, lo.y) - cube_area_element(lo.x, hi.y)
         - cube_area_element(hi.x, lo.y) + cube_area_element(hi.x, hi.y);
}

// Equirectangular (u, v) of a unit direction: u = 0.5 is -Z, u grows towards +X, v = 0 is +Y.
fn equirect_uv(d: vec3f) -> vec2f {
    let u = 0.5 + atan2(d.x, -d.z) * (0.5 * INV_PI);
    let v = acos(clamp(d.y, -1.0, 1.0)) * INV_PI;
    return vec2f(u, v);
}
