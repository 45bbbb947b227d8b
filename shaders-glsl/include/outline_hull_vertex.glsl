// The inverted hull's vertex stage, included by outline_hull.vert.glsl and, with HULL_VELOCITY
// (the frame has TAA or motion blur, which read the velocity), outline_hull_velocity.vert.glsl.
// Inverted hull: each opaque draw again, its front faces culled, every vertex pushed out along
// its hull normal (the file's normal, or the average of the normals of every vertex at the same
// position: split normals of a hard-edged mesh would push its faces apart and open gaps at
// the edges). What stays visible outside the object's silhouette, behind nothing nearer, is
// the outline. Width in world units, or constant in pixels: the offset is then applied in clip
// space along the normal's screen direction, scaled by w so that it survives the divide.

// With HULL_VELOCITY the same offset is applied to the previous frame's pose under the previous
// camera, so the outline's pixels move with their object in the velocity target as the
// object's own pixels do (and TAA reprojects them, and motion blur smears them, with it).
#ifndef OUTLINE_HULL_VERTEX_GLSL
#define OUTLINE_HULL_VERTEX_GLSL

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(constant_id = OUTLINE_SPEC_PIXELS) const bool PIXELS = true;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(push_constant) uniform HullPush { OutlineHullConstants hull; };

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_hull_normal;
#ifdef HULL_VELOCITY
layout(location = 0) out vec4 out_current_clip;
layout(location = 1) out vec4 out_previous_clip;
#endif

// The hull vertex of `world_from_object` seen through `clip_from_world`: the vertex pushed out
// along its hull normal, by `hull.width` pixels on screen (PIXELS) or world units.
vec4 hull_vertex(mat4 world_from_object, mat4 clip_from_world) {
    mat3 normal_from_object = transpose(inverse(mat3(world_from_object)));
    vec3 n = normal_from_object * in_hull_normal;
    n = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0);
    vec4 world = world_from_object * vec4(in_position, 1.0);
    if (PIXELS) {
        vec4 clip = clip_from_world * world;
        // The normal's direction on screen, in pixels (NDC is 2 wide over `extent` pixels).
        vec2 screen = (clip_from_world * vec4(n, 0.0)).xy * frame.extent;
        float len = length(screen);
        vec2 offset = len > 1e-6 ? screen / len : vec2(0.0);
        clip.xy += offset * (2.0 * hull.width / frame.extent) * clip.w;
        return clip;
    }
    return clip_from_world * vec4(world.xyz + n * hull.width, 1.0);
}

void main() {
    gl_Position = hull_vertex(hull.world_from_object, frame.clip_from_world);
#ifdef HULL_VELOCITY
    // Rows back to a matrix: column c holds element c of each row.
    vec4 r0 = hull.previous_rows[0], r1 = hull.previous_rows[1], r2 = hull.previous_rows[2];
    mat4 previous = mat4(vec4(r0.x, r1.x, r2.x, 0.0), vec4(r0.y, r1.y, r2.y, 0.0),
                         vec4(r0.z, r1.z, r2.z, 0.0), vec4(r0.w, r1.w, r2.w, 1.0));
    out_current_clip = hull_vertex(hull.world_from_object, frame.unjittered_clip_from_world);
    out_previous_clip = hull_vertex(previous, frame.previous_clip_from_world);
#endif
}

#endif

