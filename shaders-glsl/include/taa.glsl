// What the two kernels of TAA share (taa.frag.glsl fetches each pixel's neighbourhood, taa.comp.glsl
// reads it from a shared-memory tile; taa.frag.glsl says what the pass computes): the colour
// space of the neighbourhood clip, the history's Catmull-Rom filter and the resolve of one pixel
// from its neighbourhood's statistics; and the inputs both read, the same bindings. Included
// after bindings.glsl, gpu_types.glsl and post.glsl.
#ifndef TAA_GLSL
#define TAA_GLSL

layout(constant_id = TAA_SPEC_CLIP) const uint CLIP = TAA_VARIANCE;
// TAA_CATMULL_ROM: the history through a 5-tap Catmull-Rom; TAA_BILINEAR: one bilinear tap.
layout(constant_id = TAA_SPEC_HISTORY) const uint HISTORY = TAA_CATMULL_ROM;
// The colour neighbourhood: 3×3 (TAA_BOX) or the centre and its 4 neighbours (TAA_CROSS).
layout(constant_id = TAA_SPEC_NEIGHBOURHOOD) const uint NEIGHBOURHOOD = TAA_BOX;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D current;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D velocity;
layout(set = POST_SET, binding = 2) uniform sampler2D depth_texture;
layout(set = POST_SET, binding = 3) uniform sampler2D history;
layout(push_constant) uniform TaaPush { TaaConstants taa; };

// What the history stores where nothing is drawn (reversed-Z depth 0: the far plane at infinity).
const float BACKGROUND_DEPTH = 65504.0;

vec3 to_ycocg(vec3 c) {
    return vec3(0.25 * c.r + 0.5 * c.g + 0.25 * c.b, 0.5 * c.r - 0.5 * c.b, -0.25 * c.r + 0.5 * c.g - 0.25 * c.b);
}

vec3 from_ycocg(vec3 c) {
    return vec3(c.x + c.y - c.z, c.x + c.z, c.x - c.y - c.z);
}

// Tonemapped weighting (Karis): bounded, invertible for max channel < 1.
vec3 compress(vec3 c) {
    return c / (1.0 + max(c.r, max(c.g, c.b)));
}

vec3 expand(vec3 c) {
    return c / max(1.0 - max(c.r, max(c.g, c.b)), 1.0 / HDR_LIMIT);
}

vec3 world_position(vec2 pixel_centre, float depth) {
    vec2 ndc = vec2(pixel_centre.x / frame.extent.x * 2.0 - 1.0, 1.0 - pixel_centre.y / frame.extent.y * 2.0);
    vec4 w = frame.world_from_clip * vec4(ndc, depth, 1.0);
    return w.xyz / w.w;
}

// The history at `uv` through a Catmull-Rom filter, folded into 5 bilinear taps (the 4 corner
// taps of the 4×4 kernel dropped: their weights are small and negative).
vec4 history_catmull_rom(vec2 uv) {
    vec2 size = vec2(textureSize(history, 0));
    vec2 position = uv * size;
    vec2 centre = floor(position - 0.5) + 0.5;
    vec2 f = position - centre;
    vec2 w0 = f * (-0.5 + f * (1.0 - 0.5 * f));
    vec2 w1 = 1.0 + f * f * (-2.5 + 1.5 * f);
    vec2 w2 = f * (0.5 + f * (2.0 - 1.5 * f));
    vec2 w3 = f * f * (-0.5 + 0.5 * f);
    vec2 w12 = w1 + w2;
    vec2 offset12 = w2 / w12;
    vec2 p0 = (centre - 1.0) / size;
    vec2 p3 = (centre + 2.0) / size;
    vec2 p12 = (centre + offset12) / size;
    vec4 sum = vec4(0.0);
    sum += textureLod(history, vec2(p12.x, p0.y), 0.0) * (w12.x * w0.y);
    sum += textureLod(history, vec2(p0.x, p12.y), 0.0) * (w0.x * w12.y);
    sum += textureLod(history, vec2(p12.x, p12.y), 0.0) * (w12.x * w12.y);
    sum += textureLod(history, vec2(p3.x, p12.y), 0.0) * (w3.x * w12.y);
    sum += textureLod(history, vec2(p12.x, p3.y), 0.0) * (w12.x * w3.y);
    float total = w12.x * w0.y + w0.x * w12.y + w12.x * w12.y + w3.x * w12.y + w12.x * w3.y;
    return sum / total;
}

// Clips `h` towards the box centre `c` until it is inside the box of half-extent `e`.
vec3 clip_towards(vec3 h, vec3 c, vec3 e) {
    vec3 d = h - c;
    vec3 ratio = abs(d) / max(e, vec3(1e-6));
    float m = max(ratio.x, max(ratio.y, ratio.z));
    return m > 1.0 ? c + d / m : h;
}

// A pixel's neighbourhood: its own colour, the colour moments (in compressed YCoCg) of the 3×3
// box or the cross, and the reversed-Z depths of the cross in the order up, left, centre,
// right, down.
struct Neighbourhood {
    vec3 centre;
    vec3 mean;
    vec3 square;
    vec3 lo;
    vec3 hi;
    float cross_depth[5];
};

Neighbourhood empty_neighbourhood() {
    Neighbourhood nb;
    nb.centre = vec3(0.0);
    nb.mean = vec3(0.0);
    nb.square = vec3(0.0);
    nb.lo = vec3(1e30);
    nb.hi = vec3(-1e30);
    return nb;
}

// Adds one tap (already in compressed YCoCg) to the moments.
void add_tap(inout Neighbourhood nb, vec3 c) {
    nb.mean += c;
    nb.square += c * c;
    nb.lo = min(nb.lo, c);
    nb.hi = max(nb.hi, c);
}

