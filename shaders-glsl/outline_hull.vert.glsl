#version 460
// Inverted hull: each opaque draw again, its front faces culled, every vertex pushed out along
// its hull normal (the file's normal, or the average of the normals of every vertex at the same
// position: split normals of a hard-edged mesh would push its faces apart and open gaps at
// the edges). What stays visible outside the object's silhouette, behind nothing nearer, is
// the outline. Width in world units, or constant in pixels: the offset is then applied in clip
// space along the normal's screen direction, scaled by w so that it survives the divide.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(constant_id = OUTLINE_SPEC_PIXELS) const bool PIXELS = true;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(push_constant) uniform HullPush { OutlineHullConstants hull; };

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_hull_normal;

void main() {
    mat3 normal_from_object = transpose(inverse(mat3(hull.world_from_object)));
    vec3 n = normal_from_object * in_hull_normal;
    n = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0);
    vec4 world = hull.world_from_object * vec4(in_position, 1.0);
    if (PIXELS) {
        vec4 clip = frame.clip_from_world * world;
        // The normal's direction on screen, in pixels (NDC is 2 wide over `extent` pixels).
        vec2 screen = (frame.clip_from_world * vec4(n, 0.0)).xy * frame.extent;
        float len = length(screen);
        vec2 offset = len > 1e-6 ? screen / len : vec2(0.0);
        clip.xy += offset * (2.0 * hull.width / frame.extent) * clip.w;
        gl_Position = clip;
    } else {
        gl_Position = frame.clip_from_world * vec4(world.xyz + n * hull.width, 1.0);
    }
}
