// Colour science in f32: the GLSL twins of src/color/mod.rs (same names, same policies: angles
// in degrees in [0, 360), grey hue 0, black's chromaticity is the white's).
//
// Matrices are written row by row and applied as `v * M_ROWS` (GLSL's row-vector product), so
// the literals read like the Rust `Mat3` rows.
#ifndef COLOR_GLSL
#define COLOR_GLSL

// Space codes: `Space as u32` in Rust.
#define COLOR_SPACE_LINEAR_SRGB 0u
#define COLOR_SPACE_SRGB 1u
#define COLOR_SPACE_XYZ 2u
#define COLOR_SPACE_XYY 3u
#define COLOR_SPACE_LAB 4u
#define COLOR_SPACE_LUV 5u
#define COLOR_SPACE_LCHAB 6u
#define COLOR_SPACE_LCHUV 7u
#define COLOR_SPACE_HSV 8u
#define COLOR_SPACE_CAM02_JCH 9u

const float PI_COLOR = 3.14159265358979;

// Linear sRGB → XYZ (white Y = 1), derived in f64 from the sRGB primaries and D65 by
// `srgb_to_xyz_matrix()`; the GPU-vs-CPU tests hold these literals to it.
const mat3 SRGB_TO_XYZ_ROWS = mat3(vec3(0.4123907992659593, 0.357584339383878, 0.1804807884018343),
                                   vec3(0.21263900587151024, 0.715168678767756, 0.07219231536073371),
                                   vec3(0.01933081871559182, 0.11919477979462598, 0.9505321522496607));
const mat3 XYZ_TO_SRGB_ROWS = mat3(vec3(3.2409699419045226, -1.537383177570094, -0.49861076029300344),
                                   vec3(-0.9692436362808796, 1.8759675015077204, 0.0415550574071756),
                                   vec3(0.05563007969699363, -0.2039769588889765, 1.0569715142428784));

// CIE 15:2004 constants: ε = (6/29)³, κ = (29/3)³.
const float CIE_EPSILON = 216.0 / 24389.0;
const float CIE_KAPPA = 24389.0 / 27.0;

// sqrt(a² + b²) without overflow of the squares (GLSL's length() squares directly).
float hypot2(float a, float b) {
    float m = max(abs(a), abs(b));
    if (m == 0.0) {
        return 0.0;
    }
    vec2 r = vec2(a, b) / m;
    return m * sqrt(dot(r, r));
}

float copy_sign(float magnitude, float sign_of) {
    return sign_of < 0.0 ? -magnitude : magnitude;
}

// IEC 61966-2-1, odd-symmetric for negatives; the linear segment avoids pow's infinite slope.
float srgb_encode(float c) {
    float a = abs(c);
    return copy_sign(a <= 0.0031308 ? 12.92 * a : 1.055 * pow(a, 1.0 / 2.4) - 0.055, c);
}

vec3 srgb_encode(vec3 c) {
    return vec3(srgb_encode(c.r), srgb_encode(c.g), srgb_encode(c.b));
}

// The sRGB encoding of display-linear values in [0, 1] (a tonemap's output, which the caller
// clamps there): the exact toe, and
// x^(1/2.4) as a [4/4] minimax rational in t = √x fitted on [√0.0031308, 1] — max error 9.3e-8
// (f64), 5.8e-7 after f32 evaluation and 1.055 g − 0.055, under the ~1e-6 a 3-ULP pow is allowed
// (Vulkan precision rules). A square root, nine multiply-adds and a division instead of pow's
// log2 and exp2: on llvmpipe the pow was most of the tonemap pass. CPU twin with the same
// constants: srgb_encode_unit in src/color/mod.rs.
const float SRGB_P0 = 3.677241453e-03, SRGB_P1 = 2.074887653e+00, SRGB_P2 = 4.379572249e+01;
const float SRGB_P3 = 1.439134510e+02, SRGB_P4 = 6.950683368e+01;
const float SRGB_Q1 = 3.023034823e+01, SRGB_Q2 = 1.334802203e+02, SRGB_Q3 = 9.217001216e+01;
const float SRGB_Q4 = 2.414015484e+00;

vec3 srgb_encode_unit(vec3 x) {
    vec3 t = sqrt(x);
    vec3 numerator = (((SRGB_P4 * t + SRGB_P3) * t + SRGB_P2) * t + SRGB_P1) * t + SRGB_P0;
    vec3 denominator = (((SRGB_Q4 * t + SRGB_Q3) * t + SRGB_Q2) * t + SRGB_Q1) * t + 1.0;
    vec3 curve = 1.055 * (numerator / denominator) - 0.055;
    return mix(curve, 12.92 * x, lessThanEqual(x, vec3(0.0031308)));
}

float srgb_decode(float v) {
    float a = abs(v);
    return copy_sign(a <= 0.04045 ? a / 12.92 : pow((a + 0.055) / 1.055, 2.4), v);
}

vec3 srgb_decode(vec3 v) {
    return vec3(srgb_decode(v.r), srgb_decode(v.g), srgb_decode(v.b));
}

// Rec. 709 relative luminance of linear sRGB: the Y row of the matrix.
float luminance(vec3 rgb) {
    return dot(rgb, vec3(0.21263900587151024, 0.715168678767756, 0.07219231536073371));
}

vec3 linear_srgb_to_xyz(vec3 rgb, float white_y) {
    return (rgb * SRGB_TO_XYZ_ROWS) * white_y;
}

vec3 xyz_to_linear_srgb(vec3 xyz, float white_y) {
    return (xyz / white_y) * XYZ_TO_SRGB_ROWS;
}

