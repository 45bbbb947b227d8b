//! The pass list: every pass of the frame in GPU order, each present only when its effect is
//! on, and the graph built over them.

use std::cell::RefCell;
use std::rc::Rc;

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::GpuScene;
use crate::graph::{Graph, TargetId, TargetTable};
use crate::passes::bloom;
use crate::passes::busy::BusyPass;
use crate::passes::classic::{ClassicDesc, ClassicPass, ClassicShadowPass};
use crate::passes::copy::CopyPass;
use crate::passes::dof;
use crate::passes::exposure::{ExposurePass, HistogramPass};
use crate::passes::fisheye;
use crate::passes::forward::{ForwardDesc, ForwardPass, DEPTH_FORMAT, HDR_FORMAT};
use crate::passes::fxaa;
use crate::passes::god_rays;
use crate::passes::motion_blur;
use crate::passes::outline::{self, HullPass};
use crate::passes::overlay::{Overlay, OverlayPass};
use crate::passes::prepass::PrepassPass;
use crate::passes::resolve::{MsaaResolve, ResolvePass};
use crate::passes::shadow::{self, ShadowPass};
use crate::passes::ssao;
use crate::passes::taa::{self, TaaPass};
use crate::passes::tonemap::{DisplayEncoding, TonemapPass};
use crate::passes::upload::UploadPass;
use crate::passes::vignette;
use crate::passes::Pass;
use crate::scene::Scene;
use crate::slot::Slots;
use crate::vk::{Context, Device};

use super::casters::Caster;
use super::config::{folds_bloom, folds_vignette, Config, DebugView};
use super::targets::{declare_targets, FrameTargets};

/// What the passes of a frame are made from.
pub(super) struct Parts<'a> {
    pub(super) context: &'a Context,
    pub(super) scene: &'a Scene,
    pub(super) gpu: &'a GpuScene,
    pub(super) config: &'a Config,
    pub(super) casters: &'a [Caster],
    pub(super) targets: &'a FrameTargets,
    pub(super) table: &'a TargetTable,
    pub(super) frame_layout: vk::DescriptorSetLayout,
}

/// A built frame: its targets, its passes in GPU order, the graph over them.
pub(super) type BuiltFrame = (FrameTargets, Vec<Box<dyn Pass>>, Graph);

/// The frame's targets, its passes in GPU order and the graph over them, the passes bound to the
/// graph's images and the slots' timers sized for them. On an error, what it made is destroyed.
pub(super) fn build_frame(
    context: &Context,
    scene: &Scene,
    gpu: &GpuScene,
    config: &Config,
    casters: &[Caster],
    slots: &mut Slots,
    overlay: Option<&Rc<RefCell<Overlay>>>,
) -> Result<BuiltFrame> {
    let device = &context.device;
    let (table, targets) = declare_targets(config, casters);
    let parts = Parts {
        context,
        scene,
        gpu,
        config,
        casters,
        targets: &targets,
        table: &table,
        frame_layout: slots.set_layout,
    };
    let mut passes: Vec<Box<dyn Pass>> = Vec::new();
    let graph = build_passes(&parts, &mut passes)
        .and_then(|()| {
            // The overlay last: over the finished display image, before the present blit.
            if let Some(overlay) = overlay.filter(|_| config.overlay) {
                passes.push(Box::new(OverlayPass::new(overlay.clone(), targets.display)));
            }
            let declarations = passes
                .iter()
                .map(|p| crate::graph::PassDecl {
                    name: p.name().into(),
                    uses: p.uses(),
                })
                .collect();
            let extent = vk::Extent2D {
                width: config.width,
                height: config.height,
            };
            Graph::new(
                device,
                table.clone(),
                declarations,
                targets.exports(config),
                extent,
            )
        })
        .and_then(
            |graph| match slots.create_timers(device, passes.len() as u32) {
                Ok(()) => Ok(graph),
                Err(e) => {
                    graph.destroy(device);
                    Err(e)
                }
            },
        );
    match graph {
        Ok(graph) => {
            for pass in &mut passes {
                pass.bind(device, &graph);
            }
            Ok((targets, passes, graph))
        }
        Err(e) => {
            destroy_all(device, passes);
            Err(e)
        }
    }
}

pub(super) fn destroy_all(device: &Device, passes: Vec<Box<dyn Pass>>) {
    for pass in passes {
        pass.destroy(device);
    }
}

