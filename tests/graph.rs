//! The frame graph on the device, under synchronization validation: a history target keeps the
//! previous frame's contents and restarts on resize; a frame with every pass on, two frames in
//! flight and a moving camera records no validation message; the graph of a frame lists what
//! runs and allocates only what is used.

mod common;

use ash::vk;
use glam::{Mat4, Vec3};

use avance::frame::{Baselines, Config, DebugView, Renderer};
use avance::graph::{Graph, PassDecl, TargetDesc, TargetTable, Use};
use avance::passes::resolve::{self, MsaaResolve};
use avance::scene::gltf::load;
use avance::vk::commands::Commands;
use avance::vk::sync::Access;

/// `history` holds the frame number (cleared in by the "write" pass); the "keep" pass copies the
/// previous frame's image into `out`, which the host reads: it must hold the previous number.
#[test]
fn a_history_target_holds_the_previous_frame_and_restarts_on_resize() {
    let context = common::context();
    let device = &context.device;
    let mut table = TargetTable::default();
    let history = table.add(TargetDesc::new("history", vk::Format::R32_SFLOAT).history());
    let out = table.add(TargetDesc::new("out", vk::Format::R32_SFLOAT));
    let passes = vec![
        PassDecl {
            name: "write".into(),
            uses: vec![Use::write(history, Access::TransferWrite)],
        },
        PassDecl {
            name: "keep".into(),
            uses: vec![
                Use::read(history, Access::TransferRead).previous(),
                Use::write(out, Access::TransferWrite),
            ],
        },
    ];
    let extent = |w| vk::Extent2D {
        width: w,
        height: 4,
    };
    let mut graph = Graph::new(device, table, passes, vec![out], extent(8)).unwrap();
    let commands = Commands::new(device, "history_test").unwrap();
    let frame = |graph: &mut Graph, value: f32| -> Vec<f32> {
        commands.begin(device).unwrap();
        let cmd = commands.cmd;
        graph.begin_frame();
        graph.record_barriers(device, cmd, 0);
        let range = [graph.image(history).full_range()];
        let clear = vk::ClearColorValue {
            float32: [value; 4],
        };
        // SAFETY: the image is in TRANSFER_DST_OPTIMAL (the graph's barrier).
        unsafe {
            device.raw.cmd_clear_color_image(
                cmd,
                graph.image(history).raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &clear,
                &range,
            )
        };
        graph.record_barriers(device, cmd, 1);
        let (source, target) = (graph.previous(history), graph.image(out));
        let layers = vk::ImageSubresourceLayers::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .layer_count(1);
        let region = [vk::ImageCopy::default()
            .src_subresource(layers)
            .dst_subresource(layers)
            .extent(vk::Extent3D {
                width: target.extent.width,
                height: target.extent.height,
                depth: 1,
            })];
        // SAFETY: source in TRANSFER_SRC_OPTIMAL, target in TRANSFER_DST_OPTIMAL (the barriers).
        unsafe {
            device.raw.cmd_copy_image(
                cmd,
                source.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                target.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &region,
            )
        };
        commands.submit_and_wait(device).unwrap();
        graph
            .read(device, out)
            .unwrap()
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    };
    frame(&mut graph, 1.0);
    assert!(!graph.history_valid(), "the first frame has no previous");
    for value in [2.0, 3.0, 4.0] {
        let kept = frame(&mut graph, value);
        assert!(graph.history_valid());
        assert!(
            kept.iter().all(|&v| v == value - 1.0),
            "frame {value} read {kept:?}, not the previous frame's {}",
            value - 1.0
        );
    }
    device.wait_idle().unwrap();
    graph.resize(device, extent(16)).unwrap();
    assert_eq!(graph.image(history).extent, extent(16));
    frame(&mut graph, 5.0);
    assert!(!graph.history_valid(), "a resize restarts the history");
    let kept = frame(&mut graph, 6.0);
    assert_eq!(kept.len(), 16 * 4);
    assert!(
        graph.history_valid() && kept.iter().all(|&v| v == 5.0),
        "{kept:?}"
    );
    commands.destroy(device);
    graph.destroy(device);
    common::finish(context);
}