// The pixel at `pixel` (its centre `frag_coord`) resolved from its neighbourhood: the HDR image
// the post chain reads and the next frame's history (the colour and the linear depth).
void taa_resolve(vec2 frag_coord, ivec2 pixel, ivec2 last, Neighbourhood nb, out vec4 resolved, out vec4 next_history) {
    vec3 centre = nb.centre;
    vec3 mean = nb.mean;
    vec3 square = nb.square;
    vec3 lo = nb.lo;
    vec3 hi = nb.hi;
    const ivec2 CROSS[5] = ivec2[](ivec2(0, -1), ivec2(-1, 0), ivec2(0, 0), ivec2(1, 0), ivec2(0, 1));
    float cross_depth[5] = nb.cross_depth;
    float nearest = -1.0;
    ivec2 nearest_offset = ivec2(0);
    for (int k = 0; k < 5; k++) {
        if (cross_depth[k] > nearest) {
            nearest = cross_depth[k];
            nearest_offset = CROSS[k];
        }
    }
    ivec2 nearest_at = clamp(pixel + nearest_offset, ivec2(0), last);
    const float TAPS = NEIGHBOURHOOD == TAA_BOX ? 9.0 : 5.0;
    mean /= TAPS;
    vec3 sigma = sqrt(max(square / TAPS - mean * mean, vec3(0.0)));

    // The linear depth of the neighbourhood's nearest surface now, and what it was for the
    // previous camera. The nearest of the cross rather than the pixel's own: under jitter an edge
    // pixel's own sample alternates between the surfaces on either side, which would read as a
    // disocclusion every frame; its nearest neighbour stays the one in front.
    float depth = nearest;
    float depth_now = BACKGROUND_DEPTH;
    float depth_before = BACKGROUND_DEPTH;
    vec2 motion = texelFetch(velocity, nearest_at, 0).rg;
    // Where the surface moved itself (its motion is not the camera's), where it was is not
    // `world` seen by the previous camera: no depth to compare, the neighbourhood clip alone
    // guards the history there.
    bool moved_itself = false;
    if (depth > 0.0) {
        vec3 world = world_position(vec2(nearest_at) + 0.5, depth);
        vec4 now = frame.unjittered_clip_from_world * vec4(world, 1.0);
        vec4 before = frame.previous_clip_from_world * vec4(world, 1.0);
        depth_now = frame.camera_position.w == 0.0 ? now.z : now.w;
        depth_before = frame.camera_position.w == 0.0 ? before.z : before.w;
        vec2 camera_motion = (now.xy / now.w - before.xy / before.w) * vec2(0.5, -0.5) * frame.extent;
        moved_itself = distance(motion, camera_motion) > 0.5;
    }
    next_history.a = depth_now;

    vec2 size = vec2(last + 1);
    vec2 uv_before = (frag_coord - motion) / size;
    bool on_screen = all(greaterThanEqual(uv_before, vec2(0.0))) && all(lessThanEqual(uv_before, vec2(1.0)));
    vec3 colour = compress(centre);
    if (taa.history_valid != 0u && on_screen) {
        vec4 h = HISTORY == TAA_CATMULL_ROM ? history_catmull_rom(uv_before) : textureLod(history, uv_before, 0.0);
        // the history's depth without the filter's overshoot: the nearest texel's
        float h_depth = texelFetch(history, clamp(ivec2(uv_before * size), ivec2(0), last), 0).a;
        float reference = max(min(depth_before, h_depth), 1e-4);
        // (A still frame with a valid history never comes here: it takes taa_still.)
        bool same_surface = moved_itself || abs(h_depth - depth_before) <= taa.depth_tolerance * reference;
        if (same_surface) {
            vec3 past = to_ycocg(compress(finite_hdr(h.rgb)));
            if (CLIP == TAA_CLAMP) {
                past = clamp(past, lo, hi);
            } else {
                vec3 box_lo = max(lo, mean - taa.clip_gamma * sigma);
                vec3 box_hi = min(hi, mean + taa.clip_gamma * sigma);
                past = clip_towards(past, 0.5 * (box_lo + box_hi), 0.5 * (box_hi - box_lo));
            }
            colour = mix(from_ycocg(past), colour, taa.blend);
        }
    }
    vec3 hdr = finite_hdr(expand(max(colour, vec3(0.0))));
    resolved = vec4(hdr, 1.0);
    next_history.rgb = hdr;
}

// A still frame's pixel (taa.still, with a valid history): the jittered colour blended into the
// history at the same pixel, in taa_resolve's colour space, with the history kept whole (the
// view has not moved, so the history's texel is the pixel's: the Catmull-Rom filter at a texel
// centre is that texel; and neither rejection applies: a depth or a colour outside this frame's
// neighbourhood is another jitter's sample of the same image, not a disocclusion or a ghost). The history keeps its depth: the
// view is the same, and the next moving frame compares against it. Two fetches instead of the
// neighbourhood's 9, 2 gathers and the 6 history taps.
void taa_still(ivec2 pixel, out vec4 resolved, out vec4 next_history) {
    vec3 colour = compress(finite_hdr(texelFetch(current, pixel, 0).rgb));
    vec4 h = texelFetch(history, pixel, 0);
    vec3 past = to_ycocg(compress(finite_hdr(h.rgb)));
    colour = mix(from_ycocg(past), colour, taa.blend);
    vec3 hdr = finite_hdr(expand(max(colour, vec3(0.0))));
    resolved = vec4(hdr, 1.0);
    next_history = vec4(hdr, h.a);
}

#endif
