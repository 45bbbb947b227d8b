// Colour transfer functions. CPU references: src/color/.
#ifndef COLOR_GLSL
#define COLOR_GLSL

// IEC 61966-2-1 sRGB encoding, linear → non-linear, for c in [0, 1]. The linear segment below
// 0.0031308 avoids the infinite slope of the power curve at 0.
float srgb_encode(float c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

vec3 srgb_encode(vec3 c) {
    return vec3(srgb_encode(c.r), srgb_encode(c.g), srgb_encode(c.b));
}

#endif
