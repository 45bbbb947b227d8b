#![deny(unsafe_op_in_unsafe_fn)]
pub mod error;
pub mod vk;
pub mod shaders {
    pub struct Spirv { pub name: &'static str, pub bytes: &'static [u8] }
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
