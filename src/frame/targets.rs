//! The frame's targets by name ([`FrameTargets`]): declared once, whether or not a pass uses
//! them; the frame graph allocates those some pass uses.

use ash::vk;

use crate::graph::{Clear, TargetDesc, TargetId, TargetTable};
use crate::passes::bloom::{self, BLOOM_FORMAT};
use crate::passes::classic;
use crate::passes::dof;
use crate::passes::exposure;
use crate::passes::forward::BACKGROUND_RADIANCE;
use crate::passes::forward::{
    ForwardTargets, Output, ANALYSIS_FORMAT, DEPTH_CLEAR, DEPTH_FORMAT, HDR_FORMAT, NORMALS_FORMAT,
    VELOCITY_FORMAT,
};
use crate::passes::fxaa;
use crate::passes::god_rays;
use crate::passes::motion_blur;
use crate::passes::outline;
use crate::passes::prepass::PrepassTargets;
use crate::passes::resolve::MsaaResolve;
use crate::passes::shadow;
use crate::passes::ssao;
use crate::passes::taa;

use super::casters::point_face;
use super::casters::Caster;
use super::config::{folds_bloom, folds_vignette, Config, DebugView};

/// The targets of the frame, by name. Declared whether or not a pass uses them; only used ones
/// are allocated.
#[derive(Clone, Debug)]
pub struct FrameTargets {
    pub hdr: TargetId,
    pub depth: TargetId,
    pub normals: TargetId,
    pub velocity: TargetId,
    pub display: TargetId,
    /// World position, normal + visibility, key light's contribution.
    pub analysis: [TargetId; 3],
    /// The multisampled attachments of the forward pass (with `--msaa`).
    pub hdr_msaa: TargetId,
    pub depth_msaa: TargetId,
    pub normals_msaa: TargetId,
    pub velocity_msaa: TargetId,
    /// Where the copy baseline writes.
    pub copy: TargetId,
    /// The classic baseline's map, colour and depth.
    pub classic: classic::Targets,
    pub shadow_maps: Vec<TargetId>,
    /// The auto exposure's buffers.
    pub exposure_histogram: TargetId,
    pub exposure: TargetId,
    pub bloom: bloom::Targets,
    pub vignette: TargetId,
    pub fisheye: TargetId,
    pub ssao: ssao::Targets,
    /// The tonemap's output when FXAA reads it.
    pub ldr: TargetId,
    pub taa: taa::Targets,
    pub outline: outline::Targets,
    pub motion_blur: motion_blur::Targets,
    pub dof: dof::Targets,
    pub god_rays: god_rays::Targets,
}

pub(super) fn declare_targets(config: &Config, casters: &[Caster]) -> (TargetTable, FrameTargets) {
    let mut table = TargetTable::default();
    let msaa = config.msaa.is_some();
    let samples = config.msaa.map_or(vk::SampleCountFlags::TYPE_1, |m| {
        vk::SampleCountFlags::from_raw(m.samples)
    });
    let background = Clear::Color(BACKGROUND_RADIANCE);
    let nothing = Clear::Color([0.0; 4]);
    let single = |name, format, clear: Clear| {
        let desc = TargetDesc::new(name, format);
        match msaa {
            true => desc,
            false => desc.clear(clear),
        }
    };
    let multi = |name, format, clear| TargetDesc::new(name, format).samples(samples).clear(clear);
    let bloom_targets = bloom::declare(&mut table, config.bloom);
    let ssao_targets = ssao::declare(&mut table, config.ssao);
    let taa_targets = taa::declare(&mut table);
    let outline_targets = outline::declare(&mut table);
    let motion_blur_targets = motion_blur::declare(&mut table, config.motion_blur);
    let dof_targets = dof::declare(&mut table, config.dof, config.height);
    let god_rays_targets = god_rays::declare(&mut table);
    let classic_targets = classic::declare(
        &mut table,
        config.shadows.map_or(1, |s| s.size),
        HDR_FORMAT,
        DEPTH_FORMAT,
        background,
        Clear::Depth(DEPTH_CLEAR),
    );
    let mut add = |desc| table.add(desc);
    let targets = FrameTargets {
        hdr: add(single("hdr", HDR_FORMAT, background)),
        depth: add(single("depth", DEPTH_FORMAT, Clear::Depth(DEPTH_CLEAR))),
        normals: add(single("normals", NORMALS_FORMAT, nothing)),
        velocity: add(single("velocity", VELOCITY_FORMAT, nothing)),
        display: add(TargetDesc::new("display", config.encoding.display_format())),
        // w = 0 marks "nothing drawn".
        analysis: ["world_position", "normal_visibility", "key_direct"]
            .map(|name| add(TargetDesc::new(name, ANALYSIS_FORMAT).clear(nothing))),
        hdr_msaa: add(multi("hdr_msaa", HDR_FORMAT, background)),
        depth_msaa: add(multi("depth_msaa", DEPTH_FORMAT, Clear::Depth(DEPTH_CLEAR))),
        normals_msaa: add(multi("normals_msaa", NORMALS_FORMAT, nothing)),
        velocity_msaa: add(multi("velocity_msaa", VELOCITY_FORMAT, nothing)),
        copy: add(TargetDesc::new("copy", HDR_FORMAT)),
        classic: classic_targets,
        shadow_maps: Vec::new(),
        exposure_histogram: add(exposure::histogram_target()),
        exposure: add(exposure::state_target()),
        bloom: bloom_targets,
        vignette: add(TargetDesc::new("vignette_out", BLOOM_FORMAT)),
        fisheye: add(TargetDesc::new("fisheye_out", BLOOM_FORMAT)),
        ssao: ssao_targets,
        ldr: add(fxaa::ldr_target()),
        taa: taa_targets,
        outline: outline_targets,
        motion_blur: motion_blur_targets,
        dof: dof_targets,
        god_rays: god_rays_targets,
    };
    let mut targets = targets;
    let size = config.shadows.map_or(0, |s| s.size);
    for (index, caster) in casters.iter().enumerate() {
        let cube = caster.frustum.cube.is_some();
        let target = shadow::map_target(index, size, cube.then(|| point_face(size)));
        targets.shadow_maps.push(table.add(target));
    }
    (table, targets)
}

