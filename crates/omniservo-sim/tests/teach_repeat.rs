//! Teach and repeat end to end through rendered images (docs/teach-repeat.md): a 12.5 m
//! route with two turns in the reference room, taught once, written and read back, then
//! repeated forwards, backwards, from off the route at another heading, under noise and
//! dimmer light, and in a changed world; a world whose every texture changed loses the
//! route and stops within the fail-safe's hold.

use omniservo::route::Direction;
use omniservo::Pose2;
use omniservo_route::Route;
use omniservo_sim::repeat::{repeat, RepeatResult, RepeatSetup};
use omniservo_sim::teach::{teach, TeachSetup};
use omniservo_sim::World;
use omniservo_vision::render::{BoxSpec, WorldSpec};
use std::sync::OnceLock;

const WAYPOINTS: [(f64, f64); 4] = [(0.0, -14.0), (0.0, -8.0), (3.0, -8.0), (3.0, -4.0)];

/// The route, taught once for every test, through a round trip on disk.
fn route() -> &'static Route {
    static ROUTE: OnceLock<Route> = OnceLock::new();
    ROUTE.get_or_init(|| {
        let taught = teach(&World::reference(), &WAYPOINTS, &TeachSetup::default()).unwrap();
        let dir = std::env::temp_dir().join(format!("omniservo-route-{}", std::process::id()));
        taught.save(&dir).unwrap();
        let read = Route::load(&dir).unwrap();
        assert_eq!(read, taught, "the route directory round-trips");
        let _ = std::fs::remove_dir_all(&dir);
        read
    })
}

fn run(world: &World, setup: RepeatSetup) -> RepeatResult {
    let r = repeat(route(), world, &setup).unwrap();
    eprintln!(
        "{:?} {:?}: {} {:?} rmse {:.4} max {:.4} final {:.4} m {:.3}°",
        setup.direction,
        setup.start,
        r.outcome,
        r.reason,
        r.cross_track_rmse_m,
        r.cross_track_max_m,
        r.final_position_error_m,
        r.final_heading_error_deg
    );
    r
}

fn assert_close(r: &RepeatResult, rmse: f64, max: f64, end: f64) {
    assert_eq!(r.outcome, "reached", "{:?}", r.reason);
    assert!(r.cross_track_rmse_m < rmse, "RMSE {}", r.cross_track_rmse_m);
    assert!(r.cross_track_max_m < max, "max {}", r.cross_track_max_m);
    assert!(
        r.final_position_error_m < end,
        "final {}",
        r.final_position_error_m
    );
    assert!(
        r.final_heading_error_deg.abs() < 0.2,
        "{}°",
        r.final_heading_error_deg
    );
}

#[test]
fn the_taught_route_has_its_key_images_and_legs() {
    let r = route();
    let f = &r.file;
    assert!((f.length_m - 12.5).abs() < 0.3, "{} m", f.length_m);
    assert_eq!(f.turns, 2);
    assert!(
        f.key_images.len() >= 13,
        "{} key images",
        f.key_images.len()
    );
    assert!(f.legs.iter().all(|l| l.features >= 100), "{:?}", f.legs);
    // The first key image where the drive starts, the last where it stops.
    let taught = r.taught.as_ref().unwrap();
    assert_eq!(f.key_images[0].pose, taught[0].1);
    assert_eq!(f.key_images.last().unwrap().pose, taught.last().unwrap().1);
    let end = taught.last().unwrap().1;
    assert!(
        (end.x - 3.0).abs() < 0.05 && (end.y + 4.0).abs() < 0.05,
        "{end:?}"
    );
}

#[test]
fn forwards_the_robot_keeps_to_the_taught_path_and_ends_on_the_last_key_image() {
    let r = run(&World::reference(), RepeatSetup::default());
    // The end within the centimetre: this route's last leg is 0.33 m, 38 of its 270
    // features have the parallax to be mapped, and the final error moves between 2 and 5 mm
    // with the last bits of the tracker (docs/teach-repeat.md, "Not yet").
    assert_close(&r, 0.005, 0.01, 0.01);
    assert_eq!(r.key_images_passed, route().file.key_images.len() - 1);
}

#[test]
fn backwards_it_drives_the_route_from_its_end_to_its_start() {
    let setup = RepeatSetup {
        direction: Direction::Reverse,
        ..RepeatSetup::default()
    };
    assert_close(&run(&World::reference(), setup), 0.005, 0.01, 0.01);
}

#[test]
fn from_off_the_route_at_another_heading_it_finds_where_it_is_and_joins() {
    let setup = RepeatSetup {
        start: Some(Pose2::from_degrees(0.8, -11.0, 120.0)),
        ..RepeatSetup::default()
    };
    let r = run(&World::reference(), setup);
    // Counted from the first key image passed once within 5 cm of the path, as it believes:
    // the last of the join's settling is in the maximum (3.1 cm), not in the RMSE (5.5 mm).
    assert_close(&r, 0.01, 0.05, 0.005);
    assert!(r.join_error_m.unwrap() < 0.05, "{:?}", r.join_error_m);
}

#[test]
fn under_sensor_noise_and_dimmer_light_it_still_follows() {
    let setup = RepeatSetup {
        image_noise: 2.0,
        illumination: 0.6,
        ..RepeatSetup::default()
    };
    assert_close(&run(&World::reference(), setup), 0.01, 0.02, 0.01);
}

#[test]
fn boxes_moved_and_added_since_teaching_do_not_pull_it_off() {
    let mut spec = WorldSpec::reference();
    // The box nearest the route moved by a metre toward it, and a new one beside the route.
    spec.boxes[1].min[0] -= 1.0;
    spec.boxes[1].max[0] -= 1.0;
    spec.boxes.push(BoxSpec {
        min: [1.0, -11.0, 0.0],
        max: [1.6, -10.0, 1.4],
    });
    let world = World {
        room: spec.room().unwrap(),
        spec,
    };
    assert_close(&run(&world, RepeatSetup::default()), 0.01, 0.02, 0.01);
}

#[test]
fn a_world_it_does_not_recognize_stops_it_within_the_hold() {
    let mut spec = WorldSpec::reference();
    spec.texture_seed = 99;
    let world = World {
        room: spec.room().unwrap(),
        spec,
    };
    let r = run(&world, RepeatSetup::default());
    assert_eq!(r.failure_kind, Some("lost"), "{r:?}");
    // One second of the fail-safe's hold at 0.5 m/s, at most.
    assert!(r.distance_m < 0.6, "{} m", r.distance_m);
}
