//! Physical device choice and the logical device: one queue family that does graphics, compute
//! and transfer, Vulkan 1.3 with dynamic rendering and synchronization2, the memory allocator,
//! and debug names.

use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::sync::Mutex;

use ash::vk;

use crate::error::{Error, Result, VkResultExt};
use crate::vk::instance::Instance;

/// Which physical device to use (`--device INDEX|NAME`).
#[derive(Clone, Debug, Default)]
pub enum DeviceSelector {
    /// The best by type: discrete > integrated > virtual > CPU.
    #[default]
    Best,
    Index(usize),
    /// A case-insensitive substring of the device name.
    Name(String),
}

impl std::str::FromStr for DeviceSelector {
    type Err = std::convert::Infallible;
    fn from_str(text: &str) -> std::result::Result<Self, Self::Err> {
        Ok(match text.parse::<usize>() {
            Ok(index) => DeviceSelector::Index(index),
            Err(_) => DeviceSelector::Name(text.to_string()),
        })
    }
}

/// Optional capabilities: queried, used only when present, and reported by `avance info`.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct OptionalFeatures {
    pub sampler_anisotropy: bool,
    /// Per-attachment blend states (a blended surface composites its radiance and velocity and
    /// leaves its other outputs untouched); without it every attachment blends alike.
    pub independent_blend: bool,
    pub timestamps: bool,
    pub calibrated_timestamps: bool,
    pub swapchain: bool,
    pub present_id: bool,
    pub present_wait: bool,
    pub shader_float16: bool,
    /// VK_KHR_present_id and VK_KHR_present_wait enabled (a swapchain device that offers both):
    /// the swapchain can wait for a present to be shown.
    pub present_feedback: bool,
}

pub struct Device {
    pub raw: ash::Device,
    /// The instance's function table, for physical-device queries.
    pub instance: ash::Instance,
    pub physical: vk::PhysicalDevice,
    pub properties: vk::PhysicalDeviceProperties,
    pub driver_name: String,
    pub driver_info: String,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub features: OptionalFeatures,
    /// Valid bits of the queue's timestamps (0: no timestamps).
    pub timestamp_valid_bits: u32,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    /// VK_EXT_calibrated_timestamps with the CLOCK_MONOTONIC time domain, when offered.
    pub calibrated: Option<ash::ext::calibrated_timestamps::Device>,
    /// gpu-allocator for all memory. ManuallyDrop: it must be dropped before vkDestroyDevice.
    allocator: ManuallyDrop<Mutex<gpu_allocator::vulkan::Allocator>>,
}

/// Everything needed to judge one physical device.
struct Candidate {
    physical: vk::PhysicalDevice,
    properties: vk::PhysicalDeviceProperties,
    name: String,
    queue_family: Option<u32>,
    missing: Option<&'static str>,
}

fn type_rank(kind: vk::PhysicalDeviceType) -> u32 {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => 4,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 3,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 1,
        _ => 0,
    }
}

fn describe(instance: &Instance, physical: vk::PhysicalDevice) -> Candidate {
    // SAFETY: queries on a physical device enumerated from this instance.
    let properties = unsafe { instance.raw.get_physical_device_properties(physical) };
    let name = properties
        .device_name_as_c_str()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // SAFETY: as above.
    let families = unsafe {
        instance
            .raw
            .get_physical_device_queue_family_properties(physical)
    };
    let wanted = vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE;
    let queue_family = families
        .iter()
        .position(|f| f.queue_flags.contains(wanted))
        .map(|i| i as u32);
    let mut v13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut features = vk::PhysicalDeviceFeatures2::default().push_next(&mut v13);
    // SAFETY: as above; the chain points to locals.
    unsafe {
        instance
            .raw
            .get_physical_device_features2(physical, &mut features)
    };
    let base = features.features;
    let missing = if properties.api_version < vk::API_VERSION_1_3 {
        Some("Vulkan 1.3")
    } else if queue_family.is_none() {
        Some("a graphics + compute queue")
    } else if v13.dynamic_rendering == vk::FALSE {
        Some("dynamicRendering")
    } else if v13.synchronization2 == vk::FALSE {
        Some("synchronization2")
    } else if v13.maintenance4 == vk::FALSE {
        Some("maintenance4 (SPIR-V 1.6 LocalSizeId)")
    } else if base.shader_storage_image_write_without_format == vk::FALSE {
        Some("shaderStorageImageWriteWithoutFormat")
    } else {
        None
    };
    Candidate {
        physical,
        properties,
        name,
        queue_family,
        missing,
    }
}

