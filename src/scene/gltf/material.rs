//! Materials: glTF's metallic-roughness material with its base colour, emissive and normal
//! textures, and the texture coordinates each reads (its set, then `KHR_texture_transform`).

use glam::{Vec2, Vec3, Vec4};

use crate::error::Result;
use crate::scene::{Material, UvMap};

use super::Loader;

impl Loader<'_> {
    /// The material as the renderer draws it, its textures decoded (once per image, sRGB-ness
    /// and sampler).
    pub(super) fn material(&mut self, material: &gltf::Material) -> Result<Material> {
        let pbr = material.pbr_metallic_roughness();
        let name = material
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("material {}", material.index().unwrap_or(0)));
        let (mut base_color_uv, mut emissive_uv, mut normal_uv) = Default::default();
        let base_color_texture = match pbr.base_color_texture() {
            Some(info) => {
                base_color_uv = self.uv_map(&name, "baseColorTexture", &info);
                Some(self.texture(&info.texture(), true)?)
            }
            None => None,
        };
        let emissive_texture = match material.emissive_texture() {
            Some(info) => {
                emissive_uv = self.uv_map(&name, "emissiveTexture", &info);
                Some(self.texture(&info.texture(), true)?)
            }
            None => None,
        };
        let (normal_texture, normal_scale) = match material.normal_texture() {
            Some(info) => {
                let transform = info.extension_value("KHR_texture_transform");
                normal_uv = self.parsed_uv_map(&name, "normalTexture", info.tex_coord(), transform);
                (Some(self.texture(&info.texture(), false)?), info.scale())
            }
            None => (None, 1.0),
        };
        let alpha_cutoff = match material.alpha_mode() {
            gltf::material::AlphaMode::Opaque => None,
            gltf::material::AlphaMode::Mask => Some(material.alpha_cutoff().unwrap_or(0.5)),
            gltf::material::AlphaMode::Blend => None,
        };
        let blend = material.alpha_mode() == gltf::material::AlphaMode::Blend;
        let strength = material.emissive_strength().unwrap_or(1.0);
        Ok(Material {
            name,
            base_color_factor: Vec4::from(pbr.base_color_factor()),
            base_color_texture,
            emissive: Vec3::from(material.emissive_factor()) * strength,
            emissive_texture,
            normal_texture,
            normal_scale,
            base_color_uv,
            emissive_uv,
            normal_uv,
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            alpha_cutoff,
            blend,
            double_sided: material.double_sided(),
        })
    }

    /// The coordinates a texture reference reads: its set, then `KHR_texture_transform`.
    fn uv_map(&self, material: &str, what: &str, info: &gltf::texture::Info) -> UvMap {
        let mut map = self.uv_set(material, what, info.tex_coord());
        if let Some(t) = info.texture_transform() {
            map.offset = Vec2::from(t.offset());
            map.rotation = t.rotation();
            map.scale = Vec2::from(t.scale());
            if let Some(set) = t.tex_coord() {
                map.set = self.uv_set(material, what, set).set;
            }
        }
        map
    }

    /// The same from the extension's JSON (the normal texture, whose transform the gltf crate
    /// does not parse): offset, rotation, scale and texCoord, each optional.
    fn parsed_uv_map(
        &self,
        material: &str,
        what: &str,
        tex_coord: u32,
        transform: Option<&serde_json::Value>,
    ) -> UvMap {
        let mut map = self.uv_set(material, what, tex_coord);
        let Some(t) = transform else { return map };
        let pair = |key: &str, default: Vec2| {
            t.get(key)
                .and_then(|v| v.as_array())
                .and_then(|a| {
                    Some(Vec2::new(
                        a.first()?.as_f64()? as f32,
                        a.get(1)?.as_f64()? as f32,
                    ))
                })
                .unwrap_or(default)
        };
        map.offset = pair("offset", Vec2::ZERO);
        map.scale = pair("scale", Vec2::ONE);
        map.rotation = t.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32;
        if let Some(set) = t.get("texCoord").and_then(|v| v.as_u64()) {
            map.set = self.uv_set(material, what, set as u32).set;
        }
        map
    }

    /// TEXCOORD_0 or _1; a higher set is read as TEXCOORD_0 with a warning.
    fn uv_set(&self, material: &str, what: &str, set: u32) -> UvMap {
        if set > 1 {
            log::warn!(
                "{}: material {material}'s {what} uses TEXCOORD_{set}; avance reads TEXCOORD_0 and _1, so it samples TEXCOORD_0",
                self.path.display()
            );
        }
        UvMap {
            set: if set <= 1 { set } else { 0 },
            ..UvMap::default()
        }
    }
}
