#version 460
// The forward pass's fragment stage without the velocity interpolants (include/forward_fragment.glsl).

#include "include/forward_fragment.glsl"
