//! The Vulkan instance: loader, optional Khronos validation (with synchronization validation) and a
//! `VK_EXT_debug_utils` messenger that logs every message and counts warnings and errors, so that
//! tests can fail on any of them and `--json` can report them.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use ash::ext::debug_utils;
use ash::vk;

use crate::error::{Error, Result, VkResultExt};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Warnings and errors counted by the messenger, by severity.
#[derive(Debug, Default)]
pub struct ValidationCounters {
    errors: AtomicU32,
    warnings: AtomicU32,
}

/// A snapshot of [`ValidationCounters`], with whether the validation layer was on.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ValidationReport {
    pub enabled: bool,
    pub errors: u32,
    pub warnings: u32,
}

pub struct InstanceDesc<'a> {
    /// Load VK_LAYER_KHRONOS_validation with synchronization validation.
    pub validation: bool,
    /// Extra instance extensions (surface extensions of a window system).
    pub extensions: &'a [&'a CStr],
}

pub struct Instance {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    pub debug_utils: Option<debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
    /// Shared with the messenger callback through its user-data pointer; lives as long as `raw`.
    counters: Arc<ValidationCounters>,
    validation: bool,
}

/// Loads the system's Vulkan loader and checks that it speaks Vulkan 1.3.
fn load_entry() -> Result<ash::Entry> {
    // SAFETY: loading the system's Vulkan loader runs its initialisation code; nothing else
    // in the process is using it yet.
    let entry = unsafe { ash::Entry::load() }.map_err(|e| Error::NoLoader(e.to_string()))?;
    // SAFETY: plain query on a loaded entry.
    let version = unsafe { entry.try_enumerate_instance_version() }
        .call("vkEnumerateInstanceVersion")?
        .unwrap_or(vk::API_VERSION_1_0);
    if version < vk::API_VERSION_1_3 {
        return Err(Error::MissingFeature(
            "a Vulkan 1.3 loader (found an older one)",
        ));
    }
    Ok(entry)
}

/// Fails if validation is asked for without the layer; returns whether VK_EXT_debug_utils is to
/// be enabled (always with validation, otherwise where offered).
fn wants_debug_utils(entry: &ash::Entry, desc: &InstanceDesc) -> Result<bool> {
    // SAFETY: plain query on a loaded entry.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .call("vkEnumerateInstanceLayerProperties")?;
    let has_layer = layers
        .iter()
        .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
    if desc.validation && !has_layer {
        return Err(Error::NoValidationLayer);
    }
    // SAFETY: plain query on a loaded entry.
    let available = unsafe { entry.enumerate_instance_extension_properties(None) }
        .call("vkEnumerateInstanceExtensionProperties")?;
    Ok(desc.validation
        || available
            .iter()
            .any(|e| e.extension_name_as_c_str() == Ok(debug_utils::NAME)))
}

/// vkCreateInstance with the window system's extensions, the validation layer with
/// synchronization validation when asked for, and the messenger chained when `has_debug_utils`.
fn create_raw(
    entry: &ash::Entry,
    desc: &InstanceDesc,
    has_debug_utils: bool,
    counters: &Arc<ValidationCounters>,
) -> Result<ash::Instance> {
    let mut extensions: Vec<*const i8> = desc.extensions.iter().map(|e| e.as_ptr()).collect();
    if has_debug_utils {
        extensions.push(debug_utils::NAME.as_ptr());
    }
    let layer_names = [VALIDATION_LAYER.as_ptr()];
    let enabled_validation = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut validation_features =
        vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_validation);
    let mut messenger_info = messenger_create_info(counters);
    let app_info = vk::ApplicationInfo::default()
        .application_name(c"avance")
        .engine_name(c"avance")
        .api_version(vk::API_VERSION_1_3);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app_info)
        .enabled_extension_names(&extensions);
    if desc.validation {
        info = info
            .enabled_layer_names(&layer_names)
            .push_next(&mut validation_features);
    }
    if has_debug_utils {
        // Chained here too, so that messages from vkCreateInstance itself are counted.
        info = info.push_next(&mut messenger_info);
    }
    // SAFETY: every pointer in `info` points into locals that outlive the call.
    match unsafe { entry.create_instance(&info, None) } {
        Ok(raw) => Ok(raw),
        Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => Err(Error::NoDriver(
            "vkCreateInstance: ERROR_INCOMPATIBLE_DRIVER".into(),
        )),
        Err(result) => Err(Error::Vulkan {
            call: "vkCreateInstance",
            result,
        }),
    }
}

/// The debug-utils loader and the messenger that counts into `counters` (none without the
/// extension).
fn create_messenger(
    entry: &ash::Entry,
    raw: &ash::Instance,
    has_debug_utils: bool,
    counters: &Arc<ValidationCounters>,
) -> Result<(Option<debug_utils::Instance>, vk::DebugUtilsMessengerEXT)> {
    if !has_debug_utils {
        return Ok((None, vk::DebugUtilsMessengerEXT::null()));
    }
    let loader = debug_utils::Instance::new(entry, raw);
    let messenger_info = messenger_create_info(counters);
    // SAFETY: the user-data pointer is the Arc's contents, kept alive by `counters` until
    // the messenger is destroyed in `destroy`.
    let messenger = unsafe { loader.create_debug_utils_messenger(&messenger_info, None) }
        .call("vkCreateDebugUtilsMessengerEXT")?;
    Ok((Some(loader), messenger))
}

impl Instance {
    pub fn new(desc: &InstanceDesc) -> Result<Instance> {
        let entry = load_entry()?;
        let has_debug_utils = wants_debug_utils(&entry, desc)?;
        let counters = Arc::new(ValidationCounters::default());
        let raw = create_raw(&entry, desc, has_debug_utils, &counters)?;
        let (debug_utils, messenger) = create_messenger(&entry, &raw, has_debug_utils, &counters)?;
        Ok(Instance {
            entry,
            raw,
            debug_utils,
            messenger,
            counters,
            validation: desc.validation,
        })
    }

    pub fn validation_report(&self) -> ValidationReport {
        ValidationReport {
            enabled: self.validation,
            errors: self.counters.errors.load(Ordering::Relaxed),
            warnings: self.counters.warnings.load(Ordering::Relaxed),
        }
    }

    pub fn destroy(self) {
        if let Some(loader) = &self.debug_utils {
            // SAFETY: the messenger was created from this loader and is not used afterwards.
            unsafe { loader.destroy_debug_utils_messenger(self.messenger, None) };
        }
        // SAFETY: every child object was destroyed before (Context::destroy's order).
        unsafe { self.raw.destroy_instance(None) };
    }
}

fn messenger_create_info(
    counters: &Arc<ValidationCounters>,
) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::INFO,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_message))
        .user_data(Arc::as_ptr(counters) as *mut c_void)
}

/// Called by the loader and the layers, on any thread.
unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes a valid callback-data struct for the duration of the call.
    let data = unsafe { &*data };
    // SAFETY: as above; p_message is a NUL-terminated string or null.
    let message = unsafe { data.message_as_c_str() }
        .map(|m| m.to_string_lossy())
        .unwrap_or_default();
    // SAFETY: user_data is the ValidationCounters that the owning Instance keeps alive.
    let counters = unsafe { &*(user_data as *const ValidationCounters) };
    if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        counters.errors.fetch_add(1, Ordering::Relaxed);
        log::error!("vulkan {kind:?}: {message}");
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        counters.warnings.fetch_add(1, Ordering::Relaxed);
        log::warn!("vulkan {kind:?}: {message}");
    } else {
        log::debug!("vulkan {kind:?}: {message}");
    }
    vk::FALSE
}
