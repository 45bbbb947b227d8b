#version 460
// The inverted hull's vertex stage, without the velocity (include/outline_hull_vertex.glsl).

#include "include/outline_hull_vertex.glsl"
