// The shadow filters' shared constants: the Poisson disk of SHADOW_FILTER_POISSON16 and the
// per-pixel rotation noise that turns it (the forward pass and the classic baseline both read
// them, so the two filter the same footprint).
#ifndef SHADOW_FILTER_GLSL
#define SHADOW_FILTER_GLSL

// 16 points of a Poisson disk (minimum spacing 0.42 in the unit disk; dart throwing, fixed seed).
const vec2 POISSON16[16] = vec2[](
    vec2(-0.800519, 0.129004), vec2(-0.189338, -0.326728), vec2(0.610747, 0.041741), vec2(-0.135501, 0.889937),
    vec2(-0.759465, -0.290747), vec2(0.405584, 0.524935), vec2(-0.130685, 0.115827), vec2(-0.145760, -0.972735),
    vec2(-0.373350, 0.473010), vec2(0.260749, -0.657284), vec2(0.859294, -0.472864), vec2(0.847246, 0.449953),
    vec2(0.300918, 0.933977), vec2(-0.507529, -0.665501), vec2(0.215216, -0.180549), vec2(-0.790144, 0.557580));
// Radius of the Poisson disk in texels: the footprint of PCF 5×5.
const float POISSON_RADIUS_TEXELS = 2.5;

// Interleaved gradient noise (Jimenez 2014): a per-pixel rotation angle without a texture.
float interleaved_gradient_noise(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

#endif
