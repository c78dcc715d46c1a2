// Auto-exposure, 2nd pass (one thread): the mean log2 luminance of the histogram between its
// low and high percentiles (the darkest and brightest pixels do not move the exposure), the
// EV100 a meter gives it minus the compensation, clamped, and the state adapted towards it
// exponentially: ev += (target - ev) (1 - exp(-speed dt)).

@compute @workgroup_size(1)
fn cs_exposure() {
    var total = 0u;
    for (var i = 0u; i < EXPOSURE_BINS; i++) {
        total += histogram[i];
    }
    let low = params.low_percent * f32(total);
    let high = params.high_percent * f32(total);
    var below = 0.0;  // pixels in the bins before this one
    var weight = 0.0;
    var sum = 0.0;
    for (var i = 0u; i < EXPOSURE_BINS; i++) {
        let n = f32(histogram[i]);
        // The part of this bin's pixels that lies between the percentiles.
        let kept = max(min(below + n, high) - max(below, low), 0.0);
        below += n;
        if (kept <= 0.0 || i == 0u) {
            continue;  // black pixels have no log luminance: they only shift the percentiles
        }
        let fraction = f32(histogram[EXPOSURE_BINS + i]) / (n * f32(EXPOSURE_FRACTION_SCALE - 1u));
        sum += kept * bin_log2_luminance(i, fraction);
        weight += kept;
    }
    var state = exposure_state;
    if (weight > 0.0) {
        let log2_L = sum / weight;
        state.average_luminance = exp2(log2_L);
        state.target_ev100 = clamp(ev100_from_log2_luminance(log2_L) - params.compensation,
                                   params.min_ev100, params.max_ev100);
    } else if (params.reset != 0u) {
        state.average_luminance = 0.0;
        state.target_ev100 = clamp(-params.compensation, params.min_ev100, params.max_ev100);
    }
    if (params.reset != 0u) {
        state.ev100 = state.target_ev100;
    } else {
        let speed = select(params.speed_down, params.speed_up, state.target_ev100 > state.ev100);
        state.ev100 += (state.target_ev100 - state.ev100) * (1.0 - exp(-speed * params.delta_time));
    }
    state.scale = exposure_from_ev100(state.ev100) / params.pre_exposure;
    exposure_state = state;
}
