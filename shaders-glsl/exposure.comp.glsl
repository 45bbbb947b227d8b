#version 460
// Exposure, step 2: one workgroup, one invocation per bin. Reads the histogram (and clears it for
// the next frame), then one invocation walks the bins: the mean log2 luminance of the texels
// ranked between the `low` and `high` fractions (the 50–95 % window by default: the darkest half
// and the brightest 5 %, specular highlights and the sky, do not meter), the target exposure
// that maps it to middle grey, clamped, and the adaptation towards it:
//     ev += (target − ev) · (1 − exp(−dt / τ)),
// τ = tau_brighter when the scene got brighter (the target is lower), tau_darker otherwise.
// CPU reference: src/reference/exposure.rs (f64), the same steps.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(local_size_x = EXPOSURE_BINS) in;

layout(std430, set = EXPOSURE_SET, binding = EXPOSURE_BINDING_HISTOGRAM) buffer HistogramBlock {
    ExposureHistogram histogram;
};
layout(std430, set = EXPOSURE_SET, binding = EXPOSURE_BINDING_STATE) buffer StateBlock {
    ExposureState state;
};
layout(push_constant) uniform ExposurePush { ExposureConstants exposure; };

// Reflectance the metered luminance is mapped to (Reinhard et al. 2002's key value, the grey
// card): target = log2(MIDDLE_GREY) − scene_ev + compensation.
const float MIDDLE_GREY = 0.18;

shared uint counts[EXPOSURE_BINS];

// The fraction of the way to the target after dt seconds with time constant tau (tau ≤ 0: at
// once). dt = 0 keeps the exposure; a long dt reaches the target, never overshoots it.
float adaptation(float dt, float tau) {
    if (tau <= 0.0) {
        return 1.0;
    }
    return 1.0 - exp(-max(dt, 0.0) / tau);
}

// Mean log2 luminance of the [low, high) rank window: each bin's texels sit at its centre, and
// a bin straddling an edge counts with the part of it inside the window.
float window_mean(float total) {
    float low = exposure.low * total;
    float high = exposure.high * total;
    float bin_width = (exposure.max_log2 - exposure.min_log2) / float(EXPOSURE_BINS);
    float below = 0.0, weight = 0.0, sum = 0.0;
    for (uint bin = 0u; bin < EXPOSURE_BINS; bin++) {
        float n = float(counts[bin]);
        float inside = max(0.0, min(below + n, high) - max(below, low));
        sum += inside * (exposure.min_log2 + (float(bin) + 0.5) * bin_width);
        weight += inside;
        below += n;
    }
    return weight > 0.0 ? sum / weight : exposure.min_log2;
}

void main() {
    uint bin = gl_LocalInvocationIndex;
    counts[bin] = histogram.bins[bin];
    histogram.bins[bin] = 0u;
    state.histogram[bin] = counts[bin];
    barrier();
    if (bin != 0u) {
        return;
    }
    uint non_finite = histogram.non_finite;
    histogram.non_finite = 0u;
    uint finite = 0u;
    for (uint k = 0u; k < EXPOSURE_BINS; k++) {
        finite += counts[k];
    }
    bool initialised = state.initialised != 0u;
    float ev = initialised ? state.ev : 0.0;
    float target = initialised ? state.target_ev : clamp(exposure.compensation, exposure.min_ev, exposure.max_ev);
    float scene = state.scene_ev;
    // A frame with no finite texel keeps the last target (nothing to meter).
    if (finite > 0u) {
        scene = window_mean(float(finite));
        target = clamp(log2(MIDDLE_GREY) - scene + exposure.compensation, exposure.min_ev, exposure.max_ev);
    }
    float tau = target < ev ? exposure.tau_brighter : exposure.tau_darker;
    float step = (exposure.instant != 0u || !initialised) ? 1.0 : adaptation(exposure.dt, tau);
    state.ev = ev + (target - ev) * step;
    state.target_ev = target;
    state.scene_ev = scene;
    state.initialised = 1u;
    state.finite = finite;
    state.non_finite = non_finite;
}
