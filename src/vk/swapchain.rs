//! The window surface and its swapchain: present-mode choice with a documented fallback,
//! recreation on resize / OUT_OF_DATE / SUBOPTIMAL, and one "rendering finished" semaphore per
//! swapchain *image* — a present semaphore may only be reused once its image has been acquired
//! again, which a per-frame-in-flight semaphore does not guarantee.

use ash::vk;

use crate::error::{Error, Result, VkResultExt};
use crate::vk::device::Device;
use crate::vk::instance::Instance;

/// Present modes as `--present-mode` names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PresentMode {
    Fifo,
    FifoRelaxed,
    Mailbox,
    Immediate,
}

impl PresentMode {
    pub const ALL: [PresentMode; 4] = [
        PresentMode::Fifo,
        PresentMode::FifoRelaxed,
        PresentMode::Mailbox,
        PresentMode::Immediate,
    ];

    pub fn vk(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::FifoRelaxed => vk::PresentModeKHR::FIFO_RELAXED,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            PresentMode::Fifo => "fifo",
            PresentMode::FifoRelaxed => "fifo-relaxed",
            PresentMode::Mailbox => "mailbox",
            PresentMode::Immediate => "immediate",
        }
    }

    /// What to try when this mode is not offered, in order. Unthrottled modes fall back to each
    /// other before FIFO (keep "no vsync" if possible); FIFO, which every driver must offer, is last.
    pub fn fallbacks(self) -> [PresentMode; 4] {
        match self {
            PresentMode::Immediate => [
                PresentMode::Immediate,
                PresentMode::Mailbox,
                PresentMode::FifoRelaxed,
                PresentMode::Fifo,
            ],
            PresentMode::Mailbox => [
                PresentMode::Mailbox,
                PresentMode::Immediate,
                PresentMode::FifoRelaxed,
                PresentMode::Fifo,
            ],
            PresentMode::FifoRelaxed => [
                PresentMode::FifoRelaxed,
                PresentMode::Fifo,
                PresentMode::Fifo,
                PresentMode::Fifo,
            ],
            PresentMode::Fifo => [PresentMode::Fifo; 4],
        }
    }
}

pub struct Surface {
    pub loader: ash::khr::surface::Instance,
    pub raw: vk::SurfaceKHR,
}

impl Surface {
    /// # Safety
    /// The handles must stay valid (the window alive) until [`Surface::destroy`].
    pub unsafe fn new(
        instance: &Instance,
        display: raw_window_handle::RawDisplayHandle,
        window: raw_window_handle::RawWindowHandle,
    ) -> Result<Surface> {
        // SAFETY: the caller keeps the window alive; the instance has the surface extensions.
        let raw = unsafe {
            ash_window::create_surface(&instance.entry, &instance.raw, display, window, None)
        }
        .call("vkCreate*SurfaceKHR")?;
        Ok(Surface {
            loader: ash::khr::surface::Instance::new(&instance.entry, &instance.raw),
            raw,
        })
    }

