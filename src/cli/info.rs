//! `avance info`: the physical devices (and why one is unusable), then for the chosen one: API
//! and driver versions, sample counts (and so the `--msaa` values), timestamps, storage-image
//! formats and the optional features.

use avance::report::DeviceReport;
use avance::vk::{Context, ContextDesc};

pub fn info(desc: &ContextDesc) -> anyhow::Result<()> {
    print_instance(desc)?;
    super::with_context(desc, print_device)
}

/// The loader's version, whether validation is installed, and every physical device.
fn print_instance(desc: &ContextDesc) -> anyhow::Result<()> {
    let instance = avance::vk::Instance::new(&avance::vk::instance::InstanceDesc {
        validation: desc.validation,
        extensions: &[],
    })?;
    let devices = avance::vk::device::list_devices(&instance);
    // SAFETY: plain query on a loaded entry.
    let version = unsafe { instance.entry.try_enumerate_instance_version() }
        .ok()
        .flatten()
        .unwrap_or(ash::vk::API_VERSION_1_0);
    // SAFETY: as above.
    let layers =
        unsafe { instance.entry.enumerate_instance_layer_properties() }.unwrap_or_default();
    let has_validation = layers.iter().any(|l| {
        l.layer_name_as_c_str()
            .is_ok_and(|n| n == c"VK_LAYER_KHRONOS_validation")
    });
    instance.destroy();
    println!(
        "instance: Vulkan {}.{}.{} loader; VK_LAYER_KHRONOS_validation {}",
        ash::vk::api_version_major(version),
        ash::vk::api_version_minor(version),
        ash::vk::api_version_patch(version),
        if has_validation {
            "available"
        } else {
            "not installed (apt-get install vulkan-validationlayers)"
        }
    );
    println!("physical devices:");
    for line in devices? {
        println!("  {line}");
    }
    Ok(())
}

/// The chosen device: driver, sample counts, timestamps, limits, storage formats, features.
fn print_device(context: &Context) -> anyhow::Result<()> {
    let device = &context.device;
    let limits = &device.properties.limits;
    let report = DeviceReport::new(context);
    println!(
        "chosen: {} ({}), Vulkan {}, driver {} {}",
        report.name, report.device_type, report.api_version, report.driver, report.driver_info
    );
    println!(
        "framebuffer colour sample counts: {:?}",
        limits.framebuffer_color_sample_counts
    );
    println!(
        "framebuffer depth sample counts: {:?}",
        limits.framebuffer_depth_sample_counts
    );
    let msaa: Vec<String> = avance::frame::supported_msaa(device)
        .iter()
        .map(u32::to_string)
        .collect();
    println!("--msaa: {}", msaa.join(", "));
    println!(
        "timestamps: valid bits {}, period {} ns, compute and graphics: {}",
        device.timestamp_valid_bits,
        limits.timestamp_period,
        limits.timestamp_compute_and_graphics != 0
    );
    println!(
        "max image dimension 2D: {}, max push constants: {} bytes",
        limits.max_image_dimension2_d, limits.max_push_constants_size
    );
    for (name, format) in [
        ("R8G8B8A8_UNORM", ash::vk::Format::R8G8B8A8_UNORM),
        ("R16G16B16A16_SFLOAT", ash::vk::Format::R16G16B16A16_SFLOAT),
        ("R32G32B32A32_SFLOAT", ash::vk::Format::R32G32B32A32_SFLOAT),
        ("R8G8B8A8_SRGB", ash::vk::Format::R8G8B8A8_SRGB),
    ] {
        // SAFETY: plain query on the chosen physical device.
        let props = unsafe {
            device
                .instance
                .get_physical_device_format_properties(device.physical, format)
        };
        let storage = props
            .optimal_tiling_features
            .contains(ash::vk::FormatFeatureFlags::STORAGE_IMAGE);
        println!(
            "storage image {name}: {}",
            if storage { "yes" } else { "no" }
        );
    }
    println!(
        "optional features: {}",
        serde_json::to_string(&device.features)?
    );
    Ok(())
}
