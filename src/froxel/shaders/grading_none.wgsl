// No colour grading.
fn color_grade(srgb: vec3f) -> vec3f {
    return srgb;
}
