//! Textures: each glTF image decoded once to RGBA8 (its size checked from its header against
//! [`MAX_TEXTURE_DIMENSION`] and [`MAX_TEXTURE_BYTES`] before any decode), and glTF's samplers.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::scene::{SamplerDesc, Texture, Wrap};

use super::uri::{percent_decode, read_uri, UriKind};
use super::{Loader, MAX_TEXTURE_BYTES, MAX_TEXTURE_DIMENSION};

impl Loader<'_> {
    /// The index in `scene.textures` of `texture` read as sRGB or linear, decoding its image on
    /// first use.
    pub(super) fn texture(&mut self, texture: &gltf::Texture, srgb: bool) -> Result<usize> {
        let image_index = texture.source().index();
        let sampler = sampler_from(&texture.sampler());
        if let Some(&slot) = self.texture_slots.get(&(image_index, srgb, sampler)) {
            return Ok(slot);
        }
        if !self.images.contains_key(&image_index) {
            let decoded = self.decode_image(&texture.source())?;
            self.images.insert(image_index, decoded);
        }
        let image = &self.images[&image_index];
        let slot = self.scene.textures.len();
        self.scene.textures.push(Texture {
            name: texture
                .source()
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("image {image_index}")),
            width: image.width(),
            height: image.height(),
            pixels: image.as_raw().clone(),
            srgb,
            sampler,
        });
        self.texture_slots
            .insert((image_index, srgb, sampler), slot);
        Ok(slot)
    }

    /// The image's bytes (from a buffer view or a URI), decoded to RGBA8 within the limits its
    /// header allows.
    fn decode_image(&mut self, image: &gltf::Image) -> Result<image::RgbaImage> {
        let (bytes, origin): (Vec<u8>, PathBuf) = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = &self.buffers[view.buffer().index()];
                let end = view.offset() + view.length();
                let bytes = buffer.get(view.offset()..end).ok_or_else(|| {
                    self.error(format!(
                        "image {} lies outside buffer {}",
                        image.index(),
                        view.buffer().index()
                    ))
                })?;
                (
                    bytes.to_vec(),
                    PathBuf::from(format!("{}#images[{}]", self.path.display(), image.index())),
                )
            }
            gltf::image::Source::Uri { uri, .. } => {
                let origin = if uri.starts_with("data:") {
                    PathBuf::from(format!("{}#images[{}]", self.path.display(), image.index()))
                } else {
                    self.base.join(percent_decode(uri))
                };
                (read_uri(uri, self.base, self.path, UriKind::Image)?, origin)
            }
        };
        let (width, height) = self.checked_size(image, &bytes, &origin)?;
        let mut reader = image_reader(&bytes, &origin)?;
        // The decoder is held to what the header said (a body larger than its header is an
        // error, not an allocation).
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(width);
        limits.max_image_height = Some(height);
        limits.max_alloc = Some(u64::from(width) * u64::from(height) * 16 + (1 << 20));
        reader.limits(limits);
        let decoded = reader.decode().map_err(|source| Error::Image {
            path: origin,
            source,
        })?;
        self.decoded_bytes += u64::from(width) * u64::from(height) * 4;
        Ok(decoded.to_rgba8())
    }

    /// The image's size from its header alone, refused (before any decode or allocation) when
    /// an edge exceeds [`MAX_TEXTURE_DIMENSION`] or the scene's images would exceed
    /// [`MAX_TEXTURE_BYTES`].
    fn checked_size(&self, image: &gltf::Image, bytes: &[u8], origin: &Path) -> Result<(u32, u32)> {
        let (width, height) = image_reader(bytes, origin)?
            .into_dimensions()
            .map_err(|source| Error::Image {
                path: origin.to_path_buf(),
                source,
            })?;
        if width > MAX_TEXTURE_DIMENSION || height > MAX_TEXTURE_DIMENSION {
            return Err(self.error(format!(
                "image {} ({}) declares {width}×{height} texels, over the {MAX_TEXTURE_DIMENSION} \
                 a texture edge may have: refused before decoding (resize the image)",
                image.index(),
                origin.display()
            )));
        }
        let bytes_needed = u64::from(width) * u64::from(height) * 4;
        if self.decoded_bytes + bytes_needed > MAX_TEXTURE_BYTES {
            return Err(self.error(format!(
                "image {} ({}) declares {width}×{height} texels: with the images before it, the \
                 scene's textures would take {} MiB, over the {} MiB budget (MAX_TEXTURE_BYTES): \
                 refused before decoding",
                image.index(),
                origin.display(),
                (self.decoded_bytes + bytes_needed) >> 20,
                MAX_TEXTURE_BYTES >> 20
            )));
        }
        Ok((width, height))
    }
}

/// A reader of an encoded image, its format guessed from its first bytes.
fn image_reader<'b>(
    bytes: &'b [u8],
    origin: &Path,
) -> Result<image::ImageReader<std::io::Cursor<&'b [u8]>>> {
    image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|source| Error::Io {
            path: origin.to_path_buf(),
            source,
        })
}

/// The sampler as the renderer creates it.
fn sampler_from(sampler: &gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |mode| match mode {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    // Absent filters: linear with linear mipmaps, the usual reading of "implementation-defined".
    let (min_linear, mipmap_linear) = match sampler.min_filter() {
        Some(MinFilter::Nearest) => (false, None),
        Some(MinFilter::Linear) => (true, None),
        Some(MinFilter::NearestMipmapNearest) => (false, Some(false)),
        Some(MinFilter::LinearMipmapNearest) => (true, Some(false)),
        Some(MinFilter::NearestMipmapLinear) => (false, Some(true)),
        Some(MinFilter::LinearMipmapLinear) | None => (true, Some(true)),
    };
    SamplerDesc {
        mag_linear: sampler.mag_filter() != Some(MagFilter::Nearest),
        min_linear,
        mipmap_linear,
        wrap_u: wrap(sampler.wrap_s()),
        wrap_v: wrap(sampler.wrap_t()),
    }
}