    pub fn destroy(self) {
        // SAFETY: the swapchains made from it are destroyed (Presenter::destroy).
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

/// What the window asks of the swapchain.
#[derive(Clone, Copy, Debug)]
pub struct SwapchainRequest {
    pub present_mode: PresentMode,
    /// Requested image count; the driver may raise it to its minimum.
    pub images: u32,
    pub extent: vk::Extent2D,
}

pub struct Swapchain {
    loader: ash::khr::swapchain::Device,
    pub raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub present_mode: PresentMode,
    /// Signalled by the frame that renders into image i, waited on by its present.
    pub rendered: Vec<vk::Semaphore>,
    /// VK_KHR_present_wait, where the device enabled it (with VK_KHR_present_id).
    present_wait: Option<ash::khr::present_wait::Device>,
}

pub enum Acquired {
    Image { index: u32, suboptimal: bool },
    OutOfDate,
}

/// What the surface offers the device: its capabilities, formats and present modes.
struct SurfaceOffer {
    capabilities: vk::SurfaceCapabilitiesKHR,
    formats: Vec<vk::SurfaceFormatKHR>,
    modes: Vec<vk::PresentModeKHR>,
}

impl SurfaceOffer {
    /// Queries the surface, and fails if the graphics queue cannot present to it.
    fn query(device: &Device, surface: &Surface) -> Result<SurfaceOffer> {
        let physical = device.physical;
        // SAFETY (these three): queries on a live surface and the device's physical device.
        let capabilities = unsafe {
            surface
                .loader
                .get_physical_device_surface_capabilities(physical, surface.raw)
        }
        .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let formats = unsafe {
            surface
                .loader
                .get_physical_device_surface_formats(physical, surface.raw)
        }
        .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        let modes = unsafe {
            surface
                .loader
                .get_physical_device_surface_present_modes(physical, surface.raw)
        }
        .call("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        // SAFETY: as above.
        let supported = unsafe {
            surface.loader.get_physical_device_surface_support(
                physical,
                device.queue_family,
                surface.raw,
            )
        }
        .call("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            return Err(Error::MissingFeature(
                "presentation to this window from the graphics queue",
            ));
        }
        Ok(SurfaceOffer {
            capabilities,
            formats,
            modes,
        })
    }

    /// The requested present mode, or the first of its fallbacks that is offered.
    fn present_mode(&self, request: &SwapchainRequest) -> PresentMode {
        let modes = &self.modes;
        let present_mode = request
            .present_mode
            .fallbacks()
            .into_iter()
            .find(|m| modes.contains(&m.vk()))
            .unwrap_or(PresentMode::Fifo);
        if present_mode != request.present_mode {
            log::warn!(
                "present mode {} is not offered (offered: {modes:?}); using {}",
                request.present_mode.name(),
                present_mode.name()
            );
        }
        present_mode
    }

    /// The display image holds sRGB-encoded bytes already: a UNORM swapchain keeps them as they
    /// are.
    fn format(&self) -> vk::SurfaceFormatKHR {
        self.formats
            .iter()
            .find(|f| {
                matches!(
                    f.format,
                    vk::Format::B8G8R8A8_UNORM | vk::Format::R8G8B8A8_UNORM
                ) && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR
            })
            .copied()
            .unwrap_or(self.formats[0])
    }

    /// The surface's extent, or the requested one within its limits when the surface lets the
    /// swapchain decide.
    fn extent(&self, request: &SwapchainRequest) -> vk::Extent2D {
        let capabilities = &self.capabilities;
        if capabilities.current_extent.width != u32::MAX {
            capabilities.current_extent
        } else {
            vk::Extent2D {
                width: request.extent.width.clamp(
                    capabilities.min_image_extent.width,
                    capabilities.max_image_extent.width,
                ),
                height: request.extent.height.clamp(
                    capabilities.min_image_extent.height,
                    capabilities.max_image_extent.height,
                ),
            }
        }
    }

    /// The requested image count within the surface's limits (a maximum of 0: no limit).
    fn image_count(&self, request: &SwapchainRequest) -> u32 {
        let capabilities = &self.capabilities;
        let max_images = if capabilities.max_image_count == 0 {
            u32::MAX
        } else {
            capabilities.max_image_count
        };
        request
            .images
            .clamp(capabilities.min_image_count, max_images)
    }
}

/// One "rendering finished" semaphore per swapchain image.
fn rendered_semaphores(device: &Device, images: &[vk::Image]) -> Result<Vec<vk::Semaphore>> {
    images
        .iter()
        .enumerate()
        .map(|(i, _)| {
            // SAFETY: valid create info on a live device.
            let s = unsafe {
                device
                    .raw
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .call("vkCreateSemaphore")?;
            device.set_name(s, &format!("swapchain.rendered[{i}]"));
            Ok(s)
        })
        .collect::<Result<Vec<_>>>()
}

impl Swapchain {
    pub fn new(
        device: &Device,
        instance: &Instance,
        surface: &Surface,
        request: &SwapchainRequest,
        old: vk::SwapchainKHR,
    ) -> Result<Swapchain> {
        let offer = SurfaceOffer::query(device, surface)?;
        let present_mode = offer.present_mode(request);
        let format = offer.format();
        let extent = offer.extent(request);
        let image_count = offer.image_count(request);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(image_count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(offer.capabilities.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(present_mode.vk())
            .clipped(true)
            .old_swapchain(old);
        let loader = ash::khr::swapchain::Device::new(&instance.raw, &device.raw);
        // SAFETY: valid create info; `old` (if any) is retired by this call.
        let raw = unsafe { loader.create_swapchain(&info, None) }.call("vkCreateSwapchainKHR")?;
        // SAFETY: the swapchain was just created.
        let images = unsafe { loader.get_swapchain_images(raw) }.call("vkGetSwapchainImagesKHR")?;
        let rendered = rendered_semaphores(device, &images)?;
        log::info!(
            "swapchain: {}×{} {:?}, {} images (asked {}), {}",
            extent.width,
            extent.height,
            format.format,
            images.len(),
            request.images,
            present_mode.name()
        );
        let present_wait = device
            .features
            .present_feedback
            .then(|| ash::khr::present_wait::Device::new(&instance.raw, &device.raw));
        Ok(Swapchain {
            loader,
            raw,
            images,
            format: format.format,
            extent,
            present_mode,
            rendered,
            present_wait,
        })
    }

    /// Acquires the next image, signalling `signal` when it may be written.
    pub fn acquire(&self, signal: vk::Semaphore) -> Result<Acquired> {
        // SAFETY: `signal` is unsignalled with no pending operation (its frame's fence was waited).
        match unsafe {
            self.loader
                .acquire_next_image(self.raw, u64::MAX, signal, vk::Fence::null())
        } {
            Ok((index, suboptimal)) => Ok(Acquired::Image { index, suboptimal }),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(result) => Err(Error::Vulkan {
                call: "vkAcquireNextImageKHR",
                result,
            }),
        }
    }

    /// Presents image `index` once its `rendered` semaphore signals. Ok(false): recreate.
    pub fn present(&self, device: &Device, index: u32) -> Result<bool> {
        self.present_with_id(device, index, None)
    }

    /// Whether presents can be waited for (VK_KHR_present_wait): then [`Self::present_with_id`]
    /// tags them and [`Self::shown`] says when one was shown.
    pub fn has_present_wait(&self) -> bool {
        self.present_wait.is_some()
    }

    /// [`Self::present`] with a present id (increasing, nonzero) where present ids are enabled.
    pub fn present_with_id(&self, device: &Device, index: u32, id: Option<u64>) -> Result<bool> {
        let wait = [self.rendered[index as usize]];
        let swapchains = [self.raw];
        let indices = [index];
        let ids = [id.unwrap_or(0)];
        let mut present_id = vk::PresentIdKHR::default().present_ids(&ids);
        let mut info = vk::PresentInfoKHR::default()
            .wait_semaphores(&wait)
            .swapchains(&swapchains)
            .image_indices(&indices);
        if id.is_some() && self.present_wait.is_some() {
            info = info.push_next(&mut present_id);
        }
        // SAFETY: the image was acquired and its rendering submitted with `wait` to signal.
        match unsafe { self.loader.queue_present(device.queue, &info) } {
            Ok(suboptimal) => Ok(!suboptimal),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(false),
            Err(result) => Err(Error::Vulkan {
                call: "vkQueuePresentKHR",
                result,
            }),
        }
    }

    /// Whether the present tagged `id` (or a later one) has been shown, without waiting: polled
    /// each frame, so a display time read from it is late by up to a frame loop's iteration.
    pub fn shown(&self, id: u64) -> bool {
        let Some(wait) = &self.present_wait else {
            return false;
        };
        // SAFETY: a live swapchain; a zero timeout only polls.
        matches!(unsafe { wait.wait_for_present(self.raw, id, 0) }, Ok(()))
    }

    /// Call with the device idle.
    pub fn destroy(self, device: &Device) {
        // SAFETY: the device is idle: no present or acquire is pending on these objects.
        unsafe {
            for s in self.rendered {
                device.raw.destroy_semaphore(s, None);
            }
            self.loader.destroy_swapchain(self.raw, None);
        }
    }
}
