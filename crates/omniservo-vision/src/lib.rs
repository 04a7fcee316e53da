//! Pictures: omnidirectional images rendered from a textured 3D room through any camera
//! model, and the exact image motion of any pixel between two poses (the ground truth for
//! trackers). Feature detection, tracking and matching will live here too.

pub mod features;
pub mod frontend;
pub mod render;
pub mod track;

pub use render::{RenderedScene, Renderer, Room3};
