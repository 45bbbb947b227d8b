#version 460
// The forward pass's vertex stage with the velocity interpolants: the pipelines whose OUTPUTS has
// OUTPUT_VELOCITY (include/forward_vertex.glsl, include/forward_interface.glsl).

#define FORWARD_VELOCITY
#include "include/forward_vertex.glsl"
