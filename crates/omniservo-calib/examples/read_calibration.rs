//! A calibration file another tool wrote, read into its camera model: what it is, and the
//! bearing of a pixel through it.
//!
//! ```sh
//! cargo run --release -p omniservo-calib --example read_calibration -- FILE [PIXEL_U PIXEL_V]
//! ```

use nalgebra::Point2;
use omniservo::Bearing;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let Some(file) = args.next() else {
        eprintln!("usage: read_calibration FILE [PIXEL_U PIXEL_V]");
        std::process::exit(2);
    };
    let calibration = omniservo_calib::load_named(file.as_ref(), None)?;
    let camera = &calibration.camera;
    let (w, h) = camera.size();
    println!("{}: {} × {} pixels", calibration.format.describe(), w, h);
    let u = args.next().map_or(Ok(f64::from(w) * 0.75), |s| s.parse())?;
    let v = args.next().map_or(Ok(f64::from(h) * 0.5), |s| s.parse())?;
    let pixel = Point2::new(u, v);
    match Bearing::from_pixel(camera, &pixel) {
        Some(b) => println!("pixel ({u}, {v}): bearing {:.3}°", b.radians().to_degrees()),
        None => println!("pixel ({u}, {v}): no ray (outside the model's image)"),
    }
    Ok(())
}