/// Every pass of the frame at once (shadow, gpu_load, multisampled forward with a resolved
/// velocity output, weighted resolve, copy baseline, the whole post chain with its persistent
/// exposure buffers, tonemap), two frames in flight, the camera and an object moving between
/// frames: six frames without one validation message.
#[test]
fn every_pass_on_with_two_frames_in_flight_under_synchronization_validation() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let config = Config {
        width: 160,
        height: 90,
        frames_in_flight: 2,
        msaa: Some(resolve::Config {
            samples: *avance::frame::supported_msaa(&context.device)
                .last()
                .unwrap(),
            resolve: MsaaResolve::Weighted,
        }),
        debug: Some(DebugView::Velocity),
        gpu_load_ms: Some(0.2),
        baseline: Baselines::COPY,
        exposure: Some(avance::passes::exposure::Config::default()),
        bloom: Some(avance::passes::bloom::Config {
            method: avance::passes::bloom::Method::Mip,
            levels: 2,
        }),
        vignette: Some(avance::passes::vignette::Mode::Natural),
        fisheye: Some(avance::passes::fisheye::Config {
            model: avance::passes::fisheye::Model::Equidistant,
            fov_degrees: 120.0,
        }),
        ..Config::default()
    };
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    let sphere = scene.draws.iter().position(|d| d.name == "sphere").unwrap();
    let mut stats = Vec::new();
    for frame in 0..6 {
        let step = Vec3::new(0.05, 0.0, 0.02) * frame as f32;
        renderer.view.view_from_world *= Mat4::from_translation(-step * 0.1);
        renderer.set_draw_transform(
            sphere,
            Mat4::from_translation(step) * scene.draws[sphere].world_from_object,
        );
        stats.extend(renderer.render(&context).unwrap());
    }
    stats.extend(renderer.finish(&context.device).unwrap());
    assert_eq!(stats.len(), 6);
    let names: Vec<&str> = stats[5].passes.iter().map(|p| p.name.as_str()).collect();
    let multisampled = config.msaa.unwrap().samples > 1;
    let post = [
        "exposure_histogram",
        "exposure",
        "bloom_down[0]",
        "bloom_down[1]",
        "bloom_up[0]",
        "bloom_composite",
        "vignette",
        "fisheye",
        "tonemap",
    ];
    let mut expected = vec!["shadow", "gpu_load", "forward"];
    if multisampled {
        expected.push("resolve");
    }
    expected.push("copy");
    expected.extend(post);
    assert_eq!(names, expected);
    let exposure = renderer.read_exposure(&context.device).unwrap().unwrap();
    assert!(exposure.ev.is_finite() && exposure.finite == 160 * 90);
    let velocity = renderer.read_velocity(&context.device).unwrap();
    assert!(
        velocity.iter().any(|v| v[0].abs() > 0.01),
        "the camera and the sphere moved: some pixel must have a velocity"
    );
    let report = renderer.graph_report();
    let targets: Vec<&str> = report.targets.iter().map(|t| t.name.as_str()).collect();
    for needed in [
        "hdr_msaa",
        "depth_msaa",
        "velocity_msaa",
        "velocity",
        "hdr",
        "copy",
    ] {
        assert!(
            targets.contains(&needed),
            "{needed} not allocated: {targets:?}"
        );
    }
    for unused in ["normals", "normals_msaa", "world_position"] {
        assert!(!targets.contains(&unused), "{unused} allocated but unused");
    }
    // Depth is only tested in the forward pass: its multisampled image is never resolved.
    assert!(!targets.contains(&"depth"), "{targets:?}");
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
}

