#version 460
// Tonemap pass with auto exposure: tonemap.frag.glsl's shader, the exposure read from the
// exposure pass's state buffer (include/tonemap_pass.glsl).
#define AUTO_EXPOSURE 1
#include "include/tonemap_pass.glsl"
