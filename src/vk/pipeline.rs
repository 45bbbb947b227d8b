//! Pipelines: a graphics description filled one state at a time with the defaults avance uses
//! (triangle lists, back-face culling, reversed-Z depth), compute pipelines, and the pipeline
//! cache persisted in the user's cache directory.

use std::path::PathBuf;

use ash::vk;

use crate::error::{Result, VkResultExt};
use crate::vk::device::Device;

/// What a graphics pipeline states beyond the defaults.
pub struct GraphicsDesc<'a> {
    pub name: &'a str,
    pub layout: vk::PipelineLayout,
    pub vertex: vk::ShaderModule,
    /// `None` for depth-only passes (shadow maps).
    pub fragment: Option<vk::ShaderModule>,
    pub vertex_bindings: &'a [vk::VertexInputBindingDescription],
    pub vertex_attributes: &'a [vk::VertexInputAttributeDescription],
    pub cull_mode: vk::CullModeFlags,
    pub color_formats: &'a [vk::Format],
    /// Depth attachment format; `None` for passes without depth.
    pub depth_format: Option<vk::Format>,
    /// [`REVERSED_Z_COMPARE`] for camera passes; LESS for the shadow map's standard depth.
    pub depth_compare: vk::CompareOp,
    /// Whether passing fragments write depth (false: test only, over a prepass's depth).
    pub depth_write: bool,
    /// Alpha blending "over" into colour attachment 0 (source alpha, one minus source alpha);
    /// the other colour attachments are then not written (a transparent surface does not own
    /// the normals of what is behind it), but for `blend_also`. False: every attachment written
    /// as is.
    pub blend: bool,
    /// With `blend`, one more colour attachment composited "over" by the same source alpha
    /// instead of masked: the velocity of a blended surface, coverage-weighted (its motion × α +
    /// the motion behind × (1 − α)), which TAA and motion blur then follow in proportion.
    pub blend_also: Option<usize>,
    /// Depth bias enabled, its values set per frame with `vkCmdSetDepthBias`.
    pub depth_bias: bool,
    /// Rasterization samples (`TYPE_1` unless the pass renders to multisampled targets).
    pub samples: vk::SampleCountFlags,
    /// Constants both stages are specialized with (settings fixed for the pipeline's life).
    pub specialization: Option<&'a Specialization>,
}

/// Specialization constants, all 32-bit (`uint`, `int`, `bool` as VkBool32): settings that are
/// fixed for a pipeline become constants the driver folds, so code behind a disabled feature is
/// compiled out instead of branched over at run time.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Specialization {
    entries: Vec<(u32, u32)>,
}

impl Specialization {
    pub fn new() -> Specialization {
        Specialization::default()
    }

    /// `layout(constant_id = id)` gets `value` (a bool is 0 or 1, an int its two's complement).
    pub fn with(mut self, id: u32, value: u32) -> Specialization {
        self.entries.retain(|&(existing, _)| existing != id);
        self.entries.push((id, value));
        self
    }

    fn map(&self) -> (Vec<vk::SpecializationMapEntry>, Vec<u8>) {
        let entries = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, &(id, _))| vk::SpecializationMapEntry {
                constant_id: id,
                offset: (i * 4) as u32,
                size: 4,
            })
            .collect();
        let data = self
            .entries
            .iter()
            .flat_map(|&(_, value)| value.to_le_bytes())
            .collect();
        (entries, data)
    }
}

/// Reversed-Z: near maps to depth 1, far to 0, so nearer fragments have *greater* depth.
/// With a D32 float buffer this spreads precision evenly in log(distance) (Reed 2015, "Depth
/// Precision Visualized").
pub const REVERSED_Z_COMPARE: vk::CompareOp = vk::CompareOp::GREATER;

pub fn graphics(
    device: &Device,
    cache: &PipelineCache,
    desc: &GraphicsDesc,
) -> Result<vk::Pipeline> {
    let (map, data) = desc
        .specialization
        .map(Specialization::map)
        .unwrap_or_default();
    let specialization = vk::SpecializationInfo::default()
        .map_entries(&map)
        .data(&data);
    let stages = shader_stages(desc, &specialization);
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(desc.vertex_bindings)
        .vertex_attribute_descriptions(desc.vertex_attributes);
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    // Viewport and scissor are dynamic, so a resize does not rebuild pipelines.
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let rasterization = rasterization_state(desc);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(desc.samples);
    let depth = depth_stencil_state(desc);
    let attachments = blend_attachments(desc, device.features.independent_blend);
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
    let dynamic_states = dynamic_state_list(desc);
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    // Dynamic rendering: attachment formats instead of a render pass.
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(desc.color_formats)
        .depth_attachment_format(desc.depth_format.unwrap_or(vk::Format::UNDEFINED));
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&rasterization)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(desc.layout)
        .push_next(&mut rendering)];
    // SAFETY: every pointer in `info` refers to locals or to `desc`, alive for the call.
    let pipelines = unsafe { device.raw.create_graphics_pipelines(cache.raw, &info, None) }
        .map_err(|(_, result)| result)
        .call("vkCreateGraphicsPipelines")?;
    device.set_name(pipelines[0], desc.name);
    Ok(pipelines[0])
}

