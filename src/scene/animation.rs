//! glTF animation: node translation, rotation and scale channels, sampled by time with LINEAR,
//! STEP or CUBICSPLINE interpolation (glTF 2.0 §3.11 and Appendix C), and the node hierarchy
//! re-evaluated into each draw's `world_from_object` and the camera's `world_from_view`.
//!
//! - **Timeline.** Every animation of the file plays at once on one timeline that loops over the
//!   longest one's duration (`time mod duration`); before a channel's first key it holds the
//!   first value, after its last the last.
//! - **Rotation.** LINEAR is a spherical interpolation along the shorter arc; CUBICSPLINE's
//!   Hermite result is normalised (the spec's "must be normalized").
//! - **Errors.** A channel whose value count is not its key count (× 3 for CUBICSPLINE, in- and
//!   out-tangents), key times that are not finite and strictly increasing, values that are not
//!   finite, or a target node that carries a matrix (glTF forbids animating one) is an error
//!   naming the animation and channel. Morph-target weights are not supported: their channels
//!   are skipped with a warning.
//! - **Bounds.** The scene's bounds (camera fit, shadow frusta) include every draw's box at 65
//!   times over the loop and at every key time, so a moving object stays in its shadow map.

use glam::{Mat4, Quat, Vec3, Vec4};

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Property {
    Translation,
    Rotation,
    Scale,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    Linear,
    Step,
    CubicSpline,
}

/// One channel: key times and values (xyz for translation and scale, xyzw for rotations); for
/// CUBICSPLINE three values per key: in-tangent, value, out-tangent.
#[derive(Clone, Debug)]
pub struct Channel {
    pub node: usize,
    pub property: Property,
    pub interpolation: Interpolation,
    pub times: Vec<f32>,
    pub values: Vec<Vec4>,
}

impl Channel {
    /// Checks the channel's shape; `what` names it in errors.
    pub fn check(&self, what: &str) -> Result<(), String> {
        let per_key = match self.interpolation {
            Interpolation::CubicSpline => 3,
            _ => 1,
        };
        if self.times.is_empty() {
            return Err(format!("{what} has no keys"));
        }
        if self.values.len() != per_key * self.times.len() {
            return Err(format!(
                "{what} has {} key times but {} values (expected {}{})",
                self.times.len(),
                self.values.len(),
                per_key * self.times.len(),
                if per_key == 3 {
                    ": CUBICSPLINE keeps in-tangent, value, out-tangent"
                } else {
                    ""
                }
            ));
        }
        for (i, t) in self.times.iter().enumerate() {
            if !t.is_finite() {
                return Err(format!("{what}: key time {i} is not finite"));
            }
        }
        for (i, pair) in self.times.windows(2).enumerate() {
            if pair[1] <= pair[0] {
                return Err(format!(
                    "{what}: key times must increase, but key {} ({}) is not after key {i} ({})",
                    i + 1,
                    pair[1],
                    pair[0]
                ));
            }
        }
        if self.values.iter().any(|v| !v.is_finite()) {
            return Err(format!("{what} has a non-finite value"));
        }
        // Rotation values (not CUBICSPLINE's tangents) must be quaternions with a direction.
        if self.property == Property::Rotation {
            let zero = (0..self.times.len()).find(|&k| {
                let v = match self.interpolation {
                    Interpolation::CubicSpline => self.values[3 * k + 1],
                    _ => self.values[k],
                };
                v.length_squared() < 1e-12
            });
            if let Some(k) = zero {
                return Err(format!("{what}: key {k}'s rotation is a zero quaternion"));
            }
        }
        Ok(())
    }

    /// The channel's value at `time` (a quaternion as xyzw for rotations).
    pub fn sample(&self, time: f32) -> Vec4 {
        let times = &self.times;
        let cubic = self.interpolation == Interpolation::CubicSpline;
        let value = |k: usize| match cubic {
            true => self.values[3 * k + 1],
            false => self.values[k],
        };
        let last = times.len() - 1;
        // (NaN takes this branch too: no interval search on it.)
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(time > times[0]) {
            return value(0);
        }
        if time >= times[last] {
            return value(last);
        }
        // The key interval [k, k + 1] holding `time`.
        let k = times.partition_point(|&t| t <= time) - 1;
        let (t0, t1) = (times[k], times[k + 1]);
        let dt = t1 - t0;
        let s = (time - t0) / dt;
        let rotation = self.property == Property::Rotation;
        match self.interpolation {
            Interpolation::Step => value(k),
            Interpolation::Linear if rotation => {
                let a = Quat::from_vec4(value(k)).normalize();
                let b = Quat::from_vec4(value(k + 1)).normalize();
                Vec4::from(a.slerp(b, s))
            }
            Interpolation::Linear => value(k).lerp(value(k + 1), s),
            Interpolation::CubicSpline => {
                // Hermite: p0, m0 = dt · out-tangent of k, p1, m1 = dt · in-tangent of k + 1.
                let p0 = self.values[3 * k + 1];
                let m0 = self.values[3 * k + 2] * dt;
                let p1 = self.values[3 * (k + 1) + 1];
                let m1 = self.values[3 * (k + 1)] * dt;
                let (s2, s3) = (s * s, s * s * s);
                let v = p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
                    + m0 * (s3 - 2.0 * s2 + s)
                    + p1 * (-2.0 * s3 + 3.0 * s2)
                    + m1 * (s3 - s2);
                match rotation {
                    true => Vec4::from(Quat::from_vec4(v).normalize()),
                    false => v,
                }
            }
        }
    }
}

