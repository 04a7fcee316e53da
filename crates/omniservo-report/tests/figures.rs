//! Figures carry what they claim: PNG size and drawn text, SVG structure, labels and names.

use omniservo::Pose2;
use omniservo_report::build::Context;
use omniservo_report::{build, render_png, render_svg};
use omniservo_sim::{run, Config, LawKind, RunResult};

/// What the figures read of a configuration.
fn ctx(c: &Config) -> Context {
    Context {
        law: c.robot.law,
        tau: c.robot.paper.tau,
        threshold: c.robot.paper.threshold,
    }
}

fn short_run() -> (RunResult, Config) {
    let mut c = Config::default();
    c.robot.paper.tau = 30.0;
    c.sim.dt = 0.05;
    (run(&c, Pose2::from_degrees(5.0, -5.0, 45.0)), c)
}

fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("the SVG parses as XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.tag_name().name() == "text")
        .map(|n| {
            let s: String = n
                .descendants()
                .filter(|d| d.is_text())
                .filter_map(|d| d.text())
                .collect();
            s.trim().to_string()
        })
        .collect()
}

#[test]
fn every_figure_renders_to_svg_with_its_labels_and_series_names() {
    let (r, c) = short_run();
    let figs = build::all(std::slice::from_ref(&r), &ctx(&c));
    let names: Vec<&str> = figs.iter().map(|f| f.name.as_str()).collect();
    for want in [
        "paths",
        "states",
        "outputs",
        "velocities_1",
        "tensor_1",
        "det_1",
        "image_1",
    ] {
        assert!(names.contains(&want), "{names:?}");
    }
    for fig in &figs {
        let t = texts(&render_svg(fig).unwrap());
        assert!(
            t.iter().any(|s| s == &fig.title),
            "{}: no title in {t:?}",
            fig.name
        );
        for p in &fig.panels {
            assert!(
                t.iter().any(|s| s == &p.x_label),
                "{}: no '{}'",
                fig.name,
                p.x_label
            );
            assert!(
                t.iter().any(|s| s == &p.y_label),
                "{}: no '{}'",
                fig.name,
                p.y_label
            );
            for s in p.series.iter().filter(|s| !s.name.is_empty()) {
                assert!(
                    t.iter().any(|x| x == &s.name),
                    "{}: no series '{}'",
                    fig.name,
                    s.name
                );
            }
        }
    }
}

#[test]
fn velocity_figure_marks_the_switch_and_the_step_change() {
    let (r, c) = short_run();
    let fig = build::velocities(&r, &ctx(&c), 0);
    let t = texts(&render_svg(&fig).unwrap());
    assert!(r.switch_time.is_some());
    assert!(t.iter().any(|s| s.contains("bounded law")), "{t:?}");
    assert!(t.iter().any(|s| s.contains("step 2")), "{t:?}");
}

#[test]
fn png_has_the_figure_size_and_drawn_text() {
    let (r, c) = short_run();
    let fig = build::paths(std::slice::from_ref(&r), &ctx(&c));
    let path = std::env::temp_dir().join(format!("omniservo-fig-{}.png", std::process::id()));
    render_png(&fig, &path).unwrap();
    let img = image::open(&path).unwrap().to_rgb8();
    let _ = std::fs::remove_file(&path);
    assert_eq!(img.dimensions(), fig.size);
    let dark = |y0: u32, y1: u32| {
        (y0..y1)
            .flat_map(|y| (0..img.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 100))
            .count()
    };
    // The title band holds glyphs (dark pixels) and the whole image is far from blank.
    assert!(dark(0, 30) > 100, "no title text drawn");
    let non_white = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    assert!(non_white > (img.width() * img.height() / 50) as usize);
    // The run's colour (first palette entry) is drawn.
    assert!(img.pixels().any(|p| p.0 == [0, 114, 178]));
}

#[test]
fn image_points_figure_spans_the_image_with_rows_downward() {
    let (r, c) = short_run();
    let fig = build::image_points(&r, &ctx(&c), 0);
    let p = &fig.panels[0];
    assert!(p.y_down);
    assert_eq!(p.x_range, Some((0.0, 1024.0)));
    let initial = p.series.iter().find(|s| s.name == "initial").unwrap();
    assert_eq!(
        initial.points.len(),
        r.image.initial.iter().flatten().count()
    );
}

#[test]
fn the_paper_law_figures_cite_the_paper_and_the_robust_law_figures_do_not() {
    let (r, c) = short_run();
    let paper = build::all(std::slice::from_ref(&r), &ctx(&c));
    let velocities = paper.iter().find(|f| f.name == "velocities_1").unwrap();
    assert!(
        velocities.title.contains("cf. Fig. 5b"),
        "{}",
        velocities.title
    );
    assert!(
        velocities.title.contains("φ1 known"),
        "{}",
        velocities.title
    );

    let mut robust = c.clone();
    robust.robot.law = LawKind::Robust;
    let r = run(&robust, Pose2::from_degrees(5.0, -5.0, 45.0));
    for fig in build::all(std::slice::from_ref(&r), &ctx(&robust)) {
        assert!(!fig.title.contains("cf. Fig."), "{}", fig.title);
        assert!(!fig.title.contains("φ1"), "{}", fig.title);
        for s in fig.panels.iter().flat_map(|p| &p.series) {
            assert!(!s.name.contains("φ1"), "{}: series '{}'", fig.name, s.name);
        }
    }
}
