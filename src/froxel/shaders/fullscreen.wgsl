// A triangle covering the viewport; uv (0,0) at the top-left.

struct FullscreenVaryings {
    @builtin(position) clip: vec4f,
    @location(0) uv: vec2f,
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> FullscreenVaryings {
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    var out: FullscreenVaryings;
    out.clip = vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}
