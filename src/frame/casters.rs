//! The shadow-casting lights and their fitted frusta: which lights get a map this frame.

use crate::gpu_types::MAX_SHADOW_CASTERS;
use crate::passes::shadow;
use crate::scene::camera::View;
use crate::scene::shadow::{fit_directional, fit_point, fit_spot, ShadowFrustum};
use crate::scene::{LightKind, Scene};

use super::config::{fisheye_yfov, render_view, Config};

/// One light's shadow map: its fitted frustum and which light it serves.
pub(super) struct Caster {
    pub(super) frustum: ShadowFrustum,
    pub(super) light: usize,
}

/// The casting lights of `config` as `view` sees the scene (none for an HDR input).
pub(super) fn casters_for(scene: &Scene, config: &Config, view: &View) -> Vec<Caster> {
    match config.hdr_input {
        true => Vec::new(),
        false => {
            let view = render_view(config, view, fisheye_yfov(config));
            casters(scene, &view, config.shadows)
        }
    }
}

/// The casting lights: the key light if directional (its frustum fitted to the visible
/// receivers), spot lights (frustum = outer cone, depth fitted to the bounds) and point lights
/// (a cube of six faces, near and far fitted to the bounds), at most MAX_SHADOW_CASTERS. None
/// without shadows.
pub(super) fn casters(scene: &Scene, view: &View, shadows: Option<shadow::Config>) -> Vec<Caster> {
    let Some(shadows) = shadows else {
        return Vec::new();
    };
    let mut fitted = Vec::new();
    for (index, light) in scene.lights.iter().enumerate() {
        let frustum = match light.kind {
            LightKind::Directional if index == 0 => {
                fit_directional(view, &scene.bounds, light.direction, shadows.size)
            }
            LightKind::Spot { outer, .. } => fit_spot(
                light.position,
                light.direction,
                outer,
                &scene.bounds,
                shadows.size,
            ),
            // Faces of half the map size: the 3 × 2 atlas holds 1.5× a map's texels.
            LightKind::Point => fit_point(light.position, &scene.bounds, point_face(shadows.size)),
            _ => None,
        };
        if let Some(frustum) = frustum {
            if fitted.len() == MAX_SHADOW_CASTERS {
                log::warn!(
                    "{}: more than {MAX_SHADOW_CASTERS} lights cast; {} casts no shadow",
                    scene.path.display(),
                    light.name
                );
                continue;
            }
            fitted.push(Caster {
                frustum,
                light: index,
            });
        }
    }
    fitted
}

/// The frame's target table. The forward pass's render targets clear (with MSAA, the
/// multisampled ones; their single-sample twins are resolve targets and need no clear).
/// Edge of a point light's cube faces for `--shadow-size` `size`: half of it (the 3 × 2 atlas
/// of faces then holds 1.5 × size² texels, against size² for a directional or spot map).
pub fn point_face(size: u32) -> u32 {
    (size / 2).max(1)
}
