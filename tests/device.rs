//! Device creation and teardown under validation, and that the validation counter really counts.

mod common;

use ash::vk;

#[test]
fn device_creation_and_teardown_is_silent_under_validation() {
    let context = common::context();
    assert!(context.device.properties.api_version >= vk::API_VERSION_1_3);
    common::finish(context);
}

#[test]
fn the_messenger_counts_a_deliberate_error() {
    let context = common::context();
    // A buffer with no usage bits violates VUID-VkBufferCreateInfo-usage-requiredbitmask.
    let info = vk::BufferCreateInfo::default()
        .size(64)
        .usage(vk::BufferUsageFlags::empty());
    // SAFETY: the call is invalid on purpose; lavapipe tolerates it, the layer reports it.
    let buffer = unsafe { context.device.raw.create_buffer(&info, None) };
    if let Ok(buffer) = buffer {
        // SAFETY: created just above and unused.
        unsafe { context.device.raw.destroy_buffer(buffer, None) };
    }
    let report = context.destroy();
    assert!(
        report.errors >= 1,
        "the layer's error was not counted: {report:?}"
    );
}

#[test]
fn an_unknown_device_name_lists_what_was_found() {
    common::context().destroy();
    let error = avance::vk::Context::new(&avance::vk::ContextDesc {
        validation: false,
        device: avance::vk::DeviceSelector::Name("no such gpu".into()),
        pipeline_cache: false,
        instance_extensions: Vec::new(),
        swapchain: false,
    })
    .err()
    .expect("a device named 'no such gpu' should not exist");
    let message = error.to_string();
    assert!(
        message.contains("no usable Vulkan device") && message.contains("found 0:"),
        "{message}"
    );
}