/// The vertex stage and, unless the pass is depth-only, the fragment stage, both entered at
/// `main` and specialized with the same constants.
fn shader_stages<'a>(
    desc: &GraphicsDesc,
    specialization: &'a vk::SpecializationInfo<'a>,
) -> Vec<vk::PipelineShaderStageCreateInfo<'a>> {
    let stage = |stage: vk::ShaderStageFlags, module: vk::ShaderModule| {
        vk::PipelineShaderStageCreateInfo::default()
            .stage(stage)
            .module(module)
            .name(c"main")
            .specialization_info(specialization)
    };
    let mut stages = vec![stage(vk::ShaderStageFlags::VERTEX, desc.vertex)];
    if let Some(fragment) = desc.fragment {
        stages.push(stage(vk::ShaderStageFlags::FRAGMENT, fragment));
    }
    stages
}

/// Filled triangles, front faces counter-clockwise, `desc`'s culling and depth bias.
fn rasterization_state(desc: &GraphicsDesc) -> vk::PipelineRasterizationStateCreateInfo<'static> {
    vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(desc.cull_mode)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .depth_bias_enable(desc.depth_bias)
        .line_width(1.0)
}

/// Depth test whenever there is a depth attachment; writes unless `desc` tests only.
fn depth_stencil_state(desc: &GraphicsDesc) -> vk::PipelineDepthStencilStateCreateInfo<'static> {
    vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(desc.depth_format.is_some())
        .depth_write_enable(desc.depth_format.is_some() && desc.depth_write)
        .depth_compare_op(desc.depth_compare)
}

/// One blend state per colour attachment: written as is, or "over" into attachment 0 (and
/// `desc.blend_also`) with the others masked when `desc.blend`. Without the device's
/// independentBlend every attachment must have the same state: then all of them blend "over" by
/// their own output's alpha (the forward pass writes the coverage into its normals' too, and
/// refuses its analysis outputs, whose formats need not blend, for a blended draw).
fn blend_attachments(
    desc: &GraphicsDesc,
    independent: bool,
) -> Vec<vk::PipelineColorBlendAttachmentState> {
    desc.color_formats
        .iter()
        .enumerate()
        .map(|(i, _)| {
            match (
                desc.blend,
                !independent || i == 0 || desc.blend_also == Some(i),
            ) {
                (false, _) => vk::PipelineColorBlendAttachmentState::default()
                    .color_write_mask(vk::ColorComponentFlags::RGBA),
                (true, true) => vk::PipelineColorBlendAttachmentState::default()
                    .blend_enable(true)
                    .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
                    .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                    .color_blend_op(vk::BlendOp::ADD)
                    .src_alpha_blend_factor(vk::BlendFactor::ONE)
                    .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                    .alpha_blend_op(vk::BlendOp::ADD)
                    .color_write_mask(vk::ColorComponentFlags::RGBA),
                (true, false) => vk::PipelineColorBlendAttachmentState::default()
                    .color_write_mask(vk::ColorComponentFlags::empty()),
            }
        })
        .collect()
}

