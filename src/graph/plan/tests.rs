//! The plan held to the RAW / WAR / WAW, read→same-read and per-mip rules, and the declarations
//! that cannot work.

use super::*;

fn party(access: Access, who: &str, frame: u64) -> Party {
    Party {
        access,
        who: who.into(),
        frame,
    }
}

fn shape(mips: u32) -> TargetShape {
    TargetShape {
        name: format!("t{mips}"),
        mips,
        history: false,
        clears: true,
        persistent: false,
    }
}

fn pass(name: &str, uses: Vec<Use>) -> PassDecl {
    PassDecl {
        name: name.into(),
        uses,
    }
}

/// forward writes colour, tonemap samples it: one RAW barrier with the producer's scope.
#[test]
fn read_after_write_waits_for_the_writer() {
    let mut s = SubresourceState::default();
    let first = transition(
        &mut s,
        party(Access::ColorAttachmentWrite, "forward", 1),
        Contents::Discard,
    )
    .unwrap();
    assert_eq!(first.hazard, Hazard::FirstUse);
    assert_eq!(first.old_layout, vk::ImageLayout::UNDEFINED);
    let b = transition(
        &mut s,
        party(Access::FragmentSampledRead, "tonemap", 1),
        Contents::Keep,
    )
    .unwrap();
    assert_eq!(b.hazard, Hazard::Raw);
    assert_eq!(
        b.src,
        (
            vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE
        )
    );
    assert_eq!(b.old_layout, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
    assert_eq!(b.new_layout, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    assert_eq!(
        b.reason("hdr"),
        "forward ColorAttachmentWrite → tonemap FragmentSampledRead on hdr (RAW)"
    );
}

/// The next frame's write after two different readers waits for both (WAR, no access mask).
#[test]
fn write_after_reads_waits_for_every_reader() {
    let mut s = SubresourceState::default();
    transition(
        &mut s,
        party(Access::DepthAttachmentReadWrite, "shadow", 1),
        Contents::Discard,
    );
    transition(
        &mut s,
        party(Access::FragmentSampledRead, "forward", 1),
        Contents::Keep,
    );
    transition(
        &mut s,
        party(Access::ComputeSampledRead, "ssao", 1),
        Contents::Keep,
    );
    let b = transition(
        &mut s,
        party(Access::DepthAttachmentReadWrite, "shadow", 2),
        Contents::Discard,
    )
    .unwrap();
    assert_eq!(b.hazard, Hazard::War);
    assert_eq!(
        b.src,
        (
            vk::PipelineStageFlags2::FRAGMENT_SHADER | vk::PipelineStageFlags2::COMPUTE_SHADER,
            vk::AccessFlags2::NONE
        )
    );
    assert_eq!(b.old_layout, vk::ImageLayout::UNDEFINED, "discarded");
    assert!(b
        .reason("shadow_map")
        .starts_with("previous frame's forward FragmentSampledRead + previous frame's ssao"));
}

#[test]
fn write_after_write_carries_the_write_access() {
    let mut s = SubresourceState::default();
    transition(
        &mut s,
        party(Access::ComputeStorageWrite, "a", 1),
        Contents::Discard,
    );
    let b = transition(
        &mut s,
        party(Access::ColorAttachmentWrite, "b", 1),
        Contents::Keep,
    )
    .unwrap();
    assert_eq!(b.hazard, Hazard::Waw);
    assert_eq!(
        b.src,
        (
            vk::PipelineStageFlags2::COMPUTE_SHADER,
            vk::AccessFlags2::SHADER_STORAGE_WRITE
        )
    );
    assert_eq!(
        b.old_layout,
        vk::ImageLayout::GENERAL,
        "kept contents keep the layout"
    );
}

#[test]
fn read_then_same_read_needs_no_barrier() {
    let mut s = SubresourceState::default();
    transition(
        &mut s,
        party(Access::ColorAttachmentWrite, "forward", 1),
        Contents::Discard,
    );
    assert!(transition(
        &mut s,
        party(Access::ComputeSampledRead, "bloom", 1),
        Contents::Keep
    )
    .is_some());
    assert_eq!(
        transition(
            &mut s,
            party(Access::ComputeSampledRead, "dof", 1),
            Contents::Keep
        ),
        None,
        "read → same read is skipped"
    );
    // A different read stage still needs the writer's results made visible to it, and must
    // come after the layout transition that bloom's barrier made.
    let other = transition(
        &mut s,
        party(Access::FragmentSampledRead, "tonemap", 1),
        Contents::Keep,
    )
    .unwrap();
    assert_eq!(other.hazard, Hazard::Raw);
    assert_eq!(
        other.src,
        (
            vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT
                | vk::PipelineStageFlags2::COMPUTE_SHADER,
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE
        )
    );
    // The skipped read needs no entry: a later writer waits for its stage through bloom's.
    assert_eq!(s.readers.len(), 2);
}

/// A read that changes the layout waits for the readers of the old layout too.
#[test]
fn layout_change_between_reads_waits_for_the_readers() {
    let mut s = SubresourceState::default();
    transition(
        &mut s,
        party(Access::ColorAttachmentWrite, "tonemap", 1),
        Contents::Discard,
    );
    transition(
        &mut s,
        party(Access::FragmentSampledRead, "overlay", 1),
        Contents::Keep,
    );
    let b = transition(
        &mut s,
        party(Access::TransferRead, "readback", 1),
        Contents::Keep,
    )
    .unwrap();
    assert_eq!(b.hazard, Hazard::Layout);
    assert!(b.src.0.contains(vk::PipelineStageFlags2::FRAGMENT_SHADER));
    assert!(b
        .src
        .0
        .contains(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT));
    assert_eq!(b.after.len(), 2);
}

/// A downsample chain: each level written from the one above, with its own state.
#[test]
fn mip_levels_keep_their_own_states() {
    let mut levels = vec![SubresourceState::default(); 3];
    transition(
        &mut levels[0],
        party(Access::ComputeStorageWrite, "bloom_down[0]", 1),
        Contents::Discard,
    );
    let read0 = transition(
        &mut levels[0],
        party(Access::ComputeSampledRead, "bloom_down[1]", 1),
        Contents::Keep,
    )
    .unwrap();
    let write1 = transition(
        &mut levels[1],
        party(Access::ComputeStorageWrite, "bloom_down[1]", 1),
        Contents::Discard,
    )
    .unwrap();
    assert_eq!(read0.hazard, Hazard::Raw);
    assert_eq!(write1.hazard, Hazard::FirstUse, "level 1 was untouched");
    assert_eq!(levels[2], SubresourceState::default());
    assert_eq!(levels[0].layout, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    assert_eq!(levels[1].layout, vk::ImageLayout::GENERAL);
}

#[test]
fn store_only_what_a_later_use_reads() {
    let (hdr, depth, display) = (TargetId(0), TargetId(1), TargetId(2));
    let forward = pass(
        "forward",
        vec![
            Use::write(hdr, Access::ColorAttachmentWrite),
            Use::write(depth, Access::DepthAttachmentReadWrite),
        ],
    );
    let tonemap = pass(
        "tonemap",
        vec![
            Use::read(hdr, Access::FragmentSampledRead),
            Use::write(display, Access::ColorAttachmentWrite),
        ],
    );
    let targets = vec![shape(1); 3];
    let p = plan(&targets, &[forward.clone(), tonemap.clone()], &[display]).unwrap();
    let ops = |pass: usize, u: usize| p.ops[pass][u].unwrap();
    assert_eq!(
        ops(0, 0).store,
        vk::AttachmentStoreOp::STORE,
        "hdr: tonemap reads it"
    );
    assert_eq!(
        ops(0, 1).store,
        vk::AttachmentStoreOp::DONT_CARE,
        "depth: nobody reads it"
    );
    assert_eq!(ops(0, 0).load, vk::AttachmentLoadOp::CLEAR);
    assert_eq!(
        ops(1, 1).store,
        vk::AttachmentStoreOp::STORE,
        "display is exported"
    );
    assert_eq!(p.ops[1][0], None, "a sampled read has no attachment ops");
    assert!(
        p.usage[0].contains(vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED)
    );
    assert_eq!(p.usage[1], vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT);
    assert!(p.usage[2].contains(vk::ImageUsageFlags::TRANSFER_SRC));

    // Once a pass samples depth, the forward pass stores it and depth becomes sampleable.
    let ssao = pass("ssao", vec![Use::read(depth, Access::ComputeSampledRead)]);
    let p = plan(&targets, &[forward, ssao, tonemap], &[display]).unwrap();
    assert_eq!(p.ops[0][1].unwrap().store, vk::AttachmentStoreOp::STORE);
    assert!(p.usage[1].contains(vk::ImageUsageFlags::SAMPLED));
}

/// A target that no enabled pass uses gets no usage: the graph allocates nothing for it.
#[test]
fn a_disabled_effect_allocates_nothing() {
    let (hdr, normals, velocity) = (TargetId(0), TargetId(1), TargetId(2));
    let forward = pass(
        "forward",
        vec![Use::write(hdr, Access::ColorAttachmentWrite)],
    );
    let p = plan(&vec![shape(1); 3], &[forward], &[hdr]).unwrap();
    assert!(!p.usage[hdr.0].is_empty());
    assert!(p.usage[normals.0].is_empty());
    assert!(p.usage[velocity.0].is_empty());
}

#[test]
fn history_targets_are_stored_for_the_next_frame() {
    let history = TargetId(0);
    let targets = [TargetShape {
        name: "history".into(),
        mips: 1,
        history: true,
        clears: false,
        persistent: false,
    }];
    let taa = pass(
        "taa",
        vec![
            Use::read(history, Access::FragmentSampledRead).previous(),
            Use::write(history, Access::ColorAttachmentWrite),
        ],
    );
    let p = plan(&targets, &[taa], &[]).unwrap();
    assert_eq!(p.ops[0][1].unwrap().store, vk::AttachmentStoreOp::STORE);
    assert_eq!(p.ops[0][1].unwrap().load, vk::AttachmentLoadOp::DONT_CARE);
}

#[test]
fn declarations_that_cannot_work_are_errors() {
    let t = TargetId(0);
    let read_first = pass("bloom", vec![Use::read(t, Access::ComputeSampledRead)]);
    let e = plan(&[shape(1)], &[read_first], &[]).unwrap_err();
    assert!(e.contains("before any pass writes it"), "{e}");
    let previous = pass(
        "taa",
        vec![Use::read(t, Access::FragmentSampledRead).previous()],
    );
    assert!(plan(&[shape(1)], &[previous], &[])
        .unwrap_err()
        .contains("not a history target"));
    let beyond = pass("x", vec![Use::write(t, Access::ComputeStorageWrite).mip(3)]);
    assert!(plan(&[shape(2)], &[beyond], &[])
        .unwrap_err()
        .contains("no mip 3"));
    // Writing mip 0 does not make mip 1 readable.
    let chain = pass(
        "down",
        vec![
            Use::write(t, Access::ComputeStorageWrite).mip(0),
            Use::read(t, Access::ComputeSampledRead).mip(1),
        ],
    );
    assert!(plan(&[shape(2)], &[chain], &[]).is_err());
}
