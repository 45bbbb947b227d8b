// CIECAM02 (CIE 159:2004) in f32: the GLSL twin of src/color/cam02.rs, with the same guards
// (sign-preserving post-adaptation, L_A and n clamped, black → J = 0, J = 0 → black).
#ifndef CAM02_GLSL
#define CAM02_GLSL

#include "include/color.glsl"

const float CAM02_MIN_ADAPTING_LUMINANCE = 1e-4; // cd/m²
const float CAM02_MIN_BACKGROUND_RATIO = 1e-4;
// Opponent values below this are rounding noise of an achromatic colour. f32 rounding of the
// post-adaptation values (~0.1 for black) is ~1e-8: the limit sits above it.
const float CAM02_ACHROMATIC_LIMIT = 1e-6;

// Rows, applied as `v * M_ROWS` (see color.glsl).
const mat3 M_CAT02_ROWS = mat3(vec3(0.7328, 0.4296, -0.1624), vec3(-0.7036, 1.6975, 0.0061), vec3(0.0030, 0.0136, 0.9834));
const mat3 M_CAT02_INVERSE_ROWS = mat3(vec3(1.096123820835514, -0.2788690002182872, 0.18274517938277304),
                                       vec3(0.45436904197535916, 0.4735331543074117, 0.0720978037172291),
                                       vec3(-0.009627608738429352, -0.005698031216113419, 1.0153256399545425));
const mat3 M_HPE_ROWS = mat3(vec3(0.38971, 0.68898, -0.07868), vec3(-0.22981, 1.18340, 0.04641), vec3(0.0, 0.0, 1.0));
const mat3 M_HPE_INVERSE_ROWS = mat3(vec3(1.910196834052035, -1.112123892787875, 0.2019079567674994),
                                     vec3(0.37095008824868864, 0.6290542573926132, -8.05514218435915e-6),
                                     vec3(0.0, 0.0, 1.0));

struct Cam02Viewing {
    vec3 white;                 // on CIE 159's scale (perfect diffuser Y = 100)
    float adapting_luminance;   // L_A, cd/m²
    float background;           // Y_b, same scale as white
    float f;                    // surround F, c, N_c (CIE 159 Table 1)
    float c;
    float n_c;
};

struct Cam02Derived {
    vec3 d_rgb;
    float f_l, n, n_bb, z, c, n_c, a_w;
};

vec3 cam02_post_adaptation(vec3 cone, float f_l) {
    vec3 p = pow(f_l * abs(cone) / 100.0, vec3(0.42));
    vec3 v = 400.0 * p / (27.13 + p);
    return vec3(copy_sign(v.x, cone.x), copy_sign(v.y, cone.y), copy_sign(v.z, cone.z)) + 0.1;
}

float cam02_achromatic(vec3 a, float n_bb) {
    return (2.0 * a.x + a.y + a.z / 20.0 - 0.305) * n_bb;
}

vec3 cam02_cone(vec3 rgb, vec3 d_rgb) {
    return ((d_rgb * rgb) * M_CAT02_INVERSE_ROWS) * M_HPE_ROWS;
}

Cam02Derived cam02_derived(Cam02Viewing v) {
    Cam02Derived d;
    float l_a = max(v.adapting_luminance, CAM02_MIN_ADAPTING_LUMINANCE);
    vec3 rgb_w = v.white * M_CAT02_ROWS;
    float degree = clamp(v.f * (1.0 - (1.0 / 3.6) * exp((-l_a - 42.0) / 92.0)), 0.0, 1.0);
    d.d_rgb = degree * v.white.y / rgb_w + 1.0 - degree;
    float k = 1.0 / (5.0 * l_a + 1.0);
    float k4 = k * k * k * k;
    d.f_l = 0.2 * k4 * (5.0 * l_a) + 0.1 * (1.0 - k4) * (1.0 - k4) * pow(5.0 * l_a, 1.0 / 3.0);
    d.n = max(v.background / v.white.y, CAM02_MIN_BACKGROUND_RATIO);
    d.n_bb = 0.725 * pow(1.0 / d.n, 0.2);
    d.z = 1.48 + sqrt(d.n);
    d.c = v.c;
    d.n_c = v.n_c;
    d.a_w = cam02_achromatic(cam02_post_adaptation(cam02_cone(rgb_w, d.d_rgb), d.f_l), d.n_bb);
    return d;
}

