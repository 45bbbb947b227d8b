// Depth of field: the gather that scatters, shared by dof_gather (the disc over the whole radius)
// and dof_composite (the full-resolution pixels of small circles at half resolution).
//
// Each tap is a point of the scene whose own circle of confusion covers this pixel or not (its
// radius larger than its distance: the disc bokeh). A covering tap spreads its light over π r²
// pixels, so it covers the area the tap stands for over that of its circle. Taps fall into three
// layers by signed radius (which grows with depth): in front of the pixel's surface, at it
// (within a pixel of its radius), and behind it. Each layer has its coverage α (clamped to 1) and
// its mean colour, and the layers composite front to back: near over the pixel's own layer over
// what is behind,
//   C = α_n N + (1 − α_n) (α_s S + (1 − α_s) B).
// So a blurred foreground spreads over a sharp background (near taps cover the pixel), a sharp
// surface hides the blurred background behind it (its own layer covers fully), and a defocused
// surface lets the background show through near its edges (its own layer covers only part of
// the pixel), as a lens does.
#ifndef DOF_GATHER_GLSL
#define DOF_GATHER_GLSL

const float DOF_PI = 3.14159265358979;
const float GOLDEN_ANGLE = 2.39996323;
// Up to this radius the disc is every pixel whose centre lies within it (grid reach 1: 3 × 3,
// reach 2: the 21 of 5 × 5 within 2½ px), each tap standing for one pixel: exact where the
// spiral's 32 points on 3–20 pixels put several on one texel and none on its neighbour.
const float DOF_GRID_RADIUS = 2.5;

// The half-resolution path blurs by itself: its 2 × 2 downsample is a box of variance ⅓ px² a
// side and its bilinear upsample a tent of ⅔ px², 1 px² in all, and a disc of radius r has
// variance r² / 4. So the half-resolution gather draws the disc of radius √(r² − 4) that, blurred
// by them, has the lens's variance (a disc of 2 px or less is the downsample and upsample alone).
// Measured on the default scene at 640×360 (RMSE / FLIP against the lens): r itself 0.0144 /
// 0.0100, √(r² − 3) 0.0137 / 0.0080, √(r² − 4) 0.0138 / 0.0079, √(r² − 5) 0.0139 / 0.0078; on the
// DOF lesson at 320×180, 0.0367 / 0.0289, 0.0368 / 0.0289, 0.0363 / 0.0289, 0.0375 / 0.0296.
const float DOF_HALF_EXCESS = 4.0;

float half_resolution_radius(float r) {
    return sign(r) * sqrt(max(r * r - DOF_HALF_EXCESS, 0.0));
}

// Per layer (near, same, behind): weighted colour and coverage.
struct Layers {
    vec3 near;
    vec3 same;
    vec3 behind;
    vec3 cover;
};

