//! The library's error type. Variants are what a caller cannot prevent; each names the thing that
//! failed (Vulkan call, path, feature) so that the CLI can print one line that says what to do.

use std::path::PathBuf;

use ash::vk;

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(
        "no Vulkan loader or driver ({0}): install one, e.g. `apt-get install libvulkan1 \
         mesa-vulkan-drivers` (or run `cargo xtask deps`)"
    )]
    NoLoader(String),

    #[error(
        "no Vulkan driver found ({0}): install one, e.g. `apt-get install mesa-vulkan-drivers` \
         for lavapipe (or run `cargo xtask deps`)"
    )]
    NoDriver(String),

    #[error("{call} failed: {result}")]
    Vulkan {
        call: &'static str,
        result: vk::Result,
    },

    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),

    #[error("the device lacks {0}, which avance needs")]
    MissingFeature(&'static str),

    #[error(
        "validation was requested but VK_LAYER_KHRONOS_validation is not installed: \
         `apt-get install vulkan-validationlayers`"
    )]
    NoValidationLayer,

    #[error("allocating {name}: {source}")]
    Allocation {
        name: String,
        source: gpu_allocator::AllocationError,
    },

    #[error("{}: {message}", path.display())]
    Scene { path: PathBuf, message: String },

    /// A file the user named that is not one avance reads: not a regular file, or over its
    /// kind's size limit ([`crate::input`]).
    #[error("{}: {message}", path.display())]
    Input { path: PathBuf, message: String },

    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("{}: {source}", path.display())]
    Image {
        path: PathBuf,
        source: image::ImageError,
    },

    #[error("{}: {source}", path.display())]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },

    /// The window system, its event loop or the compositor refused what a windowed command
    /// needs (no display, no surface, no presentation feedback).
    #[error("window: {0}")]
    Window(String),

    /// A measurement (a sweep, the latency lab, the report) could not produce what it measures:
    /// no frame reached the display, a reference came out empty.
    #[error("{0}")]
    Measurement(String),

    #[error("shader {name}: {message}")]
    Shader { name: &'static str, message: String },

    #[error("{0}")]
    InvalidArgument(String),
}

/// Turns an `ash` result into ours, naming the Vulkan call: `unsafe { device.create_x(..) }.call("vkCreateX")`.
pub(crate) trait VkResultExt<T> {
    fn call(self, name: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn call(self, name: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vulkan { call: name, result })
    }
}
