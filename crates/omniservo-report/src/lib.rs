//! Figures and the report: what a researcher looks at instead of reading CSV.
//!
//! A [`Figure`] is data (panels of named series); [`render_svg`] and [`render_png`] draw any
//! figure with plotters and an embedded font, so a fresh machine needs no system library.
//!
//! ```
//! use omniservo_report::{render_svg, Figure, Panel, Series, Style};
//!
//! let decay: Vec<(f64, f64)> = (0..50).map(|k| (k as f64, (-0.1 * k as f64).exp())).collect();
//! let figure = Figure {
//!     name: "decay".into(),
//!     title: "sin φ2 in step 2, eq. (18)".into(),
//!     panels: vec![Panel {
//!         title: "exponential decay".into(),
//!         x_label: "t (s)".into(),
//!         y_label: "sin φ2".into(),
//!         series: vec![Series { name: "k_ω = 0.1".into(), points: decay, color: 0, style: Style::Line }],
//!         ..Panel::default()
//!     }],
//!     columns: 1,
//!     size: (800, 500),
//! };
//! let svg = render_svg(&figure)?;
//! assert!(svg.starts_with("<svg") && svg.contains("sin φ2 in step 2"));
//! # Ok::<(), omniservo_report::RenderError>(())
//! ```

pub mod build;
pub mod compare;
mod figure;
mod font;
pub mod html;
mod render;
pub mod route;
pub mod route_html;
pub mod summary;
pub mod sweep;

pub use figure::{Figure, Glyph, Panel, Rule, Series, Style};
pub use render::{render_png, render_svg, RenderError};
pub use summary::{PoseSummary, RunSummary, Summary};
