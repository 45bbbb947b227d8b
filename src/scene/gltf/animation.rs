//! Animations: the file's channels read into [`crate::scene::animation`]'s keyframes, with the
//! node hierarchy they play on. Every channel's target and accessors are checked first: the gltf
//! crate's readers assert on a wrong shape and would panic on an index out of range.

use glam::{Mat4, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::animation::util::ReadOutputs;

use crate::error::Result;
use crate::scene::animation::{Animation, Channel, Interpolation, Node, Property};

use super::Loader;

impl Loader<'_> {
    /// The file's animation channels with its node hierarchy, or None when it has no animation (or
    /// only channels this renderer does not play). Errors name the animation and the channel.
    pub(super) fn animation(
        &self,
        document: &gltf::Document,
        draw_nodes: Vec<usize>,
        camera_node: Option<usize>,
    ) -> Result<Option<Animation>> {
        let mut channels = Vec::new();
        for animation in document.animations() {
            let name = animation.name().map_or_else(
                || format!("animation {}", animation.index()),
                |n| format!("animation {n:?}"),
            );
            for channel in animation.channels() {
                let what = format!("{name} channel {}", channel.index());
                if let Some(channel) = self.channel(document, &animation, &channel, &what)? {
                    channels.push(channel);
                }
            }
        }
        if channels.is_empty() {
            return Ok(None);
        }
        let nodes = rest_nodes(document);
        let duration = channels
            .iter()
            .filter_map(|c| c.times.last().copied())
            .fold(0.0, f32::max);
        Ok(Some(Animation {
            nodes,
            draw_nodes,
            camera_node,
            channels,
            duration,
        }))
    }

    /// One channel (`what` names it), checked and read; None for one this renderer does not play
    /// (morph-target weights), skipped with a warning.
    fn channel(
        &self,
        document: &gltf::Document,
        animation: &gltf::Animation,
        channel: &gltf::animation::Channel,
        what: &str,
    ) -> Result<Option<Channel>> {
        let target = channel.target();
        // The gltf crate does not validate a channel's target node (its `node()` would
        // panic on a bad index): checked here.
        let node_index = document.as_json().animations[animation.index()].channels[channel.index()]
            .target
            .node
            .value();
        if node_index >= document.nodes().len() {
            return Err(self.error(format!(
                "{what} targets node {node_index}, but the file has {} nodes",
                document.nodes().len()
            )));
        }
        let node = target.node();
        let property = match target.property() {
            gltf::animation::Property::Translation => Property::Translation,
            gltf::animation::Property::Rotation => Property::Rotation,
            gltf::animation::Property::Scale => Property::Scale,
            gltf::animation::Property::MorphTargetWeights => {
                log::warn!(
                    "{}: {what} animates morph-target weights, which are not supported; skipped",
                    self.path.display()
                );
                return Ok(None);
            }
        };
        if matches!(node.transform(), gltf::scene::Transform::Matrix { .. }) {
            return Err(self.error(format!(
                "{what} animates node {}, which has a matrix (glTF 2.0 §3.11: an animated \
                 node has translation, rotation and scale only)",
                node.index()
            )));
        }
        let interpolation = match channel.sampler().interpolation() {
            gltf::animation::Interpolation::Linear => Interpolation::Linear,
            gltf::animation::Interpolation::Step => Interpolation::Step,
            gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
        };
        self.check_channel_accessors(channel, property, what)?;
        let Some((times, values)) = self.read_keyframes(channel, what)? else {
            return Ok(None);
        };
        let channel = Channel {
            node: node.index(),
            property,
            interpolation,
            times,
            values,
        };
        channel.check(what).map_err(|message| self.error(message))?;
        Ok(Some(channel))
    }

    /// The accessors' types, shapes and ranges, before any is read: key times are scalars of
    /// f32, values vec3 of f32 (translation, scale) or vec4 of f32 or normalized integers
    /// (rotation), and neither is empty.
    fn check_channel_accessors(
        &self,
        channel: &gltf::animation::Channel,
        property: Property,
        what: &str,
    ) -> Result<()> {
        let (input, output) = (channel.sampler().input(), channel.sampler().output());
        for (accessor, part) in [(&input, "key times"), (&output, "values")] {
            if accessor.count() == 0 {
                return Err(self.error(format!("{what}: its {part} accessor is empty")));
            }
        }
        self.check_accessor(
            &input,
            &format!("{what} key times"),
            &[DataType::F32],
            Dimensions::Scalar,
        )?;
        let (types, dimensions): (&[DataType], Dimensions) = match property {
            Property::Rotation => (
                &[
                    DataType::F32,
                    DataType::I8,
                    DataType::U8,
                    DataType::I16,
                    DataType::U16,
                ],
                Dimensions::Vec4,
            ),
            _ => (&[DataType::F32], Dimensions::Vec3),
        };
        self.check_accessor(&output, &format!("{what} values"), types, dimensions)
    }

    /// The channel's key times and values (a translation or scale as a Vec4 with w = 0); None
    /// for morph-target weights.
    fn read_keyframes(
        &self,
        channel: &gltf::animation::Channel,
        what: &str,
    ) -> Result<Option<(Vec<f32>, Vec<Vec4>)>> {
        let buffers = self.buffers;
        let reader = channel.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let times: Vec<f32> = reader
            .read_inputs()
            .ok_or_else(|| self.error(format!("{what}: its key times cannot be read")))?
            .collect();
        let values: Vec<Vec4> = match reader
            .read_outputs()
            .ok_or_else(|| self.error(format!("{what}: its values cannot be read")))?
        {
            ReadOutputs::Translations(v) | ReadOutputs::Scales(v) => {
                v.map(|t| Vec3::from(t).extend(0.0)).collect()
            }
            ReadOutputs::Rotations(r) => r.into_f32().map(Vec4::from).collect(),
            ReadOutputs::MorphTargetWeights(_) => return Ok(None),
        };
        Ok(Some((times, values)))
    }
}

/// Every node of the file in its rest pose (translation, rotation, scale and matrix), with its
/// parent.
fn rest_nodes(document: &gltf::Document) -> Vec<Node> {
    let mut nodes: Vec<Node> = document
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            Node {
                parent: None,
                translation: Vec3::from(t),
                rotation: glam::Quat::from_array(r),
                scale: Vec3::from(s),
                matrix: Mat4::from_cols_array_2d(&n.transform().matrix()),
            }
        })
        .collect();
    for n in document.nodes() {
        for child in n.children() {
            nodes[child.index()].parent = Some(n.index());
        }
    }
    nodes
}