/// Creates the passes in GPU order into `passes` (the table of contents). The passes after the
/// forward pass are made first, so that the forward pass writes exactly the outputs they read.
pub(super) fn build_passes(parts: &Parts, passes: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (context, config, targets) = (parts.context, parts.config, parts.targets);
    let device = &context.device;
    if config.hdr_input {
        let extent = vk::Extent2D {
            width: config.width,
            height: config.height,
        };
        let upload = UploadPass::new(device, config.frames_in_flight, targets.hdr, extent)?;
        passes.push(Box::new(upload));
        return passes_after_forward(parts, passes);
    }
    shadow_passes(parts, passes)?;
    // 2. synthetic load (latency lab only)
    if let Some(ms) = config.gpu_load_ms {
        passes.push(Box::new(BusyPass::new(context, f64::from(ms))?));
    }
    ssao_passes(parts, passes)?;
    // 4–6, made before the forward pass that feeds them
    let mut after = Vec::new();
    if let Err(e) = passes_after_forward(parts, &mut after) {
        destroy_all(device, after);
        return Err(e);
    }
    // 3. forward, writing what the later passes and the host read
    match forward_pass(parts, &after) {
        Ok(forward) => passes.push(Box::new(forward)),
        Err(e) => {
            destroy_all(device, after);
            return Err(e);
        }
    }
    passes.extend(after);
    Ok(())
}

/// 1. The shadow maps, one pass per casting light.
fn shadow_passes(parts: &Parts, passes: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (context, config, targets) = (parts.context, parts.config, parts.targets);
    let device = &context.device;
    for (index, &map) in targets.shadow_maps.iter().enumerate() {
        // A point light's six faces keep both faces of every draw: its cube faces' winding is
        // not the one-face maps' (src/scene/shadow.rs CUBE_FACES).
        let cull = config
            .shadows
            .is_some_and(|s| s.cull == shadow::ShadowCull::Closed)
            && parts.casters[index].frustum.cube.is_none();
        let pass = ShadowPass::new(
            device,
            &context.pipeline_cache,
            parts.frame_layout,
            index,
            map,
            cull,
            parts.scene,
            parts.gpu,
        );
        passes.push(Box::new(pass?));
    }
    Ok(())
}

/// 3. The depth prepass and SSAO with its blur, before the forward pass that reads the AO.
fn ssao_passes(parts: &Parts, passes: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (context, config, targets) = (parts.context, parts.config, parts.targets);
    let device = &context.device;
    if let Some(ssao_config) = config.ssao {
        let table = parts.table;
        let prepass = parts.targets.prepass(config);
        let pass = PrepassPass::new(
            device,
            &context.pipeline_cache,
            parts.scene,
            parts.gpu,
            parts.frame_layout,
            prepass,
            table.desc(prepass.depth.render).format,
            table.desc(prepass.normals.render).format,
        );
        passes.push(Box::new(pass?));
        let chain = ssao::passes(
            device,
            &context.pipeline_cache,
            parts.frame_layout,
            table,
            ssao_config,
            targets.ssao,
            targets.depth,
            targets.normals,
        )?;
        passes.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
    }
    Ok(())
}

/// The passes after the forward pass: 4. resolve (weighted MSAA) and the classic baseline,
/// 5. copy (the baseline), 6–9. the post chain, 10. tonemap.
pub(super) fn passes_after_forward(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    if parts.config.baseline.classic && !parts.config.hdr_input {
        classic_passes(parts, after)?;
    }
    resolve_pass(parts, after)?;
    outline_passes(parts, after)?;
    taa_pass(parts, after)?;
    dof_passes(parts, after)?;
    motion_blur_passes(parts, after)?;
    god_rays_passes(parts, after)?;
    copy_pass(parts, after)?;
    exposure_passes(parts, after)?;
    let source = bloom_vignette_fisheye_passes(parts, after)?;
    tonemap_fxaa_passes(parts, after, source)
}

/// Appends a pass chain (several passes of one effect) to `after`.
fn extend<P: Pass + 'static>(after: &mut Vec<Box<dyn Pass>>, chain: Vec<P>) {
    after.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
}

/// 4. The weighted MSAA resolve (`--msaa-resolve weighted`).
fn resolve_pass(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout) = (parts.config, parts.targets, parts.frame_layout);
    if let Some(msaa) = config.msaa.filter(|m| m.resolve == MsaaResolve::Weighted) {
        let (source, hdr) = (targets.hdr_msaa, targets.hdr);
        let pass = ResolvePass::new(device, cache, layout, msaa.samples, HDR_FORMAT, source, hdr);
        after.push(Box::new(pass?));
    }
    Ok(())
}