impl FrameTargets {
    /// What the host reads after a frame under `config`: the display and the HDR image always,
    /// and what `--debug` or the analysis asks for.
    pub(super) fn exports(&self, config: &Config) -> Vec<TargetId> {
        let mut exports = vec![self.display, self.hdr];
        let post = self.post_output(config);
        if post != self.hdr {
            exports.push(post);
        }
        match config.debug {
            Some(DebugView::ShadowMap) => exports.extend(self.shadow_maps.first()),
            Some(DebugView::Depth) => exports.push(self.depth),
            Some(DebugView::Normals) => exports.push(self.normals),
            Some(DebugView::Velocity) => exports.push(self.velocity),
            Some(DebugView::Ao) => exports.extend(config.ssao.map(|c| self.ssao.output(&c))),
            Some(DebugView::ShadowMask) | None => {}
        }
        if config.analysis {
            exports.extend(self.analysis);
        }
        if config.baseline.copy {
            exports.push(self.copy);
        }
        // With a host-given `hdr` there is no scene pass, the classic ones included.
        if config.baseline.classic && !config.hdr_input {
            exports.push(self.classic.hdr);
        }
        exports
    }

    /// What the tonemap reads: the last post pass's output, or `hdr` without a post pass.
    pub fn post_output(&self, config: &Config) -> TargetId {
        let mut output = self.post_input(config);
        if config.bloom.is_some() && !folds_bloom(config) {
            output = self.bloom.output;
        }
        if config.vignette.is_some() && !folds_vignette(config) {
            output = self.vignette;
        }
        if config.fisheye.is_some() {
            output = self.fisheye;
        }
        output
    }

    /// The scene's image with its outlines: `outline_out`, or `hdr` without outlines.
    pub fn outlined(&self, config: &Config) -> TargetId {
        match config.outline {
            Some(_) => self.outline.output,
            None => self.hdr,
        }
    }

    /// TAA's output, or the outlined scene.
    pub fn antialiased(&self, config: &Config) -> TargetId {
        match config.taa {
            Some(_) => self.taa.output,
            None => self.outlined(config),
        }
    }

    /// The depth of field's output, or the antialiased image.
    pub fn focused(&self, config: &Config) -> TargetId {
        match config.dof {
            Some(_) => self.dof.output,
            None => self.antialiased(config),
        }
    }

    /// The motion-blurred image, or the focused one.
    pub fn blurred(&self, config: &Config) -> TargetId {
        match config.motion_blur {
            Some(_) => self.motion_blur.output,
            None => self.focused(config),
        }
    }

    /// What the post chain starts from: with the god rays added, or the blurred image.
    pub fn post_input(&self, config: &Config) -> TargetId {
        match config.god_rays {
            Some(_) => self.god_rays.output,
            None => self.blurred(config),
        }
    }

    /// The forward pass's outputs: each optional one only when `wanted` (a later pass or the host
    /// reads it); multisampled ones resolved into their single-sample twins.
    pub(super) fn forward(
        &self,
        config: &Config,
        wanted: &dyn Fn(TargetId) -> bool,
    ) -> ForwardTargets {
        let output = |single: TargetId, multi: TargetId| match config.msaa {
            None => Output::single(single),
            Some(_) => Output {
                render: multi,
                resolve: wanted(single).then_some(single),
            },
        };
        let hdr = match config.msaa {
            Some(m) if m.resolve == MsaaResolve::Weighted => Output::single(self.hdr_msaa),
            _ => output(self.hdr, self.hdr_msaa),
        };
        let samples = config.msaa.map_or(vk::SampleCountFlags::TYPE_1, |m| {
            vk::SampleCountFlags::from_raw(m.samples)
        });
        // After a prepass the depth is there to test against, resolved already, and the normals
        // are the prepass's.
        let prepassed = config.ssao.is_some();
        ForwardTargets {
            hdr,
            depth: match prepassed {
                true => Output::single(self.prepass(config).depth.render),
                false => output(self.depth, self.depth_msaa),
            },
            normals: (wanted(self.normals) && !prepassed)
                .then(|| output(self.normals, self.normals_msaa)),
            velocity: wanted(self.velocity).then(|| output(self.velocity, self.velocity_msaa)),
            analysis: config.analysis.then_some(self.analysis),
            samples,
            prepassed,
            ao: config.ssao.map(|c| (self.ssao.output(&c), c.half())),
        }
    }

    /// The depth prepass's outputs: depth and normals, resolved to single-sample for the SSAO
    /// passes under MSAA.
    pub(super) fn prepass(&self, config: &Config) -> PrepassTargets {
        let (depth, normals, samples) = match config.msaa {
            None => (
                Output::single(self.depth),
                Output::single(self.normals),
                vk::SampleCountFlags::TYPE_1,
            ),
            Some(m) => (
                Output {
                    render: self.depth_msaa,
                    resolve: Some(self.depth),
                },
                Output {
                    render: self.normals_msaa,
                    resolve: Some(self.normals),
                },
                vk::SampleCountFlags::from_raw(m.samples),
            ),
        };
        PrepassTargets {
            depth,
            normals,
            samples,
        }
    }
}
