// Colour grading through a 3D LUT (a .cube file, scene/color_lut.py) applied to the
// sRGB-encoded display colour, as grading tools author them: the domain maps to texel centres
// of the first and last texels, and hardware trilinear filtering interpolates.
fn color_grade(srgb: vec3f) -> vec3f {
    let n = lut_params.lut_size;
    let x = saturate3((srgb - lut_params.lut_domain_min)
                      / (lut_params.lut_domain_max - lut_params.lut_domain_min));
    let uvw = (x * (n - 1.0) + 0.5) / n;
    return textureSampleLevel(lut, lut_sampler, uvw, 0.0).rgb;
}
