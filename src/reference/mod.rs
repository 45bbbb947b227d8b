//! Ground truths computed on the CPU, that the GPU's approximations are measured against.

pub mod ao;
pub mod bloom;
pub mod bvh;
pub mod exposure;
pub mod fisheye;
pub mod shadows;
