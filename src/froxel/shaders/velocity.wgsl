// Screen-space motion (render/passes/velocity.py): where a point is now minus where it was a
// frame earlier, in pixels (x right, y down), without this frame's jitter. view_proj is
// jittered (View.jittered_proj), previous_view_proj is not.

// NDC offset of this frame's jitter (View.jittered_proj: clip.xy += offset * clip.w).
fn jitter_ndc() -> vec2f {
    return vec2f(2.0, -2.0) * view.jitter * view.viewport.zw;
}

// Pixels moved between two clip positions: `now` through this frame's (jittered) view_proj,
// `before` through last frame's.
fn motion_pixels(now: vec4f, before: vec4f) -> vec2f {
    let ndc_now = now.xy / now.w - jitter_ndc();
    let ndc_before = before.xy / before.w;
    return (ndc_now - ndc_before) * vec2f(0.5, -0.5) * view.viewport.xy;
}
