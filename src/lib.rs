#![deny(unsafe_op_in_unsafe_fn)]
pub mod error;
pub mod vk;
pub mod shaders {
    pub struct Spirv {
        pub name: &'static str,
        pub bytes: &'static [u8],
    }
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
pub mod color;
pub mod frame;
pub mod gpu_scene;
pub mod gpu_types;
pub mod passes;
pub mod report;
pub mod scene;
