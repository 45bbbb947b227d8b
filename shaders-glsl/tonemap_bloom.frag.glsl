#version 460
// Tonemap pass with the bloom's composite folded in (include/tonemap_pass.glsl), exposure from
// the CPU.
#define BLOOM 1
#include "include/tonemap_pass.glsl"
