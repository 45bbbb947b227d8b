//! Latency from input to display: the lab that measures it in a window ([`lab`], on the
//! viewer's [`crate::viewer::window`]), the model of the presentation path that predicts it
//! ([`model`]), the prediction set beside each measured run ([`predict`]), and what a run records
//! ([`run`]).
//!
//! Display times come from the window's presentation feedback (VK_KHR_present_wait, or
//! Wayland's wp_presentation: [`crate::viewer::presentation`]).

pub mod lab;
pub mod model;
pub mod predict;
pub mod run;

pub use lab::{run, LabReport, Options, Setup};
pub use model::P50P99;
pub use run::Run;
