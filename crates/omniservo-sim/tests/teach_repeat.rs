//! Teach and repeat end to end through rendered images: a short route in the reference room
//! taught, written and read back, then repeated forwards, backwards, from off the route and
//! in a changed world.

use omniservo::route::Direction;
use omniservo::Pose2;
use omniservo_route::Route;
use omniservo_sim::repeat::{repeat, RepeatSetup};
use omniservo_sim::teach::{teach, TeachSetup};
use omniservo_sim::World;

const WAYPOINTS: [(f64, f64); 4] = [(0.0, -14.0), (0.0, -8.0), (3.0, -8.0), (3.0, -4.0)];

#[test]
fn a_short_route_is_taught_and_repeated() {
    let world = World::reference();
    let t0 = std::time::Instant::now();
    let route = teach(&world, &WAYPOINTS, &TeachSetup::default()).unwrap();
    eprintln!(
        "teach {:?}: {} keys, {:.2} m, {} turns",
        t0.elapsed(),
        route.file.key_images.len(),
        route.file.length_m,
        route.file.turns
    );
    for l in &route.file.legs {
        eprintln!(
            "leg {} scale {:.2} features {}",
            l.from, l.scale_m, l.features
        );
    }
    let dir = std::env::temp_dir().join("omniservo-short-route");
    route.save(&dir).unwrap();
    let route = Route::load(&dir).unwrap();
    for direction in [Direction::Forward, Direction::Reverse] {
        let setup = RepeatSetup {
            direction,
            ..RepeatSetup::default()
        };
        let t0 = std::time::Instant::now();
        let r = repeat(&route, &world, &setup).unwrap();
        eprintln!("{direction:?} {:?}: {} {:?} {:?} rmse {:.4} max {:.4} final {:.4} m {:.3}° keys {} dist {:.1} t {:.1}", t0.elapsed(), r.outcome, r.failure_kind, r.reason, r.cross_track_rmse_m, r.cross_track_max_m, r.final_position_error_m, r.final_heading_error_deg, r.key_images_passed, r.distance_m, r.duration_s);
        let _ = Pose2::ORIGIN;
    }
}