/// The copy baseline is only a yardstick if it copies: its target equals `hdr` texel for texel,
/// with one sample and with MSAA (where `hdr` is the rendering's resolve target).
#[test]
fn the_copy_baseline_copies_the_hdr_target() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let samples = *avance::frame::supported_msaa(&context.device)
        .last()
        .unwrap();
    for msaa in [None, Some(samples).filter(|&s| s > 1)] {
        let config = Config {
            width: 96,
            height: 64,
            frames_in_flight: 1,
            baseline: Baselines::COPY,
            msaa: msaa.map(|samples| resolve::Config {
                samples,
                resolve: MsaaResolve::Average,
            }),
            ..Config::default()
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        renderer.render(&context).unwrap();
        let targets = renderer.targets().clone();
        let hdr = renderer.read(&context.device, targets.hdr).unwrap();
        let copy = renderer.read(&context.device, targets.copy).unwrap();
        renderer.destroy(&context.device).unwrap();
        assert!(hdr.iter().any(|&b| b != 0), "an empty frame proves nothing");
        assert!(hdr == copy, "msaa {msaa:?}: the copy differs from hdr");
    }
    common::finish(context);
}

/// A mip chain is one target whose levels move on their own: a pass renders (clears) each level
/// through its own view, the next level's pass transitions only that level, and validation with
/// synchronization validation sees nothing wrong, frame after frame.
#[test]
fn mip_levels_are_rendered_through_their_own_views_with_their_own_barriers() {
    let context = common::context();
    let device = &context.device;
    let mut table = TargetTable::default();
    // At half the frame's resolution, as a reduced-resolution effect's chain would be.
    let chain = table.add(
        TargetDesc::new("chain", vk::Format::R16G16B16A16_SFLOAT)
            .size(avance::graph::TargetSize::Divided(2))
            .mips(3)
            .clear(avance::graph::Clear::Color([0.5; 4])),
    );
    let passes = (0..3)
        .map(|level| PassDecl {
            name: format!("level[{level}]").into(),
            uses: vec![Use::write(chain, Access::ColorAttachmentWrite).mip(level)],
        })
        .collect();
    let frame = vk::Extent2D {
        width: 31,
        height: 16,
    };
    let mut graph = Graph::new(device, table, passes, vec![chain], frame).unwrap();
    // ÷ 2, rounded up.
    let extent = graph.image(chain).extent;
    assert_eq!((extent.width, extent.height), (16, 8));
    let views: Vec<vk::ImageView> = (0..3).map(|l| graph.image(chain).level_view(l)).collect();
    assert!(views[0] != views[1] && views[1] != views[2] && views[0] != graph.image(chain).view);
    let commands = Commands::new(device, "mip_test").unwrap();
    for _frame in 0..2 {
        commands.begin(device).unwrap();
        let cmd = commands.cmd;
        graph.begin_frame();
        for level in 0..3u32 {
            graph.record_barriers(device, cmd, level as usize);
            let target = [graph
                .attachment(level as usize, chain)
                .image_view(views[level as usize])];
            let area = vk::Extent2D {
                width: extent.width >> level,
                height: extent.height >> level,
            };
            let rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D {
                    offset: vk::Offset2D::default(),
                    extent: area,
                })
                .layer_count(1)
                .color_attachments(&target);
            // SAFETY: the level is in COLOR_ATTACHMENT_OPTIMAL (the graph's barrier); the
            // rendering only clears (its load op) and stores.
            unsafe {
                device.raw.cmd_begin_rendering(cmd, &rendering);
                device.raw.cmd_end_rendering(cmd);
            }
        }
        commands.submit_and_wait(device).unwrap();
        let level0 = graph.read(device, chain).unwrap();
        let first = half::f16::from_le_bytes([level0[0], level0[1]]).to_f32();
        assert_eq!(first, 0.5, "level 0 holds its clear value");
    }
    let report = graph.report();
    for (level, pass) in report.passes.iter().enumerate() {
        assert_eq!(pass.writes, [format!("chain mip {level}")]);
        assert_eq!(pass.barriers.len(), 1, "{}: {:?}", pass.name, pass.barriers);
    }
    commands.destroy(device);
    graph.destroy(device);
    common::finish(context);
}