fn choose(instance: &Instance, selector: &DeviceSelector) -> Result<Candidate> {
    // SAFETY: plain query on a live instance.
    let physicals =
        unsafe { instance.raw.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    let mut candidates: Vec<Candidate> = physicals.iter().map(|&p| describe(instance, p)).collect();
    let found = || {
        let list: Vec<String> = candidates_summary(&candidates);
        if list.is_empty() {
            "the loader found no physical device (is a driver such as mesa-vulkan-drivers installed?)"
                .to_string()
        } else {
            format!("found {}", list.join("; "))
        }
    };
    let index = match selector {
        DeviceSelector::Best => candidates
            .iter()
            .enumerate()
            .filter(|(_, c)| c.missing.is_none())
            .max_by_key(|(i, c)| (type_rank(c.properties.device_type), std::cmp::Reverse(*i)))
            .map(|(i, _)| i),
        DeviceSelector::Index(i) => (*i < candidates.len()).then_some(*i),
        DeviceSelector::Name(name) => {
            let name = name.to_lowercase();
            candidates
                .iter()
                .position(|c| c.name.to_lowercase().contains(&name))
        }
    };
    let Some(index) = index else {
        return Err(Error::NoDevice(found()));
    };
    if let Some(missing) = candidates[index].missing {
        return Err(Error::NoDevice(format!(
            "device {index} ({}) lacks {missing}; {}",
            candidates[index].name,
            found()
        )));
    }
    Ok(candidates.swap_remove(index))
}

fn candidates_summary(candidates: &[Candidate]) -> Vec<String> {
    candidates
        .iter()
        .enumerate()
        .map(|(i, c)| match c.missing {
            None => format!("{i}: {} ({:?})", c.name, c.properties.device_type),
            Some(m) => format!(
                "{i}: {} ({:?}, lacks {m})",
                c.name, c.properties.device_type
            ),
        })
        .collect()
}

/// Lists every physical device with whether avance can use it (for `avance info`).
pub fn list_devices(instance: &Instance) -> Result<Vec<String>> {
    // SAFETY: plain query on a live instance.
    let physicals =
        unsafe { instance.raw.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    let candidates: Vec<Candidate> = physicals.iter().map(|&p| describe(instance, p)).collect();
    Ok(candidates_summary(&candidates))
}

fn has_extension(available: &[vk::ExtensionProperties], name: &CStr) -> bool {
    available
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(name))
}

/// Extension features that exist only when their extension is enabled.
struct ExtensionFeatures {
    present_id: bool,
    present_wait: bool,
}

fn query_extension_features(
    instance: &Instance,
    physical: vk::PhysicalDevice,
) -> ExtensionFeatures {
    let mut present_id = vk::PhysicalDevicePresentIdFeaturesKHR::default();
    let mut present_wait = vk::PhysicalDevicePresentWaitFeaturesKHR::default();
    let mut features = vk::PhysicalDeviceFeatures2::default()
        .push_next(&mut present_id)
        .push_next(&mut present_wait);
    // SAFETY: unknown structs in the chain are ignored by implementations without the extension.
    unsafe {
        instance
            .raw
            .get_physical_device_features2(physical, &mut features)
    };
    ExtensionFeatures {
        present_id: present_id.present_id == vk::TRUE,
        present_wait: present_wait.present_wait == vk::TRUE,
    }
}

/// The optional features of the chosen device, and its queue's timestamp valid bits.
fn optional_features(
    instance: &Instance,
    chosen: &Candidate,
    queue_family: u32,
    available: &[vk::ExtensionProperties],
) -> (OptionalFeatures, u32) {
    let physical = chosen.physical;
    // SAFETY: plain queries on a chosen physical device.
    let families = unsafe {
        instance
            .raw
            .get_physical_device_queue_family_properties(physical)
    };
    let timestamp_valid_bits = families[queue_family as usize].timestamp_valid_bits;
    let mut base_features = vk::PhysicalDeviceFeatures2::default();
    // SAFETY: as above.
    unsafe {
        instance
            .raw
            .get_physical_device_features2(physical, &mut base_features)
    };
    let mut v12 = vk::PhysicalDeviceVulkan12Features::default();
    let mut probe = vk::PhysicalDeviceFeatures2::default().push_next(&mut v12);
    // SAFETY: as above.
    unsafe {
        instance
            .raw
            .get_physical_device_features2(physical, &mut probe)
    };
    let extension = query_extension_features(instance, physical);
    let features = OptionalFeatures {
        sampler_anisotropy: base_features.features.sampler_anisotropy == vk::TRUE,
        independent_blend: base_features.features.independent_blend == vk::TRUE,
        timestamps: timestamp_valid_bits > 0 && chosen.properties.limits.timestamp_period > 0.0,
        calibrated_timestamps: has_extension(available, ash::ext::calibrated_timestamps::NAME)
            || has_extension(available, ash::khr::calibrated_timestamps::NAME),
        swapchain: has_extension(available, ash::khr::swapchain::NAME),
        present_id: has_extension(available, ash::khr::present_id::NAME) && extension.present_id,
        present_wait: has_extension(available, ash::khr::present_wait::NAME)
            && extension.present_wait,
        shader_float16: v12.shader_float16 == vk::TRUE,
        present_feedback: false,
    };
    (features, timestamp_valid_bits)
}

/// Whether VK_EXT_calibrated_timestamps is offered with both the CLOCK_MONOTONIC and the device
/// time domains (GPU timestamps placed on the CPU's clock).
fn has_monotonic_domain(
    instance: &Instance,
    physical: vk::PhysicalDevice,
    available: &[vk::ExtensionProperties],
) -> bool {
    has_extension(available, ash::ext::calibrated_timestamps::NAME) && {
        let loader = ash::ext::calibrated_timestamps::Instance::new(&instance.entry, &instance.raw);
        // SAFETY: plain query on the chosen physical device; the extension is offered.
        let domains = unsafe { loader.get_physical_device_calibrateable_time_domains(physical) }
            .unwrap_or_default();
        domains.contains(&vk::TimeDomainEXT::CLOCK_MONOTONIC)
            && domains.contains(&vk::TimeDomainEXT::DEVICE)
    }
}

/// The device extensions to enable; sets `features.present_feedback` when present id and wait
/// are enabled too.
fn device_extensions(
    want_swapchain: bool,
    monotonic_domain: bool,
    features: &mut OptionalFeatures,
) -> Result<Vec<*const std::ffi::c_char>> {
    let mut extensions = Vec::new();
    if monotonic_domain {
        extensions.push(ash::ext::calibrated_timestamps::NAME.as_ptr());
    }
    if want_swapchain {
        if !features.swapchain {
            return Err(Error::MissingFeature("VK_KHR_swapchain"));
        }
        extensions.push(ash::khr::swapchain::NAME.as_ptr());
    }
    // Display times without a compositor protocol, where the driver offers both.
    let present_feedback = want_swapchain && features.present_id && features.present_wait;
    features.present_feedback = present_feedback;
    if present_feedback {
        extensions.push(ash::khr::present_id::NAME.as_ptr());
        extensions.push(ash::khr::present_wait::NAME.as_ptr());
    }
    Ok(extensions)
}

/// vkCreateDevice with one queue of `queue_family`, Vulkan 1.3's dynamic rendering,
/// synchronization2 and maintenance4, and present id/wait when `features.present_feedback`.
fn create_logical_device(
    instance: &Instance,
    physical: vk::PhysicalDevice,
    queue_family: u32,
    extensions: &[*const std::ffi::c_char],
    features: &OptionalFeatures,
) -> Result<ash::Device> {
    let mut present_id = vk::PhysicalDevicePresentIdFeaturesKHR::default().present_id(true);
    let mut present_wait = vk::PhysicalDevicePresentWaitFeaturesKHR::default().present_wait(true);
    let enabled = vk::PhysicalDeviceFeatures::default()
        .sampler_anisotropy(features.sampler_anisotropy)
        .independent_blend(features.independent_blend)
        .shader_storage_image_write_without_format(true);
    let mut v13 = vk::PhysicalDeviceVulkan13Features::default()
        .dynamic_rendering(true)
        .synchronization2(true)
        .maintenance4(true);
    let priorities = [1.0];
    let queue_info = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(queue_family)
        .queue_priorities(&priorities)];
    let mut info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queue_info)
        .enabled_extension_names(extensions)
        .enabled_features(&enabled)
        .push_next(&mut v13);
    if features.present_feedback {
        info = info.push_next(&mut present_id).push_next(&mut present_wait);
    }
    // SAFETY: `info` points into locals; the features were checked in `describe`.
    unsafe { instance.raw.create_device(physical, &info, None) }.call("vkCreateDevice")
}

