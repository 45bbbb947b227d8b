#version 460
// Copy baseline (`avance bench --baseline copy`): the HDR target into a same-size RGBA16F image,
// one texel per invocation, through a sampled texel fetch and a format-qualified storage store.
// It does no arithmetic: its time is what moving the frame's bytes costs on this device, the
// yardstick that bandwidth-bound passes are stated as multiples of.

#include "include/bindings.glsl"

// 8×8 = 64 invocations: a multiple of every common subgroup size (lavapipe 8, NVIDIA 32).
layout(local_size_x = 8, local_size_y = 8) in;

layout(set = COPY_SET, binding = COPY_BINDING_SOURCE) uniform sampler2D source;
layout(set = COPY_SET, binding = COPY_BINDING_DESTINATION, rgba16f) uniform writeonly image2D destination;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(destination)))) {
        return;
    }
    imageStore(destination, pixel, texelFetch(source, pixel, 0));
}
