//! Ground truths computed on the CPU, that the GPU's approximations are measured against.

pub mod bvh;
pub mod shadows;
