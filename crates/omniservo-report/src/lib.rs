//! Figures and the report: what a researcher looks at instead of reading CSV.
//!
//! A [`Figure`] is data (panels of named series); [`render`] draws any figure to SVG or PNG
//! with plotters and an embedded font, so a fresh machine needs no system library.

pub mod build;
mod figure;
mod font;
pub mod html;
mod render;
pub mod summary;
pub mod sweep;

pub use figure::{Figure, Glyph, Panel, Rule, Series, Style};
pub use render::{render_png, render_svg, RenderError};
pub use summary::{PoseSummary, RunSummary, Summary};
