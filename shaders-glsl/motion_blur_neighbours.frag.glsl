#version 460
// Motion blur, step 2: each tile's neighbourhood maximum, the largest tile motion of it and its
// 8 neighbours (a blur reaches at most one tile: step 1 clamped it to K).

#include "include/bindings.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D tiles;

layout(location = 0) out vec4 result;

void main() {
    ivec2 tile = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(tiles, 0) - 1;
    vec2 largest = vec2(0.0);
    float largest2 = 0.0;
    for (int y = -1; y <= 1; y++) {
        for (int x = -1; x <= 1; x++) {
            vec2 v = texelFetch(tiles, clamp(tile + ivec2(x, y), ivec2(0), last), 0).rg;
            float v2 = dot(v, v);
            if (v2 > largest2) {
                largest = v;
                largest2 = v2;
            }
        }
    }
    result = vec4(largest, 0.0, 1.0);
}