Layers no_layers() {
    return Layers(vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
}

float within(float distance, float radius) {
    return clamp(radius - distance + 0.5, 0.0, 1.0);
}

// A tap of colour and signed radius `tap`, `distance` pixels away, standing for `area` pixels.
// Covers when its own radius (not the half-pixel floor of the area) reaches this pixel: an
// in-focus neighbour does not bleed into it.
void add_tap(inout Layers layers, vec4 tap, float distance, float area, float centre_radius) {
    float tap_radius = max(abs(tap.a), 0.5);
    float w = within(distance, abs(tap.a)) * area / (DOF_PI * tap_radius * tap_radius);
    vec3 lit = w * tap.rgb;
    // (selects, not a runtime-indexed local array: that goes through scratch memory)
    bool near = tap.a < centre_radius - 1.0;
    bool behind = tap.a > centre_radius + 1.0;
    layers.near += near ? lit : vec3(0.0);
    layers.behind += behind ? lit : vec3(0.0);
    layers.same += !near && !behind ? lit : vec3(0.0);
    layers.cover += vec3(near ? w : 0.0, !near && !behind ? w : 0.0, behind ? w : 0.0);
}

// Every pixel whose centre is within reach + ½ of `pixel`, each standing for one pixel, at its
// texel's distance.
void gather_grid(sampler2D coc, const int reach, ivec2 pixel, float centre_radius, inout Layers layers) {
    ivec2 last = textureSize(coc, 0) - 1;
    for (int y = -reach; y <= reach; y++) {
        for (int x = -reach; x <= reach; x++) {
            // (a constant after unrolling: the corners drop out at compile time)
            if (float(x * x + y * y) > (float(reach) + 0.5) * (float(reach) + 0.5)) {
                continue;
            }
            vec4 tap = texelFetch(coc, clamp(pixel + ivec2(x, y), ivec2(0), last), 0);
            add_tap(layers, tap, length(vec2(x, y)), 1.0, centre_radius);
        }
    }
}

// `count` taps on a disc of `radius` (a golden-angle spiral, uniform in area), each standing for
// π radius² / count pixels.
void gather_spiral(sampler2D coc, const int count, float radius, ivec2 pixel, float centre_radius, inout Layers layers) {
    ivec2 last = textureSize(coc, 0) - 1;
    float area = DOF_PI * radius * radius / float(count);
    // The spiral's direction turns by the golden angle a tap: one rotation instead of a cosine
    // and a sine per tap.
    const mat2 TURN = mat2(cos(GOLDEN_ANGLE), sin(GOLDEN_ANGLE), -sin(GOLDEN_ANGLE), cos(GOLDEN_ANGLE));
    vec2 direction = vec2(1.0, 0.0);
    for (int i = 0; i < count; i++) {
        float r = radius * sqrt((float(i) + 0.5) / float(count));
        vec2 offset = r * direction;
        direction = TURN * direction;
        ivec2 texel = clamp(ivec2(floor(vec2(pixel) + 0.5 + offset)), ivec2(0), last);
        vec4 tap = texelFetch(coc, texel, 0);
        // For a tap of a small circle the distance is its texel's centre's, not its point's: the
        // first taps of a wide disc, under a pixel or two out, land on a neighbour a whole pixel
        // away, and a bright sharp object beside a blurred background bled into it as a halo.
        // For a large circle the point's distance (within a pixel of the texel's) keeps the
        // disc's edge smooth; between them, a ramp.
        float d = mix(length(vec2(texel - pixel)), r, clamp(abs(tap.a) - 0.5, 0.0, 1.0));
        add_tap(layers, tap, d, area, centre_radius);
    }
}

// A disc of at most DOF_GRID_RADIUS around `pixel`: the smaller grid that holds it.
Layers gather_small(sampler2D coc, float radius, ivec2 pixel, float centre_radius) {
    Layers layers = no_layers();
    if (radius <= 1.5) {
        gather_grid(coc, 1, pixel, centre_radius, layers);
    } else {
        gather_grid(coc, 2, pixel, centre_radius, layers);
    }
    return layers;
}

// The disc of `radius` around `pixel`: the grid up to DOF_GRID_RADIUS, the spiral of `count`
// taps beyond.
Layers gather_disc(sampler2D coc, const int count, float radius, ivec2 pixel, float centre_radius) {
    if (radius <= DOF_GRID_RADIUS) {
        return gather_small(coc, radius, pixel, centre_radius);
    }
    Layers layers = no_layers();
    gather_spiral(coc, count, radius, pixel, centre_radius, layers);
    return layers;
}

// The layers composited front to back (rgb) and the near field's coverage (a).
vec4 composite_layers(Layers layers, vec3 own_colour) {
    vec3 same = layers.cover.y > 0.0 ? layers.same / layers.cover.y : own_colour;
    vec3 behind = layers.cover.z > 0.0 ? layers.behind / layers.cover.z : same;
    vec3 near = layers.cover.x > 0.0 ? layers.near / layers.cover.x : same;
    // Nothing of the pixel's own layer reached it (taps all missed): its own colour.
    float own = layers.cover.y > 0.0 ? clamp(layers.cover.y, 0.0, 1.0) : (layers.cover.z > 0.0 ? 0.0 : 1.0);
    vec3 back = mix(behind, same, own);
    float near_alpha = clamp(layers.cover.x, 0.0, 1.0);
    return vec4(mix(back, near, near_alpha), near_alpha);
}

#endif
