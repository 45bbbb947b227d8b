#version 460
// The forward pass's vertex stage without the velocity interpolants (include/forward_vertex.glsl).

#include "include/forward_vertex.glsl"