/// Viewport and scissor always, depth bias when `desc` sets it per frame.
fn dynamic_state_list(desc: &GraphicsDesc) -> Vec<vk::DynamicState> {
    let mut dynamic_states = vec![vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    if desc.depth_bias {
        dynamic_states.push(vk::DynamicState::DEPTH_BIAS);
    }
    dynamic_states
}

/// A fullscreen pass's pipeline: one triangle (`fullscreen.vert.glsl`, no vertex buffer) and a
/// fragment shader writing one `format` attachment, no depth, no blending.
#[allow(clippy::too_many_arguments)]
pub fn fullscreen(
    device: &Device,
    cache: &PipelineCache,
    name: &str,
    layout: vk::PipelineLayout,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
    formats: &[vk::Format],
    specialization: &Specialization,
) -> Result<vk::Pipeline> {
    graphics(
        device,
        cache,
        &GraphicsDesc {
            name,
            layout,
            vertex,
            fragment: Some(fragment),
            vertex_bindings: &[],
            vertex_attributes: &[],
            cull_mode: vk::CullModeFlags::NONE,
            color_formats: formats,
            depth_format: None,
            depth_compare: vk::CompareOp::ALWAYS,
            depth_write: false,
            depth_bias: false,
            blend: false,
            blend_also: None,
            samples: vk::SampleCountFlags::TYPE_1,
            specialization: Some(specialization),
        },
    )
}

pub fn compute(
    device: &Device,
    cache: &PipelineCache,
    name: &str,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
) -> Result<vk::Pipeline> {
    compute_specialized(device, cache, name, layout, module, &Specialization::new())
}

pub fn compute_specialized(
    device: &Device,
    cache: &PipelineCache,
    name: &str,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
    specialization: &Specialization,
) -> Result<vk::Pipeline> {
    let (map, data) = specialization.map();
    let specialization = vk::SpecializationInfo::default()
        .map_entries(&map)
        .data(&data);
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module)
        .name(c"main")
        .specialization_info(&specialization);
    let info = [vk::ComputePipelineCreateInfo::default()
        .stage(stage)
        .layout(layout)];
    // SAFETY: as in `graphics`.
    let pipelines = unsafe { device.raw.create_compute_pipelines(cache.raw, &info, None) }
        .map_err(|(_, result)| result)
        .call("vkCreateComputePipelines")?;
    device.set_name(pipelines[0], name);
    Ok(pipelines[0])
}

pub fn layout(
    device: &Device,
    name: &str,
    set_layouts: &[vk::DescriptorSetLayout],
    push_constants: &[vk::PushConstantRange],
) -> Result<vk::PipelineLayout> {
    let info = vk::PipelineLayoutCreateInfo::default()
        .set_layouts(set_layouts)
        .push_constant_ranges(push_constants);
    // SAFETY: valid create info on a live device.
    let layout =
        unsafe { device.raw.create_pipeline_layout(&info, None) }.call("vkCreatePipelineLayout")?;
    device.set_name(layout, name);
    Ok(layout)
}

/// The driver's pipeline cache, loaded from and saved to
/// `$XDG_CACHE_HOME/avance/` (else `~/.cache/avance/`), one file per device and driver UUID.
pub struct PipelineCache {
    pub raw: vk::PipelineCache,
    path: Option<PathBuf>,
}

/// Bytes of `VkPipelineCacheHeaderVersionOne`: length, version, vendor, device, 16-byte UUID.
const CACHE_HEADER_BYTES: usize = 32;

impl PipelineCache {
    /// `persist = false` (`--no-pipeline-cache`): an in-memory cache that is never written.
    pub fn new(device: &Device, persist: bool) -> Result<PipelineCache> {
        let path = persist.then(|| cache_path(&device.properties)).flatten();
        let data = path
            .as_ref()
            .and_then(|p| std::fs::read(p).ok())
            .filter(|bytes| {
                let valid = header_matches(bytes, &device.properties);
                if !valid {
                    log::warn!(
                        "ignoring pipeline cache {}: wrong header (corrupt or another driver)",
                        path.as_ref().unwrap().display()
                    );
                }
                valid
            })
            .unwrap_or_default();
        let info = vk::PipelineCacheCreateInfo::default().initial_data(&data);
        // SAFETY: `data` is empty or starts with a header that matches this device.
        let raw = match unsafe { device.raw.create_pipeline_cache(&info, None) } {
            Ok(raw) => raw,
            Err(result) => {
                log::warn!("pipeline cache rejected by the driver ({result}); starting empty");
                let empty = vk::PipelineCacheCreateInfo::default();
                // SAFETY: an empty cache.
                unsafe { device.raw.create_pipeline_cache(&empty, None) }
                    .call("vkCreatePipelineCache")?
            }
        };
        device.set_name(raw, "pipeline_cache");
        Ok(PipelineCache { raw, path })
    }

