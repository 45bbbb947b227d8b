#version 460
// Copy baseline (`avance bench --baseline copy`): the HDR target into a same-size RGBA16F image,
// one fragment per pixel of a fullscreen triangle, a texel fetch and a colour-attachment store,
// no arithmetic. Its time is what moving the frame's bytes costs through the store path the
// frame's fullscreen passes use, the yardstick bandwidth-bound passes are stated as multiples of.

#include "include/bindings.glsl"

layout(set = COPY_SET, binding = COPY_BINDING_SOURCE) uniform sampler2D source;

layout(location = 0) out vec4 destination;

void main() {
    destination = texelFetch(source, ivec2(gl_FragCoord.xy), 0);
}
