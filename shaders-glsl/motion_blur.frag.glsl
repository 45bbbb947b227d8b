#version 460
// Motion blur, step 3: the reconstruction, after McGuire et al. (2012). Where the
// neighbourhood's dominant blur is under half a pixel the pixel is returned exactly (a still
// scene is left untouched). Else SAMPLES points Y along the dominant blur vector v_N, spread
// evenly over its extent [−½, ½]·v_N (jittered per pixel against banding), each classified as
// McGuire does by a soft depth test: Y in front of the centre X (or the same surface) is a
// foreground sample, which reaches X if X lies on its trail (distance < its blur radius r_Y);
// Y behind X is background, which X's own motion uncovers (distance < r_X). Unlike the paper's
// cone weights, each sample weighs the time it shows at X: spacing / (2 r) (a point moving 2r
// during the exposure covers a pixel for 1/(2r) of it), and X's own colour takes the rest of
// the exposure. For one surface sliding over a static one this is the exact time average (the
// paper's cones shortened a test edge's blur to 7 px where the sub-frame average spread 11).
// Blur vectors are velocity × shutter: the motion during the exposure, centred on the frame's
// time; radii are half their length.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

layout(constant_id = MOTION_BLUR_SPEC_SAMPLES) const int SAMPLES = 15;
// The still pipeline (a motionless frame): every pixel as it is, which is what the full pass
// returns where nothing moves, in one fetch.
layout(constant_id = MOTION_BLUR_SPEC_STILL) const bool STILL = false;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D colour;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D velocity;
layout(set = POST_SET, binding = 2) uniform sampler2D depth_texture;
layout(set = POST_SET, binding = 3) uniform sampler2D neighbours;
layout(push_constant) uniform MotionBlurPush { MotionBlurConstants blur; };

layout(location = 0) out vec4 result;

// View depth from reversed-Z (0: nothing drawn, infinitely far).
float view_depth(float d) {
    if (d <= 0.0) {
        return 1e30;
    }
    vec4 v = frame.view_from_clip * vec4(0.0, 0.0, d, 1.0);
    return -v.z / v.w;
}

// 1 where a is in front of b, fading to 0 over soft_depth behind it.
float in_front(float za, float zb) {
    return clamp(1.0 - (za - zb) / blur.soft_depth, 0.0, 1.0);
}

// 1 within `radius` of the trail's centre, 0 beyond, over half a pixel.
float within(float distance, float radius) {
    return 1.0 - smoothstep(radius - 0.5, radius + 0.5, distance);
}

vec2 blur_of(ivec2 at) {
    vec2 v = texelFetch(velocity, at, 0).rg * blur.shutter;
    float len = length(v);
    float limit = 2.0 * float(blur.tile);
    return len > limit ? v * (limit / len) : v;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(colour, 0) - 1;
    vec3 centre = finite_hdr(texelFetch(colour, pixel, 0).rgb);
    if (STILL) {
        result = vec4(centre, 1.0);
        return;
    }
    vec2 dominant = texelFetch(neighbours, pixel / blur.tile, 0).rg;
    float dominant_radius = 0.5 * length(dominant);
    if (dominant_radius <= 0.25) {
        result = vec4(centre, 1.0);
        return;
    }
    float radius_x = max(0.5 * length(blur_of(pixel)), 0.5);
    float z_x = view_depth(texelFetch(depth_texture, pixel, 0).r);
    float spacing = 2.0 * dominant_radius / float(SAMPLES);
    vec3 sum = vec3(0.0);
    float covered = 0.0;
    // Interleaved gradient noise (Jimenez 2014) for the samples' offset along the line.
    float jitter = fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715)))) - 0.5;
    for (int i = 0; i < SAMPLES; i++) {
        float t = mix(-1.0, 1.0, (float(i) + 0.5 + jitter) / float(SAMPLES));
        vec2 offset = 0.5 * t * dominant;
        ivec2 y = clamp(ivec2(floor(gl_FragCoord.xy + offset)), ivec2(0), last);
        float distance = length(offset);
        float z_y = view_depth(texelFetch(depth_texture, y, 0).r);
        float radius_y = max(0.5 * length(blur_of(y)), 0.5);
        float front = in_front(z_y, z_x);
        float w = front * within(distance, radius_y) * spacing / (2.0 * radius_y)
            + (1.0 - front) * within(distance, radius_x) * spacing / (2.0 * radius_x);
        sum += w * finite_hdr(texelFetch(colour, y, 0).rgb);
        covered += w;
    }
    // Over-covered (overlapping trails): normalised; else X's own colour for the rest.
    vec3 blurred = covered > 1.0 ? sum / covered : sum + (1.0 - covered) * centre;
    result = vec4(finite_hdr(blurred), 1.0);
}
