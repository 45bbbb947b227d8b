#version 460
// Tonemap pass: HDR image → display image, one fragment per pixel of a fullscreen triangle.
// Exposure, the tone curve, and the display encoding: the sRGB curve here (ENCODE_SRGB, for a
// UNORM target; within 6e-7 of IEC 61966-2-1), or none (ENCODE_LINEAR: an _SRGB target encodes in hardware, or an
// analysis target keeps display-linear values). The operator, the encoding and the tearing
// pattern are specialization constants: one pipeline holds one curve, without a runtime branch
// over the others.

#include "include/tonemap_pass.glsl"