/// 4. The outlines: the inverted hull's mask, then the post passes (glow, Sobel, composite).
fn outline_passes(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (targets, layout) = (parts.targets, parts.frame_layout);
    let Some(o) = parts.config.outline else {
        return Ok(());
    };
    if o.hull {
        // The hull's pixels join the velocity where a later pass reads it (the forward pass
        // writes the velocity then too).
        let config = parts.config;
        let reads_velocity = config.taa.is_some()
            || config.motion_blur.is_some()
            || config.debug == Some(DebugView::Velocity);
        let hull = outline::HullTargets {
            mask: targets.outline.mask,
            depth: targets.depth,
            velocity: reads_velocity.then_some(targets.velocity),
        };
        let pass = HullPass::new(device, cache, layout, parts.scene, o, hull);
        after.push(Box::new(pass?));
    }
    let sources = outline::Sources {
        hdr: targets.hdr,
        depth: targets.depth,
        normals: targets.normals,
    };
    let chain = outline::post_passes(
        device,
        cache,
        layout,
        parts.table,
        o,
        targets.outline,
        (sources, parts.config.kernels),
    )?;
    extend(after, chain);
    Ok(())
}

/// 4. TAA: the (outlined) frame blended into its reprojected history.
fn taa_pass(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout) = (parts.config, parts.targets, parts.frame_layout);
    if let Some(taa_config) = config.taa {
        let inputs = taa::Inputs {
            hdr: targets.outlined(config),
            velocity: targets.velocity,
            depth: targets.depth,
        };
        let kernel = (taa_config, config.kernels.taa);
        let pass = TaaPass::new(device, cache, layout, kernel, inputs, targets.taa);
        after.push(Box::new(pass?));
    }
    Ok(())
}

/// 4. Depth of field: circle of confusion, near-field tiles, the disc gather.
fn dof_passes(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout) = (parts.config, parts.targets, parts.frame_layout);
    if let Some(d) = config.dof {
        let (colour, depth) = (targets.antialiased(config), targets.depth);
        let chain = dof::passes(
            device,
            cache,
            layout,
            parts.table,
            (d, config.height, config.kernels.dof_composite),
            targets.dof,
            colour,
            depth,
        )?;
        extend(after, chain);
    }
    Ok(())
}

/// 4. Motion blur: the velocity's tile and neighbourhood maxima, the reconstruction.
fn motion_blur_passes(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout) = (parts.config, parts.targets, parts.frame_layout);
    if let Some(m) = config.motion_blur {
        let sources = motion_blur::Sources {
            colour: targets.focused(config),
            velocity: targets.velocity,
            depth: targets.depth,
        };
        let chain = motion_blur::passes(
            device,
            cache,
            layout,
            parts.table,
            m,
            targets.motion_blur,
            sources,
        )?;
        extend(after, chain);
    }
    Ok(())
}

/// 4. God rays: the march through the key light's shadow map (and its upsample), or the radial
/// blur's occlusion, blur towards the sun and composite.
fn god_rays_passes(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout) = (parts.config, parts.targets, parts.frame_layout);
    if let Some(g) = config.god_rays {
        // The key light's map: the first caster's, when it is the key light's (orthographic).
        let key_casts = parts
            .casters
            .first()
            .is_some_and(|c| c.light == 0 && c.frustum.cube.is_none() && !c.frustum.perspective);
        let sources = god_rays::Sources {
            colour: targets.blurred(config),
            depth: targets.depth,
            shadow_map: targets.shadow_maps.first().copied().filter(|_| key_casts),
        };
        let chain = god_rays::passes(
            device,
            cache,
            layout,
            parts.table,
            (g, config.kernels.god_rays_upsample),
            targets.god_rays,
            parts.scene,
            sources,
        )?;
        extend(after, chain);
    }
    Ok(())
}

/// 5. The copy baseline: `hdr` into a same-size image.
fn copy_pass(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout) = (parts.config, parts.targets, parts.frame_layout);
    if config.baseline.copy {
        let pass = CopyPass::new(device, cache, layout, HDR_FORMAT, targets.hdr, targets.copy);
        after.push(Box::new(pass?));
    }
    Ok(())
}

/// 6. Auto exposure: the log-luminance histogram, then the metered and adapted EV.
fn exposure_passes(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets) = (parts.config, parts.targets);
    if let Some(exposure) = config.exposure {
        let (histogram, state) = (targets.exposure_histogram, targets.exposure);
        let source = targets.post_input(config);
        let pass = HistogramPass::new(device, cache, exposure, source, histogram);
        after.push(Box::new(pass?));
        after.push(Box::new(ExposurePass::new(
            device, cache, exposure, histogram, state,
        )?));
    }
    Ok(())
}