float cam02_eccentricity(float h) {
    return 0.25 * (cos(radians(h) + 2.0) + 3.8);
}

// XYZ → (J, C, h).
vec3 cam02_forward_jch(vec3 xyz, Cam02Viewing v) {
    Cam02Derived d = cam02_derived(v);
    vec3 adapted = cam02_post_adaptation(cam02_cone(xyz * M_CAT02_ROWS, d.d_rgb), d.f_l);
    float a = adapted.x - 12.0 * adapted.y / 11.0 + adapted.z / 11.0;
    float b = (adapted.x + adapted.y - 2.0 * adapted.z) / 9.0;
    a = abs(a) < CAM02_ACHROMATIC_LIMIT ? 0.0 : a;
    b = abs(b) < CAM02_ACHROMATIC_LIMIT ? 0.0 : b;
    float h = hue_degrees(b, a);
    float ratio = cam02_achromatic(adapted, d.n_bb) / d.a_w;
    // Odd in A/A_w, so colours of negative luminance round-trip (see cam02.rs).
    float j = copy_sign(100.0 * pow(abs(ratio), d.c * d.z), ratio);
    float root_j = sqrt(abs(j) / 100.0);
    float denominator = adapted.x + adapted.y + 21.0 / 20.0 * adapted.z;
    float t = denominator != 0.0
        ? 50000.0 / 13.0 * d.n_c * d.n_bb * cam02_eccentricity(h) * hypot2(a, b) / denominator
        : 0.0;
    // Signed outside the spectral locus, as in cam02.rs.
    float chroma = copy_sign(pow(abs(t), 0.9) * root_j * pow(1.64 - pow(0.29, d.n), 0.73), t);
    return vec3(j, chroma, h);
}

// (J, C, h) → XYZ.
vec3 cam02_inverse_jch(vec3 jch, Cam02Viewing v) {
    float j = jch.x, chroma = jch.y, h = jch.z;
    if (j == 0.0) {
        return vec3(0.0);
    }
    Cam02Derived d = cam02_derived(v);
    float t = copy_sign(pow(abs(chroma) / (sqrt(abs(j) / 100.0) * pow(1.64 - pow(0.29, d.n), 0.73)), 1.0 / 0.9), chroma);
    float big_a = copy_sign(d.a_w * pow(abs(j) / 100.0, 1.0 / (d.c * d.z)), j);
    float p2 = big_a / d.n_bb + 0.305;
    const float p3 = 21.0 / 20.0;
    float s = sin(radians(h)), c = cos(radians(h));
    float a = 0.0, b = 0.0;
    if (t != 0.0) {
        float p1 = (50000.0 / 13.0 * d.n_c * d.n_bb) * cam02_eccentricity(h) / t;
        if (abs(s) >= abs(c)) {
            float p4 = p1 / s;
            b = p2 * (2.0 + p3) * (460.0 / 1403.0)
                / (p4 + (2.0 + p3) * (220.0 / 1403.0) * (c / s) - 27.0 / 1403.0 + p3 * (6300.0 / 1403.0));
            a = b * c / s;
        } else {
            float p5 = p1 / c;
            a = p2 * (2.0 + p3) * (460.0 / 1403.0)
                / (p5 + (2.0 + p3) * (220.0 / 1403.0) - (27.0 / 1403.0 - p3 * (6300.0 / 1403.0)) * (s / c));
            b = a * s / c;
        }
    }
    vec3 adapted = vec3(460.0 * p2 + 451.0 * a + 288.0 * b,
                        460.0 * p2 - 891.0 * a - 261.0 * b,
                        460.0 * p2 - 220.0 * a - 6300.0 * b) / 1403.0;
    vec3 cone;
    for (int i = 0; i < 3; ++i) {
        float x = adapted[i] - 0.1;
        float magnitude = min(abs(x), 399.999);
        cone[i] = copy_sign((100.0 / d.f_l) * pow(27.13 * magnitude / (400.0 - magnitude), 1.0 / 0.42), x);
    }
    vec3 rgb_c = (cone * M_HPE_INVERSE_ROWS) * M_CAT02_ROWS;
    return (rgb_c / d.d_rgb) * M_CAT02_INVERSE_ROWS;
}

#endif
