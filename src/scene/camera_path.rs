//! A camera path: keys of (time, eye, target), linearly interpolated, for `render --frames N`
//! through a scene (the tunnel walk of `assets/tunnel-path.json`). The format:
//!
//! ```json
//! {"format": "avance camera path 1", "yfov_degrees": 60.0,
//!  "keys": [{"time": 0.0, "eye": [0, 1.6, -1], "target": [0, 1.6, -11]}, ...]}
//! ```
//!
//! Times in seconds, strictly increasing; before the first key the camera is at the first, after
//! the last at the last. `yfov_degrees` is optional (the scene's camera's field otherwise).

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::scene::Camera;

/// The `format` string of the one version there is.
pub const FORMAT: &str = "avance camera path 1";

#[derive(Clone, Debug, serde::Deserialize)]
pub struct Key {
    pub time: f32,
    pub eye: [f32; 3],
    pub target: [f32; 3],
}

#[derive(Clone, Debug, serde::Deserialize)]
pub struct CameraPath {
    pub format: String,
    pub yfov_degrees: Option<f32>,
    pub keys: Vec<Key>,
}

impl CameraPath {
    /// Reads and checks a path file; errors name the file and what is wrong.
    pub fn load(path: &Path) -> Result<CameraPath> {
        let fail = |message: String| Error::Scene {
            path: PathBuf::from(path),
            message,
        };
        let text = crate::input::read_text(path, "camera path")?;
        let parsed: CameraPath = serde_json::from_str(&text).map_err(|e| {
            fail(format!(
                "not a camera path ({e}); see docs/effects/exposure.md (camera paths) for the format"
            ))
        })?;
        if parsed.format != FORMAT {
            return Err(fail(format!(
                "format is {:?}, expected {FORMAT:?}",
                parsed.format
            )));
        }
        if parsed.keys.is_empty() {
            return Err(fail("no keys".into()));
        }
        for (i, pair) in parsed.keys.windows(2).enumerate() {
            if pair[1].time.is_nan() || pair[1].time <= pair[0].time {
                return Err(fail(format!(
                    "key {} (time {}) does not come after key {i} (time {}): times must increase",
                    i + 1,
                    pair[1].time,
                    pair[0].time
                )));
            }
        }
        let finite = |v: &[f32]| v.iter().all(|c| c.is_finite());
        for (i, key) in parsed.keys.iter().enumerate() {
            if !finite(&[key.time]) || !finite(&key.eye) || !finite(&key.target) {
                return Err(fail(format!("key {i} has a non-finite number")));
            }
            let forward = Vec3::from(key.target) - Vec3::from(key.eye);
            if forward.length() <= 0.0 {
                return Err(fail(format!("key {i}: eye and target coincide")));
            }
            // The camera's up is +Y: a view straight up or down has no defined roll.
            if forward.normalize().cross(Vec3::Y).length() < 1e-4 {
                return Err(fail(format!(
                    "key {i}: the camera looks straight up or down (its up is +Y)"
                )));
            }
        }
        if let Some(yfov) = parsed.yfov_degrees {
            if !(yfov > 0.0 && yfov < 180.0) {
                return Err(fail(format!("yfov_degrees {yfov} is outside (0, 180)")));
            }
        }
        Ok(parsed)
    }

    /// (eye, target) at `time` seconds.
    pub fn at(&self, time: f32) -> (Vec3, Vec3) {
        let keys = &self.keys;
        let last = keys.len() - 1;
        let i = keys.iter().rposition(|k| k.time <= time).unwrap_or(0);
        if i == last || time <= keys[0].time {
            let k = &keys[if time <= keys[0].time { 0 } else { last }];
            return (k.eye.into(), k.target.into());
        }
        let (a, b) = (&keys[i], &keys[i + 1]);
        let t = (time - a.time) / (b.time - a.time);
        let lerp = |p: [f32; 3], q: [f32; 3]| Vec3::from(p).lerp(Vec3::from(q), t);
        (lerp(a.eye, b.eye), lerp(a.target, b.target))
    }

    /// The camera at `time` (y up), with the path's field or `yfov` (radians).
    pub fn camera(&self, time: f32, yfov: f32) -> Camera {
        let (eye, target) = self.at(time);
        Camera {
            name: "camera path".into(),
            world_from_view: Mat4::look_at_rh(eye, target, Vec3::Y).inverse(),
            yfov: self.yfov_degrees.map_or(yfov, f32::to_radians),
            aspect_ratio: None,
            ymag: None,
        }
    }
}
