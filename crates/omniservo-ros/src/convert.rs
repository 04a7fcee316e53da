//! sensor_msgs/Image ↔ grayscale pictures, with every field checked: a driver that sends a
//! wrong size, step or encoding gets its image refused with the reason, never a crash.

use crate::msgs::{CompressedImage, Header, Image, Point, Pose, Quaternion};
use image::GrayImage;
use omniservo::Pose2;
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum ImageError {
    #[error("encoding '{0}' is not supported (mono8, rgb8, bgr8)")]
    Encoding(String),
    #[error("image is {width}×{height}: empty")]
    Empty { width: u32, height: u32 },
    #[error("step {step} is shorter than a row of {width} pixels × {channels} bytes")]
    Step {
        step: u32,
        width: u32,
        channels: u32,
    },
    #[error("data holds {got} bytes, step × height = {want}")]
    Size { got: usize, want: usize },
    #[error("image is {got:?}, the camera's is {want:?}")]
    Dimensions { got: (u32, u32), want: (u32, u32) },
    #[error("compressed format '{0}' is not supported (jpeg, png)")]
    Format(String),
    #[error("cannot decode the {format} image: {reason}")]
    Decode { format: String, reason: String },
}

/// The gray picture in a message (rgb8 and bgr8 are converted with Rec. 601 weights).
pub fn to_gray(msg: &Image) -> Result<GrayImage, ImageError> {
    let channels: u32 = match msg.encoding.as_str() {
        "mono8" | "8UC1" => 1,
        "rgb8" | "bgr8" => 3,
        other => return Err(ImageError::Encoding(other.to_string())),
    };
    let (w, h) = (msg.width, msg.height);
    if w == 0 || h == 0 {
        return Err(ImageError::Empty {
            width: w,
            height: h,
        });
    }
    let row = u64::from(w) * u64::from(channels);
    if u64::from(msg.step) < row {
        return Err(ImageError::Step {
            step: msg.step,
            width: w,
            channels,
        });
    }
    let want = msg.step as usize * h as usize;
    if msg.data.len() != want {
        return Err(ImageError::Size {
            got: msg.data.len(),
            want,
        });
    }
    let (r, b) = if msg.encoding == "bgr8" {
        (2, 0)
    } else {
        (0, 2)
    };
    let mut out = Vec::with_capacity(w as usize * h as usize);
    for y in 0..h as usize {
        let line = &msg.data[y * msg.step as usize..][..row as usize];
        if channels == 1 {
            out.extend_from_slice(line);
        } else {
            out.extend(line.chunks_exact(3).map(|p| luma(p[r], p[1], p[b])));
        }
    }
    Ok(GrayImage::from_raw(w, h, out).expect("w × h bytes"))
}

/// Rec. 601 luma, the weights of OpenCV's `cvtColor` (and so of cv_bridge).
fn luma(r: u8, g: u8, b: u8) -> u8 {
    let v = 0.299 * f32::from(r) + 0.587 * f32::from(g) + 0.114 * f32::from(b);
    v.round() as u8
}

/// A mono8 message of a gray picture.
pub fn from_gray(img: &GrayImage, header: Header) -> Image {
    Image {
        header,
        height: img.height(),
        width: img.width(),
        encoding: "mono8".into(),
        is_bigendian: 0,
        step: img.width(),
        data: img.as_raw().clone(),
    }
}

/// The gray picture in a compressed message: JPEG or PNG, by its `format` field (the codec is
/// the field's last word that names one, so image_transport's "bgr8; jpeg compressed bgr8"
/// reads as JPEG).
pub fn compressed_to_gray(msg: &CompressedImage) -> Result<GrayImage, ImageError> {
    let lower = msg.format.to_ascii_lowercase();
    let format = if lower.contains("png") {
        image::ImageFormat::Png
    } else if lower.contains("jpeg") || lower.contains("jpg") {
        image::ImageFormat::Jpeg
    } else {
        return Err(ImageError::Format(msg.format.clone()));
    };
    let decoded =
        image::load_from_memory_with_format(&msg.data, format).map_err(|e| ImageError::Decode {
            format: msg.format.clone(),
            reason: e.to_string(),
        })?;
    if decoded.width() == 0 || decoded.height() == 0 {
        return Err(ImageError::Empty {
            width: decoded.width(),
            height: decoded.height(),
        });
    }
    Ok(match decoded {
        image::DynamicImage::ImageLuma8(gray) => gray,
        other => {
            let rgb = other.to_rgb8();
            GrayImage::from_fn(rgb.width(), rgb.height(), |x, y| {
                let p = rgb.get_pixel(x, y).0;
                image::Luma([luma(p[0], p[1], p[2])])
            })
        }
    })
}

/// A pose of ours (x right, y forward, φ from forward) as REP 103 spells it in a frame at the
/// same origin: x forward, y left, yaw counter-clockwise (φ itself).
pub fn to_rep103(p: &Pose2) -> Pose {
    Pose {
        position: Point {
            x: p.y,
            y: -p.x,
            z: 0.0,
        },
        orientation: Quaternion::yaw(p.phi),
    }
}

/// The inverse of [`to_rep103`]: a REP 103 pose (odometry) in our axes.
pub fn from_rep103(p: &Pose) -> Pose2 {
    Pose2 {
        x: -p.position.y,
        y: p.position.x,
        phi: p.orientation.to_yaw(),
    }
}