    /// Writes the cache back (write to a temporary file, then rename: never a torn file).
    pub fn save(&self, device: &Device) {
        let Some(path) = &self.path else { return };
        // SAFETY: the cache is a live object of this device.
        let Ok(data) = (unsafe { device.raw.get_pipeline_cache_data(self.raw) }) else {
            return;
        };
        let write = || -> std::io::Result<()> {
            std::fs::create_dir_all(path.parent().unwrap())?;
            let temporary = path.with_extension("tmp");
            std::fs::write(&temporary, &data)?;
            std::fs::rename(&temporary, path)
        };
        if let Err(e) = write() {
            log::warn!("could not save pipeline cache {}: {e}", path.display());
        }
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: no pipeline creation is in flight.
        unsafe { device.raw.destroy_pipeline_cache(self.raw, None) };
    }
}

fn cache_path(properties: &vk::PhysicalDeviceProperties) -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    let uuid: String = properties
        .pipeline_cache_uuid
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    Some(base.join("avance").join(format!(
        "pipeline-cache-{:04x}-{:04x}-{uuid}.bin",
        properties.vendor_id, properties.device_id
    )))
}

/// Whether `bytes` starts with a version-one header for this very device and driver.
pub fn header_matches(bytes: &[u8], properties: &vk::PhysicalDeviceProperties) -> bool {
    if bytes.len() < CACHE_HEADER_BYTES {
        return false;
    }
    let word = |i: usize| u32::from_le_bytes(bytes[i * 4..i * 4 + 4].try_into().unwrap());
    word(0) as usize >= CACHE_HEADER_BYTES
        && word(1) == vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32
        && word(2) == properties.vendor_id
        && word(3) == properties.device_id
        && bytes[16..32] == properties.pipeline_cache_uuid
}

/// A compute shader with its one descriptor set layout and push-constant range: the shape of
/// every standalone compute pass (colour conversion, colorize).
pub struct ComputeKernel {
    pub set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    pub pipeline: vk::Pipeline,
}

impl ComputeKernel {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        name: &str,
        spirv: &crate::shaders::Spirv,
        bindings: &[crate::vk::descriptor::Binding],
        push_constant_bytes: u32,
    ) -> Result<ComputeKernel> {
        let set_layout = crate::vk::descriptor::set_layout(device, name, bindings)?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
            .size(push_constant_bytes)];
        let layout = layout(device, name, &[set_layout], &push)?;
        let module = crate::vk::shader::module(device, spirv)?;
        let pipeline = compute(device, cache, name, layout, module);
        // SAFETY: the module is not needed once the pipeline exists (or failed).
        unsafe { device.raw.destroy_shader_module(module, None) };
        Ok(ComputeKernel {
            set_layout,
            layout,
            pipeline: pipeline?,
        })
    }

    /// Binds the pipeline and `set`, pushes `constants` and dispatches `groups`.
    pub fn dispatch(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        set: vk::DescriptorSet,
        constants: &[u8],
        groups: [u32; 3],
    ) {
        // SAFETY: `cmd` is recording; `set` matches the layout; `constants` fits the push range.
        unsafe {
            device
                .raw
                .cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            device.raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout,
                0,
                &[set],
                &[],
            );
            device.raw.cmd_push_constants(
                cmd,
                self.layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                constants,
            );
            device
                .raw
                .cmd_dispatch(cmd, groups[0], groups[1], groups[2]);
        }
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: no submission using the pipeline is in flight.
        unsafe {
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// Which way clip-space y points in the framebuffer.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum ClipY {
    /// Vulkan's own convention (y down): shadow maps and fullscreen passes, whose uv follows rows.
    Down,
    /// y up, as glam's projections assume: a negative viewport height flips it (core since
    /// Vulkan 1.1), so front faces stay counter-clockwise.
    Up,
}

/// Begins dynamic rendering and sets the viewport and scissor to all of `extent`.
pub fn begin_rendering(
    device: &Device,
    cmd: vk::CommandBuffer,
    rendering: &vk::RenderingInfo,
    extent: vk::Extent2D,
    clip_y: ClipY,
) {
    let (width, height) = (extent.width as f32, extent.height as f32);
    let (y, viewport_height) = match clip_y {
        ClipY::Down => (0.0, height),
        ClipY::Up => (height, -height),
    };
    let viewport = [vk::Viewport {
        x: 0.0,
        y,
        width,
        height: viewport_height,
        min_depth: 0.0,
        max_depth: 1.0,
    }];
    let scissor = [vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent,
    }];
    // SAFETY: `cmd` is recording outside a render pass; the attachments of `rendering` are live.
    unsafe {
        device.raw.cmd_begin_rendering(cmd, rendering);
        device.raw.cmd_set_viewport(cmd, 0, &viewport);
        device.raw.cmd_set_scissor(cmd, 0, &scissor);
    }
}
