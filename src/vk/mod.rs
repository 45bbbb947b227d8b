//! Vulkan, one concept per file. [`Context`] owns the instance, the device and the pipeline cache
//! and tears them down in reverse order.

pub mod buffer;
pub mod commands;
pub mod descriptor;
pub mod device;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod readback;
pub mod shader;
pub mod swapchain;
pub mod sync;
pub mod timing;

use crate::error::Result;

pub use device::{Device, DeviceSelector};
pub use instance::{Instance, ValidationReport};

#[derive(Clone)]
pub struct ContextDesc {
    /// Instance extensions a window system needs (empty: headless).
    pub instance_extensions: Vec<&'static std::ffi::CStr>,
    /// Enable VK_KHR_swapchain.
    pub swapchain: bool,
    /// Khronos validation with synchronization validation.
    pub validation: bool,
    pub device: DeviceSelector,
    /// Keep the pipeline cache on disk between runs.
    pub pipeline_cache: bool,
}

impl ContextDesc {
    /// Validation from `AVANCE_VALIDATION=1` (or forced on by the caller).
    pub fn from_env(force_validation: bool) -> ContextDesc {
        ContextDesc {
            instance_extensions: Vec::new(),
            swapchain: false,
            validation: force_validation
                || std::env::var("AVANCE_VALIDATION").is_ok_and(|v| v == "1"),
            device: DeviceSelector::Best,
            pipeline_cache: true,
        }
    }
}

pub struct Context {
    pub instance: Instance,
    pub device: Device,
    pub pipeline_cache: pipeline::PipelineCache,
}

impl Context {
    pub fn new(desc: &ContextDesc) -> Result<Context> {
        let instance = Instance::new(&instance::InstanceDesc {
            validation: desc.validation,
            extensions: &desc.instance_extensions,
        })?;
        let device = match Device::new(&instance, &desc.device, desc.swapchain) {
            Ok(device) => device,
            Err(e) => {
                instance.destroy();
                return Err(e);
            }
        };
        let pipeline_cache = pipeline::PipelineCache::new(&device, desc.pipeline_cache)?;
        Ok(Context {
            instance,
            device,
            pipeline_cache,
        })
    }

    pub fn validation_report(&self) -> ValidationReport {
        self.instance.validation_report()
    }

    /// Waits for the GPU, saves the pipeline cache and destroys everything, children first.
    /// Returns the validation counts taken after the device is gone, so that messages about
    /// leaked objects are counted too.
    pub fn destroy(self) -> ValidationReport {
        if let Err(e) = self.device.wait_idle() {
            log::warn!("{e}");
        }
        self.pipeline_cache.save(&self.device);
        self.pipeline_cache.destroy(&self.device);
        self.device.destroy();
        let report = self.instance.validation_report();
        self.instance.destroy();
        report
    }
}
