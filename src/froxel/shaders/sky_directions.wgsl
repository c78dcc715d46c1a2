// The direction parametrisation of the sky's view-dependent LUTs (sky.wgsl), shared with the
// frame passes that read them.

// Directions of the sky-view and aerial-perspective LUTs (Hillaire 2020, sec. 5.3): u is the
// azimuth from the sun's, 0..pi (the sky is symmetric about the sun's vertical plane), v the
// elevation with a square-root mapping that puts half the texels within 22.5 degrees of the
// horizon, where the sky changes fastest.
struct SunFrame {
    towards: vec3f,  // horizontal, towards the sun's azimuth
    side: vec3f,     // horizontal, 90 degrees from it
}

fn sun_frame(sun: vec3f) -> SunFrame {
    let horizontal = vec3f(sun.x, 0.0, sun.z);
    let towards = select(vec3f(1.0, 0.0, 0.0), normalize(horizontal),
                         dot(horizontal, horizontal) > 1e-8);
    return SunFrame(towards, cross(vec3f(0.0, 1.0, 0.0), towards));
}

fn sky_view_uv(d: vec3f, sun: vec3f) -> vec2f {
    let f = sun_frame(sun);
    let azimuth = atan2(abs(dot(d, f.side)), dot(d, f.towards));
    let elevation = asin(clamp(d.y, -1.0, 1.0)) / (0.5 * PI);
    let v = 0.5 + 0.5 * sign(elevation) * sqrt(abs(elevation));
    return vec2f(azimuth / PI, 1.0 - v);  // row 0 at the zenith
}

fn sky_view_direction(uv: vec2f, sun: vec3f) -> vec3f {
    let f = sun_frame(sun);
    let azimuth = uv.x * PI;
    let v = 1.0 - uv.y;
    let s = 2.0 * v - 1.0;
    let elevation = sign(s) * s * s * 0.5 * PI;
    let horizontal = cos(azimuth) * f.towards + sin(azimuth) * f.side;
    return cos(elevation) * horizontal + vec3f(0.0, sin(elevation), 0.0);
}

// Slices of the aerial-perspective LUT end at distances max (k + 1)^2 / n^2: dense near the
// camera, where most of a scene is.
fn aerial_slice_distance(k: f32, slices: f32, max_km: f32) -> f32 {
    let x = (k + 1.0) / slices;
    return max_km * x * x;
}
