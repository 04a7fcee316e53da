//! sensor_msgs/Image ↔ grayscale pictures, with every field checked: a driver that sends a
//! wrong size, step or encoding gets its image refused with the reason, never a crash.

use crate::msgs::{Header, Image};
use image::GrayImage;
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
            out.extend(line.chunks_exact(3).map(|p| {
                let v = 0.299 * f32::from(p[r]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[b]);
                v.round() as u8
            }));
        }
    }
    Ok(GrayImage::from_raw(w, h, out).expect("w × h bytes"))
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