/// gpu-allocator on the new device, in blocks of [`MEMORY_BLOCK_BYTES`].
fn create_allocator(
    instance: &Instance,
    raw: &ash::Device,
    physical: vk::PhysicalDevice,
) -> Result<gpu_allocator::vulkan::Allocator> {
    gpu_allocator::vulkan::Allocator::new(&gpu_allocator::vulkan::AllocatorCreateDesc {
        instance: instance.raw.clone(),
        device: raw.clone(),
        physical_device: physical,
        debug_settings: Default::default(),
        buffer_device_address: false,
        allocation_sizes: gpu_allocator::AllocationSizes::new(
            MEMORY_BLOCK_BYTES,
            MEMORY_BLOCK_BYTES,
        ),
    })
    .map_err(|source| Error::Allocation {
        name: "allocator".into(),
        source,
    })
}

impl Device {
    /// `want_swapchain`: enable VK_KHR_swapchain (and present id/wait where exposed).
    pub fn new(
        instance: &Instance,
        selector: &DeviceSelector,
        want_swapchain: bool,
    ) -> Result<Device> {
        let chosen = choose(instance, selector)?;
        let physical = chosen.physical;
        let queue_family = chosen.queue_family.expect("checked in describe");
        // SAFETY: plain queries on a chosen physical device.
        let available = unsafe { instance.raw.enumerate_device_extension_properties(physical) }
            .call("vkEnumerateDeviceExtensionProperties")?;
        let (mut features, timestamp_valid_bits) =
            optional_features(instance, &chosen, queue_family, &available);
        let monotonic_domain = has_monotonic_domain(instance, physical, &available);
        let extensions = device_extensions(want_swapchain, monotonic_domain, &mut features)?;
        let raw = create_logical_device(instance, physical, queue_family, &extensions, &features)?;
        // SAFETY: family and index 0 were requested at vkCreateDevice.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let (driver_name, driver_info) = driver_strings(instance, physical);
        let allocator = create_allocator(instance, &raw, physical)?;
        let debug_utils = instance
            .debug_utils
            .as_ref()
            .map(|_| ash::ext::debug_utils::Device::new(&instance.raw, &raw));
        let calibrated = monotonic_domain
            .then(|| ash::ext::calibrated_timestamps::Device::new(&instance.raw, &raw));
        log::info!("device: {} ({driver_name} {driver_info})", chosen.name);
        Ok(Device {
            raw,
            instance: instance.raw.clone(),
            physical,
            properties: chosen.properties,
            driver_name,
            driver_info,
            queue,
            queue_family,
            features,
            timestamp_valid_bits,
            debug_utils,
            calibrated,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
        })
    }

