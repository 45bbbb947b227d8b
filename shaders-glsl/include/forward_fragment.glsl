// Forward pass, fragment stage: linear HDR radiance (RGBA16F) at location 0, then the outputs
// later passes or the host read, each only when the pipeline's OUTPUTS asks for it, packed at
// the next locations in this order: the view-space normal, the screen-space velocity, the three
// analysis outputs of the shadow truth. Packed, so a pipeline's colour attachments have no gap
// (a gap's undefined format is an interface mismatch for the validation layer). The shading is
// in include/forward_shading.glsl.

#include "include/forward_shading.glsl"
#include "include/post.glsl"
#include "include/velocity.glsl"

// Every output is declared; those past the pipeline's attachment count are discarded.
layout(location = 0) out vec4 out_hdr;
layout(location = 1) out vec4 out_1;
layout(location = 2) out vec4 out_2;
layout(location = 3) out vec4 out_3;
layout(location = 4) out vec4 out_4;
layout(location = 5) out vec4 out_5;

// Locations of the optional outputs (constants: OUTPUTS is one).
const uint NORMALS_LOCATION = 1u;
const uint VELOCITY_LOCATION = WRITES_NORMALS ? 2u : 1u;
const uint ANALYSIS_LOCATION = VELOCITY_LOCATION + (WRITES_VELOCITY ? 1u : 0u);

void write_output(uint location, vec4 value) {
    switch (location) {
    case 1u: out_1 = value; break;
    case 2u: out_2 = value; break;
    case 3u: out_3 = value; break;
    case 4u: out_4 = value; break;
    case 5u: out_5 = value; break;
    }
}


void main() {
    Shaded s = shade();
    // Clamped at the largest half float: an emissive of 1e6 stores 65504, never +Inf
    // (include/post.glsl).
    vec3 radiance = min(s.radiance, vec3(HDR_LIMIT));
    // Alpha: 1, or for a blended material its coverage, which the blend state composites with
    // ("over": radiance · α + behind · (1 − α)); the velocity composites the same way, the other
    // outputs are masked off for it.
    float alpha = IS_BLENDED ? clamp(s.alpha, 0.0, 1.0) : 1.0;
    out_hdr = vec4(DEBUG_VIEW == DEBUG_VIEW_SHADOW_MASK ? vec3(s.visibility) : radiance, alpha);
    if (WRITES_NORMALS) {
        // View-space shading normal, n · ½ + ½ (A2B10G10R10_UNORM: it averages sensibly under an
        // MSAA resolve; decode with normalize(2c − 1)).
        // Alpha: the coverage, for a device without independentBlend, where a blended surface's
        // every output blends "over" (with it the normals are masked off for a blended one).
        write_output(NORMALS_LOCATION, vec4(normalize(mat3(frame.view_from_world) * s.normal) * 0.5 + 0.5, alpha));
    }
    if (WRITES_VELOCITY) {
        // Pixels this surface point moved since the previous frame, x right, y down (RG16F).
        // Alpha (not stored) is the coverage: a blended surface's velocity composites "over"
        // the motion behind it, as its radiance does.
#ifdef FORWARD_VELOCITY
        write_output(VELOCITY_LOCATION, vec4(pixel_of(current_clip, frame.extent) - pixel_of(previous_clip, frame.extent), 0.0, alpha));
#endif
    }
    if (WRITES_ANALYSIS) {
        // World position (w = 1 where something is drawn), normal + key visibility, the key
        // light's contribution before visibility (RGBA32F each).
        write_output(ANALYSIS_LOCATION, vec4(world_position, 1.0));
        write_output(ANALYSIS_LOCATION + 1u, vec4(s.normal, s.visibility));
        write_output(ANALYSIS_LOCATION + 2u, vec4(s.key_direct, 0.0));
    }
}
