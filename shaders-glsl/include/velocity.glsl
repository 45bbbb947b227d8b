// Screen-space velocity: a clip-space position as pixel coordinates, x right and y down (the
// viewport flips clip y), so that this frame's minus the previous frame's is the pixels a point
// moved. Written by the forward pass (include/forward_fragment.glsl) and the outline hull
// (outline_hull_velocity.frag.glsl) alike, read by TAA and motion blur.
#ifndef VELOCITY_GLSL
#define VELOCITY_GLSL

vec2 pixel_of(vec4 clip, vec2 extent) {
    return (clip.xy / clip.w * vec2(0.5, -0.5) + 0.5) * extent;
}

#endif
