// The denoiser of the ray-traced effects (render/passes/denoise.py).
//
// cs_temporal: exponential accumulation over frames (Schied et al. 2017, "Spatiotemporal
//   Variance-Guided Filtering", sec. 4.1): each pixel is reprojected into last frame's view
//   (previous_view_proj); its history counts when the depth there is within 5 % and the
//   normal within about 25 degrees, and the new frame is weighed max(1 / n, temporal_alpha)
//   over n accumulated frames. A `guide` history keeps each frame's count, depth and normal.
// cs_atrous: one iteration of the edge-avoiding a-trous wavelet filter (Dammertz et al.
//   2010): a 5 x 5 B3-spline kernel with holes of `step` pixels, weighed by normal
//   similarity (cos^32) and relative depth difference. Iterations with steps 1, 2, 4, ...
//   grow the footprint. Alpha (the reflections' blend weight) is the centre's.

fn pixel_normal(p: vec2i) -> vec3f {
    return oct_decode(unpack2x16unorm(textureLoad(gbuffer, p, 0).y));
}
