//! The scene in a window: `avance view` (the viewer), `avance bench --window` and the window the
//! latency lab ([`crate::latency`]) measures in.
//!
//! - [`window`]: the window and what draws into it (context, surface, swapchain, renderer), one
//!   frame at a time, with the latency lab's per-frame timestamps ([`Probe`]).
//! - [`presentation`]: Wayland's wp_presentation feedback on the window's surface.
//! - [`app`]: the viewer's event loop: the overlay, the camera, the script, the screenshots;
//!   [`input`] turns keys and the mouse into the script's actions.
//! - [`overlay`]: the egui panel, a section per effect.
//! - [`settings`]: the frame's flags as edited live, parsed by the command line's parser.
//! - [`script`]: timed actions replayed without a person.
//! - [`bench`]: the windowed benchmark's loop.

pub mod app;
pub mod bench;
mod input;
pub mod overlay;
pub mod presentation;
pub mod script;
pub mod settings;
pub mod window;

use std::path::Path;

use crate::error::{Error, Result};

pub use app::{run, ViewOptions, ViewReport};
pub use window::{follow, FrameRecord, Probe, WindowOptions};

/// Creates the folder `path` goes in, if it names one.
pub(crate) fn create_parent(path: &Path) -> Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| Error::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    Ok(())
}