vec3 xyz_to_xyy(vec3 xyz, vec3 white) {
    float sum = xyz.x + xyz.y + xyz.z;
    if (sum == 0.0) {
        float white_sum = white.x + white.y + white.z;
        return vec3(white.x / white_sum, white.y / white_sum, 0.0);
    }
    return vec3(xyz.x / sum, xyz.y / sum, xyz.y);
}

vec3 xyy_to_xyz(vec3 xyy) {
    if (xyy.y == 0.0) {
        return vec3(0.0);
    }
    float k = xyy.z / xyy.y; // Y/y first: x·Y alone can overflow f32
    return vec3(xyy.x * k, xyy.z, (1.0 - xyy.x - xyy.y) * k);
}

float lab_f(float t) {
    return t > CIE_EPSILON ? pow(t, 1.0 / 3.0) : (CIE_KAPPA * t + 16.0) / 116.0;
}

float lab_f_inverse(float f) {
    float cube = f * f * f;
    return cube > CIE_EPSILON ? cube : (116.0 * f - 16.0) / CIE_KAPPA;
}

vec3 xyz_to_lab(vec3 xyz, vec3 white) {
    vec3 f = vec3(lab_f(xyz.x / white.x), lab_f(xyz.y / white.y), lab_f(xyz.z / white.z));
    return vec3(116.0 * f.y - 16.0, 500.0 * (f.x - f.y), 200.0 * (f.y - f.z));
}

vec3 lab_to_xyz(vec3 lab, vec3 white) {
    float fy = (lab.x + 16.0) / 116.0;
    float fx = fy + lab.y / 500.0;
    float fz = fy - lab.z / 200.0;
    float yr = lab.x > CIE_KAPPA * CIE_EPSILON ? fy * fy * fy : lab.x / CIE_KAPPA;
    return vec3(lab_f_inverse(fx), yr, lab_f_inverse(fz)) * white;
}

float cie_lightness(float yr) {
    return yr > CIE_EPSILON ? 116.0 * pow(yr, 1.0 / 3.0) - 16.0 : CIE_KAPPA * yr;
}

// u′v′; (0, 0) stands for "undefined" (black), which the callers test through the denominator.
vec2 uv_prime(vec3 xyz, out bool defined) {
    float d = xyz.x + 15.0 * xyz.y + 3.0 * xyz.z;
    defined = d != 0.0;
    return defined ? vec2(4.0 * xyz.x, 9.0 * xyz.y) / d : vec2(0.0);
}

vec3 xyz_to_luv(vec3 xyz, vec3 white) {
    float l = cie_lightness(xyz.y / white.y);
    bool white_defined, defined;
    vec2 n = uv_prime(white, white_defined);
    vec2 uv = uv_prime(xyz, defined);
    if (!defined) {
        return vec3(l, 0.0, 0.0);
    }
    return vec3(l, 13.0 * l * (uv - n));
}

vec3 luv_to_xyz(vec3 luv, vec3 white) {
    float l = luv.x;
    if (l == 0.0) {
        return vec3(0.0);
    }
    bool white_defined;
    vec2 n = uv_prime(white, white_defined);
    vec2 uv = luv.yz / (13.0 * l) + n;
    float y = (l > CIE_KAPPA * CIE_EPSILON ? pow((l + 16.0) / 116.0, 3.0) : l / CIE_KAPPA) * white.y;
    if (uv.y == 0.0) {
        return vec3(0.0, y, 0.0);
    }
    return vec3(y * 9.0 * uv.x / (4.0 * uv.y), y, y * (12.0 - 3.0 * uv.x - 20.0 * uv.y) / (4.0 * uv.y));
}

// Degrees in [0, 360); atan(0, 0) is undefined in GLSL, so greys are given 0 explicitly.
float hue_degrees(float b, float a) {
    if (a == 0.0 && b == 0.0) {
        return 0.0;
    }
    float h = degrees(atan(b, a));
    h = h < 0.0 ? h + 360.0 : h;
    return h >= 360.0 ? 0.0 : h;
}

vec3 to_lch(vec3 lab) {
    return vec3(lab.x, hypot2(lab.y, lab.z), hue_degrees(lab.z, lab.y));
}

vec3 from_lch(vec3 lch) {
    float h = radians(lch.z);
    return vec3(lch.x, lch.y * cos(h), lch.y * sin(h));
}

vec3 srgb_to_hsv(vec3 rgb) {
    float maximum = max(rgb.r, max(rgb.g, rgb.b));
    float minimum = min(rgb.r, min(rgb.g, rgb.b));
    float delta = maximum - minimum;
    float s = maximum > 0.0 ? delta / maximum : 0.0;
    if (delta <= 0.0) {
        return vec3(0.0, max(s, 0.0), maximum);
    }
    float sector;
    if (maximum == rgb.r) {
        sector = (rgb.g - rgb.b) / delta;
    } else if (maximum == rgb.g) {
        sector = (rgb.b - rgb.r) / delta + 2.0;
    } else {
        sector = (rgb.r - rgb.g) / delta + 4.0;
    }
    float h = mod(sector * 60.0, 360.0);
    return vec3(h >= 360.0 ? 0.0 : h, s, maximum);
}

vec3 hsv_to_srgb(vec3 hsv) {
    float h = mod(hsv.x, 360.0) / 60.0;
    vec3 k = mod(vec3(5.0, 3.0, 1.0) + h, 6.0);
    return hsv.z - hsv.z * hsv.y * clamp(min(k, 4.0 - k), 0.0, 1.0);
}

#endif
