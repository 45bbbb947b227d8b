#version 460
// Tonemap pass with the bloom's composite folded in and the exposure pass's adapted EV
// (include/tonemap_pass.glsl).
#define AUTO_EXPOSURE 1
#define BLOOM 1
#include "include/tonemap_pass.glsl"