/// A node at rest: its parent, its local TRS, and its local matrix as the file gives it (a node
/// with no channel keeps that matrix exactly: a sheared or degenerate one is not decomposed).
#[derive(Clone, Copy, Debug)]
pub struct Node {
    pub parent: Option<usize>,
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
    pub matrix: Mat4,
}

/// Everything animation needs of a file: its nodes, which node each draw and the camera hang
/// from, and the channels.
#[derive(Clone, Debug, Default)]
pub struct Animation {
    pub nodes: Vec<Node>,
    /// Per draw (in the scene's order), its node.
    pub draw_nodes: Vec<usize>,
    pub camera_node: Option<usize>,
    pub channels: Vec<Channel>,
    /// The loop's length, seconds: the latest key time.
    pub duration: f32,
}

/// A pose: each draw's world transform and the camera's.
#[derive(Clone, Debug)]
pub struct Pose {
    pub draws: Vec<Mat4>,
    pub camera: Option<Mat4>,
}

impl Animation {
    /// Each node's world transform at `time`.
    pub fn node_worlds(&self, time: f32) -> Vec<Mat4> {
        // A non-finite time (an overflowing --time arithmetic) is the start.
        let time = if time.is_finite() { time } else { 0.0 };
        let t = match self.duration > 0.0 {
            true => time.rem_euclid(self.duration),
            false => 0.0,
        };
        // The last key of a loop shows at t = duration exactly, not the first (a still at the
        // end is the end).
        let t = if time > 0.0 && t == 0.0 {
            self.duration
        } else {
            t
        };
        let mut local: Vec<Node> = self.nodes.clone();
        let mut animated = vec![false; local.len()];
        for channel in &self.channels {
            animated[channel.node] = true;
            let v = channel.sample(t);
            let node = &mut local[channel.node];
            match channel.property {
                Property::Translation => node.translation = v.truncate(),
                Property::Rotation => node.rotation = Quat::from_vec4(v).normalize(),
                Property::Scale => node.scale = v.truncate(),
            }
        }
        let mut world: Vec<Option<Mat4>> = vec![None; local.len()];
        fn resolve(
            i: usize,
            local: &[Node],
            animated: &[bool],
            world: &mut [Option<Mat4>],
            depth: usize,
        ) -> Mat4 {
            if let Some(m) = world[i] {
                return m;
            }
            let n = &local[i];
            let own = match animated[i] {
                true => Mat4::from_scale_rotation_translation(n.scale, n.rotation, n.translation),
                false => n.matrix,
            };
            let m = match n.parent {
                // The loader refused cycles and hierarchies deeper than its limit.
                Some(p) if depth < 1024 => resolve(p, local, animated, world, depth + 1) * own,
                _ => own,
            };
            world[i] = Some(m);
            m
        }
        (0..local.len())
            .map(|i| resolve(i, &local, &animated, &mut world, 0))
            .collect()
    }

    pub fn pose(&self, time: f32) -> Pose {
        let worlds = self.node_worlds(time);
        Pose {
            draws: self.draw_nodes.iter().map(|&n| worlds[n]).collect(),
            camera: self.camera_node.map(|n| worlds[n]),
        }
    }

    /// The times the bounds are taken at: 65 over the loop and every key time.
    pub fn bound_times(&self) -> Vec<f32> {
        let mut times: Vec<f32> = (0..=64).map(|i| self.duration * i as f32 / 64.0).collect();
        for c in &self.channels {
            times.extend_from_slice(&c.times);
        }
        times
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(
        property: Property,
        interpolation: Interpolation,
        times: &[f32],
        values: &[Vec4],
    ) -> Channel {
        Channel {
            node: 0,
            property,
            interpolation,
            times: times.to_vec(),
            values: values.to_vec(),
        }
    }

    #[test]
    fn linear_step_and_the_ends() {
        let v = [Vec4::ZERO, Vec4::new(2.0, 4.0, 6.0, 0.0)];
        let linear = channel(
            Property::Translation,
            Interpolation::Linear,
            &[1.0, 3.0],
            &v,
        );
        assert_eq!(linear.sample(2.0), Vec4::new(1.0, 2.0, 3.0, 0.0));
        assert_eq!(
            linear.sample(0.0),
            v[0],
            "before the first key: the first value"
        );
        assert_eq!(linear.sample(9.0), v[1], "after the last: the last");
        let step = channel(Property::Translation, Interpolation::Step, &[1.0, 3.0], &v);
        assert_eq!(step.sample(2.999), v[0]);
        assert_eq!(step.sample(3.0), v[1]);
    }

    /// A quarter turn about y, sampled halfway: an eighth of a turn, unit length (slerp, not a
    /// normalised lerp, which gives the same direction here but a different speed elsewhere).
    #[test]
    fn linear_rotation_is_a_slerp() {
        let a = Vec4::from(Quat::IDENTITY);
        let b = Vec4::from(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2));
        let c = channel(
            Property::Rotation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &[a, b],
        );
        let q = Quat::from_vec4(c.sample(0.25));
        let expected = Quat::from_rotation_y(std::f32::consts::FRAC_PI_8);
        assert!(q.angle_between(expected) < 1e-5, "{q:?}");
    }