    pub fn name(&self) -> String {
        self.properties
            .device_name_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// Allocations gpu-allocator holds now (for leak tests: an error path must free what it made).
    pub fn live_allocations(&self) -> usize {
        self.allocator().generate_report().allocations.len()
    }

    pub fn allocator(&self) -> std::sync::MutexGuard<'_, gpu_allocator::vulkan::Allocator> {
        self.allocator
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Gives `handle` a debug name (`VK_EXT_debug_utils`), visible in validation messages and
    /// RenderDoc. A no-op without the extension.
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(debug_utils) = &self.debug_utils else {
            return;
        };
        let Ok(name) = std::ffi::CString::new(name) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(&name);
        // SAFETY: `handle` is a live object of this device. A naming failure is harmless.
        let _ = unsafe { debug_utils.set_debug_utils_object_name(&info) };
    }

    /// Opens a debug-utils label region in `cmd` (a pass, as RenderDoc and validation messages
    /// show it). A no-op without the extension.
    pub fn begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        let Some(debug_utils) = &self.debug_utils else {
            return;
        };
        let Ok(name) = std::ffi::CString::new(name) else {
            return;
        };
        let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
        // SAFETY: `cmd` is recording.
        unsafe { debug_utils.cmd_begin_debug_utils_label(cmd, &label) };
    }

    /// Closes the region [`Device::begin_label`] opened.
    pub fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(debug_utils) = &self.debug_utils {
            // SAFETY: `cmd` is recording, inside a label region.
            unsafe { debug_utils.cmd_end_debug_utils_label(cmd) };
        }
    }

    pub fn wait_idle(&self) -> Result<()> {
        // SAFETY: no other thread records or submits on this device.
        unsafe { self.raw.device_wait_idle() }.call("vkDeviceWaitIdle")
    }

    /// Call after every object made from this device has been destroyed.
    pub fn destroy(mut self) {
        // SAFETY: taken once, here; the allocator frees its blocks while the device still lives.
        unsafe { ManuallyDrop::drop(&mut self.allocator) };
        // SAFETY: the caller destroyed all child objects after the device went idle.
        unsafe { self.raw.destroy_device(None) };
    }
}

/// Size of the memory blocks gpu-allocator carves allocations from: 16 MiB holds the default scene
/// and a 1280×720 frame's targets in one block; larger resources get their own.
const MEMORY_BLOCK_BYTES: u64 = 16 << 20;

fn driver_strings(instance: &Instance, physical: vk::PhysicalDevice) -> (String, String) {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut properties = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: query on a physical device of this instance; the chain points to a local.
    unsafe {
        instance
            .raw
            .get_physical_device_properties2(physical, &mut properties)
    };
    let text = |r: std::result::Result<&CStr, _>| {
        r.map(|s: &CStr| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    (
        text(driver.driver_name_as_c_str()),
        text(driver.driver_info_as_c_str()),
    )
}
