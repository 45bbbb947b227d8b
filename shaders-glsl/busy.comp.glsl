#version 460
// Synthetic GPU load (`avance latency --gpu-load MS`): a dependent chain of arithmetic per
// invocation, as long as `iterations` says, into a buffer nobody reads. The CPU calibrates the
// iteration count against timestamps so that the dispatch takes the requested time.

#include "include/bindings.glsl"

layout(local_size_x = 64) in;

layout(set = 0, binding = 0, std430) buffer BusyBlock { float sink[]; };
layout(push_constant) uniform BusyPush { uint iterations; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    float x = float(i) * 0.001;
    for (uint k = 0u; k < iterations; ++k) {
        // The golden-ratio step keeps x in [0, 1) and every step depends on the last.
        x = fract(x * 1.61803398875 + 0.1);
    }
    sink[i] = x;
}
