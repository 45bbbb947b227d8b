#version 460
// Exposure, step 1: the log-luminance histogram of the HDR image, metered on one texel per
// stride × stride cell (the cell's centre; the stride keeps at least 65536 texels, enough to
// meter, and cuts a 720p frame's atomics to a ninth: lavapipe runs shared-memory atomics lane by
// lane). One invocation per metered texel; each 16×16 workgroup counts into shared memory, then
// adds its non-zero bins to the persistent histogram buffer (one global atomic per bin per
// group, not per texel). NaN and ±Inf texels are
// counted apart and never binned. The exposure pass reads the bins and clears them.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(local_size_x = EXPOSURE_GROUP, local_size_y = EXPOSURE_GROUP) in;

layout(set = EXPOSURE_SET, binding = EXPOSURE_BINDING_HDR) uniform sampler2D hdr_image;
layout(std430, set = EXPOSURE_SET, binding = EXPOSURE_BINDING_HISTOGRAM) buffer HistogramBlock {
    ExposureHistogram histogram;
};
layout(push_constant) uniform HistogramPush { HistogramConstants range; };

shared uint group_bins[EXPOSURE_BINS];
shared uint group_non_finite;

void main() {
    uint index = gl_LocalInvocationIndex;
    // 256 invocations, 128 bins: the first half clears them.
    if (index < EXPOSURE_BINS) {
        group_bins[index] = 0u;
    }
    if (index == 0u) {
        group_non_finite = 0u;
    }
    barrier();
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy * range.stride + range.stride / 2u);
    if (pixel.x < int(range.width) && pixel.y < int(range.height)) {
        vec3 c = texelFetch(hdr_image, pixel, 0).rgb;
        if (is_finite(c)) {
            atomicAdd(group_bins[exposure_bin(luminance(c), range.min_log2, range.max_log2)], 1u);
        } else {
            atomicAdd(group_non_finite, 1u);
        }
    }
    barrier();
    if (index < EXPOSURE_BINS && group_bins[index] != 0u) {
        atomicAdd(histogram.bins[index], group_bins[index]);
    }
    if (index == 0u && group_non_finite != 0u) {
        atomicAdd(histogram.non_finite, group_non_finite);
    }
}