    /// CUBICSPLINE with zero tangents is smoothstep between the values; with the tangents of a
    /// straight line (slope 2 per second over a 0.5 s key interval) it is that line exactly.
    #[test]
    fn cubic_spline_is_hermite_with_tangents_scaled_by_the_interval() {
        let (z, one) = (Vec4::ZERO, Vec4::ONE);
        let flat = channel(
            Property::Scale,
            Interpolation::CubicSpline,
            &[0.0, 1.0],
            &[z, z, z, z, one, z],
        );
        let s: f32 = 0.3;
        let smooth = 3.0 * s * s - 2.0 * s * s * s;
        assert!((flat.sample(0.3).x - smooth).abs() < 1e-6);
        let slope = Vec4::splat(2.0);
        // The unused tangents (key 0's in, key 1's out) are junk: reading them would show.
        let junk = Vec4::splat(-37.0);
        let line = channel(
            Property::Translation,
            Interpolation::CubicSpline,
            &[0.0, 0.5],
            &[junk, z, slope, slope, one, junk],
        );
        for t in [0.1, 0.25, 0.4] {
            assert!(
                (line.sample(t).x - 2.0 * t).abs() < 1e-6,
                "{t}: {}",
                line.sample(t).x
            );
        }
    }

    #[test]
    fn a_non_finite_time_is_the_start() {
        let v = [Vec4::ZERO, Vec4::ONE];
        let c = channel(
            Property::Translation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &v,
        );
        assert_eq!(
            c.sample(f32::NAN),
            v[0],
            "NaN fails both end tests: no underflow"
        );
        let animation = Animation {
            nodes: vec![Node {
                parent: None,
                translation: Vec3::ZERO,
                rotation: Quat::IDENTITY,
                scale: Vec3::ONE,
                matrix: Mat4::IDENTITY,
            }],
            draw_nodes: vec![0],
            camera_node: None,
            channels: vec![c],
            duration: 1.0,
        };
        for t in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(animation.pose(t).draws[0].is_finite());
        }
    }

    #[test]
    fn malformed_channels_are_errors() {
        let v = [Vec4::ZERO, Vec4::ONE];
        let short = channel(
            Property::Translation,
            Interpolation::CubicSpline,
            &[0.0, 1.0],
            &v,
        );
        assert!(short.check("c").unwrap_err().contains("CUBICSPLINE"));
        let back = channel(
            Property::Translation,
            Interpolation::Linear,
            &[1.0, 1.0],
            &v,
        );
        assert!(back.check("c").unwrap_err().contains("increase"));
        let nan = channel(
            Property::Translation,
            Interpolation::Linear,
            &[0.0, f32::NAN],
            &v,
        );
        assert!(nan.check("c").is_err());
        let ok = channel(
            Property::Translation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &v,
        );
        assert!(ok.check("c").is_ok());
    }

    /// A child follows its animated parent: parent moved by (1, 0, 0) at t = 1, child at (0, 2, 0)
    /// locally → world (1, 2, 0); the timeline loops.
    #[test]
    fn the_hierarchy_composes_and_the_timeline_loops() {
        let rest = |parent| Node {
            parent,
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
            matrix: Mat4::IDENTITY,
        };
        let mut child = rest(Some(0));
        child.translation = Vec3::new(0.0, 2.0, 0.0);
        child.matrix = Mat4::from_translation(child.translation);
        let animation = Animation {
            nodes: vec![rest(None), child],
            draw_nodes: vec![1],
            camera_node: None,
            channels: vec![channel(
                Property::Translation,
                Interpolation::Linear,
                &[0.0, 2.0],
                &[Vec4::ZERO, Vec4::new(2.0, 0.0, 0.0, 0.0)],
            )],
            duration: 2.0,
        };
        let at = |t: f32| animation.pose(t).draws[0].transform_point3(Vec3::ZERO);
        assert!((at(1.0) - Vec3::new(1.0, 2.0, 0.0)).length() < 1e-6);
        assert!((at(3.0) - at(1.0)).length() < 1e-6, "loops every 2 s");
        assert!(
            (at(2.0) - Vec3::new(2.0, 2.0, 0.0)).length() < 1e-6,
            "the end is the end"
        );
    }
}
