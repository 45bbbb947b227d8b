#version 460
// The inverted hull's coverage, and its screen-space velocity where it covers: the pixels moved
// since the previous frame, as the forward pass writes it for the object's own pixels
// (include/forward_fragment.glsl), so the outline is reprojected and blurred with its object.
layout(location = 0) in vec4 current_clip;
layout(location = 1) in vec4 previous_clip;

layout(location = 0) out vec4 mask;
layout(location = 1) out vec4 velocity;

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/velocity.glsl"

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};

void main() {
    mask = vec4(1.0);
    velocity = vec4(pixel_of(current_clip, frame.extent) - pixel_of(previous_clip, frame.extent), 0.0, 0.0);
}
