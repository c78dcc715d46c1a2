// The G-buffer: one rgba32uint texel (16 bytes) per pixel, next to reversed-Z depth32float.
//   x: base colour, sRGB-encoded 8:8:8, then metallic 8   (pack4x8unorm)
//   y: octahedral normal 16:16                              (pack2x16unorm)
//   z: perceptual roughness 15, receives shadows 1 (Surface.receives_shadows), occlusion 8,
//      then 8 bits of the dielectric's reflectance:
//      sqrt(F0 s) in 7 bits (x 125, so IOR 1.5's 0.04 is exact) and one bit "F90 = 1"; else
//      F90 = F0 s / 0.04 (KHR_materials_specular's s < 1 at IOR 1.5, and s = 0: exact; s < 1
//      at another IOR is not representable: its F90 comes out too high). Grey: a specular
//      colour is one of the layered lobes, which deferred techniques shade again forward
//      (MATERIAL_LOBES_LAYERED); the G-buffer of such a pixel holds its green F0.
//   w: emitted radiance, shared-exponent RGB9E5
// World position is reconstructed from depth. docs/deferred.md compares the layout's bytes with
// the seed's.

// EXT_texture_shared_exponent, "Encoding": RGB9E5 with 9-bit mantissas and a 5-bit exponent.
fn pack_rgb9e5(rgb: vec3f) -> u32 {
    let max_value = 65408.0;  // (2^9 - 1) / 2^9 * 2^(31 - 15)
    let c = clamp(rgb, vec3f(0.0), vec3f(max_value));
    let max_c = max3(c);
    var exp_shared = max(-16.0, floor(log2(max(max_c, 1e-30)))) + 16.0;
    var scale = exp2(exp_shared - 15.0 - 9.0);
    if (floor(max_c / scale + 0.5) >= 512.0) {
        exp_shared += 1.0;
        scale *= 2.0;
    }
    let m = vec3u(floor(c / scale + 0.5));
    return (u32(exp_shared) << 27u) | (m.b << 18u) | (m.g << 9u) | m.r;
}

fn unpack_rgb9e5(v: u32) -> vec3f {
    let scale = exp2(f32(v >> 27u) - 15.0 - 9.0);
    return vec3f(f32(v & 511u), f32((v >> 9u) & 511u), f32((v >> 18u) & 511u)) * scale;
}

// The dielectric's F0 (IOR) and KHR_materials_specular factor in one byte (layout above).
fn pack_dielectric(f0: f32, specular: f32) -> u32 {
    let code = u32(round(sqrt(saturate(f0 * specular)) * 125.0));
    return code | select(0u, 128u, specular >= 1.0);
}

fn unpack_dielectric(s: ptr<function, Surface>, v: u32) {
    let root = f32(v & 127u) / 125.0;
    let f0_s = root * root;
    var f90 = 1.0;
    if ((v & 128u) == 0u) {
        f90 = saturate(f0_s / 0.04);
    }
    (*s).specular = f90;
    (*s).f0 = vec3f(select(0.04, f0_s / f90, f90 > 0.0));
}

fn gbuffer_encode(s: Surface) -> vec4u {
    return vec4u(
        pack4x8unorm(vec4f(linear_to_srgb(saturate3(s.base_color)), s.metallic)),
        pack2x16unorm(oct_encode(s.N)),
        u32(round(saturate(s.perceptual_roughness) * 32767.0))
            | (u32(s.receives_shadows) << 15u)
            | (u32(round(saturate(s.occlusion) * 255.0)) << 16u)
            | (pack_dielectric(s.f0.g, s.specular) << 24u),
        pack_rgb9e5(s.emissive),
    );
}

// The surface at world position P from its G-buffer texel.
fn gbuffer_decode(g: vec4u, P: vec3f) -> Surface {
    var s: Surface;
    let c = unpack4x8unorm(g.x);
    s.base_color = srgb_to_linear(c.rgb);
    s.metallic = c.a;
    s.N = oct_decode(unpack2x16unorm(g.y));
    s.perceptual_roughness = f32(g.z & 0x7fffu) / 32767.0;
    s.receives_shadows = (g.z & 0x8000u) != 0u;
    s.occlusion = f32((g.z >> 16u) & 255u) / 255.0;
    unpack_dielectric(&s, g.z >> 24u);
    s.emissive = unpack_rgb9e5(g.w);
    s.alpha = 1.0;
    s.P = P;
    s.V = view_vector(P);
    return s;
}