/// 7–9. Bloom, vignetting and the fisheye, each reading the last one's output (the bloom's
/// composite and the vignetting fold into the tonemap when nothing else reads them); returns
/// the tonemap's source.
fn bloom_vignette_fisheye_passes(
    parts: &Parts,
    after: &mut Vec<Box<dyn Pass>>,
) -> Result<TargetId> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout, table) =
        (parts.config, parts.targets, parts.frame_layout, parts.table);
    let mut source = targets.post_input(config);
    if let Some(b) = config.bloom {
        let (bloom_targets, composite) = (targets.bloom, !folds_bloom(config));
        let chain = bloom::passes(
            device,
            cache,
            layout,
            table,
            b,
            bloom_targets,
            source,
            composite,
        )?;
        extend(after, chain);
        if composite {
            source = targets.bloom.output;
        }
    }
    if let Some(mode) = config.vignette.filter(|_| !folds_vignette(config)) {
        let pass = vignette::pass(device, cache, layout, table, mode, source, targets.vignette);
        after.push(Box::new(pass?));
        source = targets.vignette;
    }
    if let Some(f) = config.fisheye {
        let pass = fisheye::pass(device, cache, layout, table, f, source, targets.fisheye);
        after.push(Box::new(pass?));
        source = targets.fisheye;
    }
    Ok(source)
}

/// 10–11. The tonemap of `source` (with the folded bloom and vignetting), then FXAA.
fn tonemap_fxaa_passes(
    parts: &Parts,
    after: &mut Vec<Box<dyn Pass>>,
    source: TargetId,
) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout, table) =
        (parts.config, parts.targets, parts.frame_layout, parts.table);
    let fold = folds_bloom(config);
    // With FXAA the tonemap writes sRGB-encoded `ldr`, and FXAA the display in its encoding.
    let (encoding, tonemapped) = match config.fxaa {
        Some(_) => (DisplayEncoding::Shader, targets.ldr),
        None => (config.encoding, targets.display),
    };
    let tonemap = TonemapPass::new(
        device,
        layout,
        encoding,
        source,
        tonemapped,
        config.exposure.map(|_| targets.exposure),
        config
            .bloom
            .filter(|_| fold)
            .map(|b| (b.method, bloom::result(b, targets.bloom))),
    );
    let tonemap = tonemap?.with_vignette(config.vignette.filter(|_| folds_vignette(config)));
    let tonemap = match config.fxaa {
        Some(_) => tonemap.with_luma_alpha(),
        None => tonemap,
    };
    after.push(Box::new(tonemap));
    if let Some(f) = config.fxaa {
        let (ldr, display) = (targets.ldr, targets.display);
        let pass = fxaa::pass(
            device,
            cache,
            layout,
            table,
            f,
            config.encoding,
            ldr,
            display,
        );
        after.push(Box::new(pass?));
    }
    Ok(())
}

/// The classic baseline: its shadow pass where the key light casts, then its shading pass.
pub(super) fn classic_passes(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets) = (parts.config, parts.targets);
    let caster = parts
        .casters
        .iter()
        .position(|c| c.light == 0 && c.frustum.cube.is_none());
    if let Some(index) = caster {
        let map = targets.classic.shadow_map;
        let pass = ClassicShadowPass::new(device, cache, index, map, parts.scene)?;
        after.push(Box::new(pass));
    }
    let desc = ClassicDesc {
        frames_in_flight: config.frames_in_flight,
        targets: targets.classic,
        caster,
        shadow_size: config.shadows.map_or(1, |s| s.size),
        hdr_format: HDR_FORMAT,
        depth_format: DEPTH_FORMAT,
    };
    let pass = ClassicPass::new(device, parts.scene, parts.gpu, parts.frame_layout, &desc)?;
    after.push(Box::new(pass));
    Ok(())
}

/// 3. The forward pass, with the outputs that `after` (the passes it feeds) or the host read.
pub(super) fn forward_pass(parts: &Parts, after: &[Box<dyn Pass>]) -> Result<ForwardPass> {
    let (config, targets) = (parts.config, parts.targets);
    let exports = targets.exports(config);
    let reads: Vec<TargetId> = after
        .iter()
        .flat_map(|p| p.uses())
        .filter(|u| u.reads())
        .map(|u| u.target)
        .collect();
    let wanted = |t: TargetId| exports.contains(&t) || reads.contains(&t);
    let formats = |t: TargetId| parts.table.desc(t).format;
    ForwardPass::new(
        &parts.context.device,
        parts.scene,
        parts.gpu,
        parts.frame_layout,
        &ForwardDesc {
            frames_in_flight: config.frames_in_flight,
            targets: targets.forward(config, &wanted),
            shadow_maps: targets
                .shadow_maps
                .iter()
                .zip(parts.casters)
                .map(|(&map, c)| {
                    let point = c.frustum.cube.is_some();
                    (map, c.light, c.frustum.perspective, point)
                })
                .collect(),
            shadow_size: config.shadows.map_or(1, |s| s.size),
            shadow_mask: config.debug == Some(DebugView::ShadowMask),
            formats: &formats,
        },
    )
}
