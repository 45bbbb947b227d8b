//! Descriptor set layouts, pools and writes: thin helpers over the builders.

use ash::vk;

use crate::error::{Result, VkResultExt};
use crate::vk::device::Device;

/// One binding of a set layout: (binding number, descriptor type, stages).
pub type Binding = (u32, vk::DescriptorType, vk::ShaderStageFlags);

/// A set layout with one descriptor per binding.
pub fn set_layout(
    device: &Device,
    name: &str,
    bindings: &[Binding],
) -> Result<vk::DescriptorSetLayout> {
    let counted: Vec<(Binding, u32)> = bindings.iter().map(|&b| (b, 1)).collect();
    set_layout_counted(device, name, &counted)
}

/// A set layout with a descriptor count per binding (arrays of descriptors).
pub fn set_layout_counted(
    device: &Device,
    name: &str,
    bindings: &[(Binding, u32)],
) -> Result<vk::DescriptorSetLayout> {
    let bindings: Vec<vk::DescriptorSetLayoutBinding> = bindings
        .iter()
        .map(|&((binding, kind, stages), count)| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(binding)
                .descriptor_type(kind)
                .descriptor_count(count)
                .stage_flags(stages)
        })
        .collect();
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
    // SAFETY: valid create info on a live device.
    let layout = unsafe { device.raw.create_descriptor_set_layout(&info, None) }
        .call("vkCreateDescriptorSetLayout")?;
    device.set_name(layout, name);
    Ok(layout)
}

/// A pool for `sets` sets that hold, together, one descriptor per entry of `bindings` (list the
/// bindings of every set that will be allocated from it).
pub fn pool(
    device: &Device,
    name: &str,
    sets: u32,
    bindings: &[Binding],
) -> Result<vk::DescriptorPool> {
    let counted: Vec<(Binding, u32)> = bindings.iter().map(|&b| (b, 1)).collect();
    pool_counted(device, name, sets, &counted)
}

/// Like [`pool`], with a descriptor count per entry.
pub fn pool_counted(
    device: &Device,
    name: &str,
    sets: u32,
    bindings: &[(Binding, u32)],
) -> Result<vk::DescriptorPool> {
    let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
    for &((_, kind, _), count) in bindings {
        match sizes.iter_mut().find(|s| s.ty == kind) {
            Some(size) => size.descriptor_count += count,
            None => sizes.push(vk::DescriptorPoolSize {
                ty: kind,
                descriptor_count: count,
            }),
        }
    }
    let info = vk::DescriptorPoolCreateInfo::default()
        .max_sets(sets.max(1))
        .pool_sizes(&sizes);
    // SAFETY: valid create info on a live device.
    let pool =
        unsafe { device.raw.create_descriptor_pool(&info, None) }.call("vkCreateDescriptorPool")?;
    device.set_name(pool, name);
    Ok(pool)
}

pub fn allocate(
    device: &Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    name: &str,
) -> Result<vk::DescriptorSet> {
    let layouts = [layout];
    let info = vk::DescriptorSetAllocateInfo::default()
        .descriptor_pool(pool)
        .set_layouts(&layouts);
    // SAFETY: the pool was sized for this layout by `pool`.
    let set =
        unsafe { device.raw.allocate_descriptor_sets(&info) }.call("vkAllocateDescriptorSets")?[0];
    device.set_name(set, name);
    Ok(set)
}

/// Writes one image descriptor (combined image sampler or storage image).
pub fn write_image(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    kind: vk::DescriptorType,
    info: vk::DescriptorImageInfo,
) {
    write_images(device, set, binding, kind, &[info]);
}

/// Writes the elements 0.. of an array binding.
pub fn write_images(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    kind: vk::DescriptorType,
    infos: &[vk::DescriptorImageInfo],
) {
    let write = [vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(kind)
        .image_info(infos)];
    // SAFETY: the set is not in use by the GPU (written before its first submission).
    unsafe { device.raw.update_descriptor_sets(&write, &[]) };
}

pub fn write_buffer(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    kind: vk::DescriptorType,
    buffer: vk::Buffer,
) {
    write_buffer_range(device, set, binding, kind, buffer, (0, vk::WHOLE_SIZE));
}

/// Points `binding` of `set` at `range` bytes of `buffer` from `offset` (one block of a buffer
/// that holds many, like the materials' texture-coordinate blocks).
pub fn write_buffer_range(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    kind: vk::DescriptorType,
    buffer: vk::Buffer,
    (offset, range): (u64, u64),
) {
    let infos = [vk::DescriptorBufferInfo::default()
        .buffer(buffer)
        .offset(offset)
        .range(range)];
    let write = [vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(kind)
        .buffer_info(&infos)];
    // SAFETY: as in `write_images`.
    unsafe { device.raw.update_descriptor_sets(&write, &[]) };
}
