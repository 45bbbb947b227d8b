#version 460
// The inverted hull's vertex stage with this and the previous frame's unjittered clip positions,
// for the velocity (include/outline_hull_vertex.glsl).

#define HULL_VELOCITY
#include "include/outline_hull_vertex.glsl"
