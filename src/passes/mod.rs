//! One pass per file, named like its shaders. A pass owns its pipeline, layout and descriptors,
//! records into a command buffer it is given, and states the access it needs of its inputs and
//! outputs; the frame ([`crate::frame`]) places the barriers between passes.

pub mod busy;
pub mod color_convert;
pub mod colorize;
pub mod forward;
pub mod shadow;
pub mod tonemap;
