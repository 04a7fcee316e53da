//! Pictures: omnidirectional images rendered from a textured 3D room through any camera
//! model, and the exact image motion of any pixel between two poses (the ground truth for
//! trackers); feature detection, tracking, wide-baseline matching, and the image front end
//! that turns pictures into the loop's bearing triplets.
//!
//! A picture of the reference room through the `hyper` camera, and where one of its pixels
//! moves when the robot drives 10 cm forward:
//!
//! ```
//! use nalgebra::Point2;
//! use omniservo::{CameraPreset, Pose2};
//! use omniservo_vision::{RenderedScene, Renderer, Room3};
//!
//! let renderer = Renderer::new(RenderedScene {
//!     room: Room3::default(),
//!     camera: CameraPreset::Hyper.camera().into(),
//!     camera_height: 1.0,
//! });
//! let here = Pose2::from_degrees(0.0, -8.0, 0.0);
//! let image = renderer.render(&here);
//! assert_eq!(image.dimensions(), (1024, 768));
//! assert_eq!(image.get_pixel(0, 0).0, [0]); // outside the mirror: black
//!
//! let ahead = Pose2::from_degrees(0.0, -7.9, 0.0);
//! let pixel = Point2::new(512.0, 384.0 + 200.0); // a point on the robot's forward side
//! let moved = renderer.motion(&here, &ahead, &pixel).expect("still in view");
//! assert!((moved - pixel).norm() < 10.0);
//! ```

pub mod centre;
pub mod cpu;
pub mod features;
pub mod frontend;
pub mod render;
pub mod track;

pub use render::{RenderedScene, Renderer, Room3};
