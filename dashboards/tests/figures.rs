//! Renders every figure to a temporary folder and checks the files: valid PNG (signature,
//! dimensions, decodable) and SVG, and the colours that must be there.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use skillbus_dashboards::figures::{
    self, CURVES_SIZE, FigureError, Grid, Heatmap, LearningCurves, TrajectoryFigure, band_color,
    series_color, viridis,
};
use skillbus_stats::SummaryRow;
use skillbus_wire::msg::{Geometry, Polygon};
use support::{count_near, opaque, over_white, read_png, read_svg};

fn summary(ci: f64) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    for (c, base, width) in [("flat", -3000.0, 1.0), ("chaining", -800.0, 0.5)] {
        for e in 0..100_u64 {
            let x = e as f64;
            rows.push(SummaryRow {
                condition: c.to_owned(),
                episode: e,
                n: 10,
                mean: base + 2000.0 * (1.0 - (-x / 20.0).exp()),
                sd: 300.0,
                ci95: ci * width,
            });
        }
    }
    rows
}

#[test]
fn learning_curves_png_and_svg_with_bands() {
    let dir = tempfile::tempdir().unwrap();
    let fig = LearningCurves::from_summary(&summary(250.0)).title("Pinball (test)");
    let written = figures::save_png_and_svg(&fig, dir.path().join("curves"), CURVES_SIZE).unwrap();
    assert_eq!(
        written,
        vec![dir.path().join("curves.png"), dir.path().join("curves.svg")]
    );
    let img = read_png(&written[0], CURVES_SIZE);
    assert_eq!((img.width, img.height), CURVES_SIZE);
    // Each band covers a large area of its own colour (the legend swatch alone is ~26×14 px).
    for i in 0..2 {
        let band = count_near(&img, over_white(band_color(i)), 3);
        assert!(band > 5_000, "band {i}: only {band} pixels of its colour");
        let line = count_near(&img, opaque(series_color(i)), 10);
        assert!(line > 300, "line {i}: only {line} pixels of its colour");
    }
    let svg = read_svg(&written[1]);
    for text in ["flat", "chaining", "episode", "return", "Pinball (test)"] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
}

#[test]
fn without_confidence_there_is_no_band() {
    // The negative control of the test above: the same curves with no interval.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nobands.png");
    figures::save(
        &LearningCurves::from_summary(&summary(f64::NAN)),
        &path,
        CURVES_SIZE,
    )
    .unwrap();
    let img = read_png(&path, CURVES_SIZE);
    let band = count_near(&img, over_white(band_color(0)), 3);
    assert!(band < 1_000, "{band} band-coloured pixels without a band");
}

#[test]
fn in_memory_rendering_matches_the_file() {
    let fig = LearningCurves::from_summary(&summary(250.0));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.png");
    figures::save(&fig, &path, (400, 300)).unwrap();
    let rgb = figures::to_rgb(&fig, (400, 300)).unwrap();
    assert_eq!(read_png(&path, (400, 300)).rgb, rgb);
    assert!(
        figures::to_svg_string(&fig, (400, 300))
            .unwrap()
            .contains("<svg")
    );
}

#[test]
fn empty_or_unknown_inputs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let fig = LearningCurves::from_summary(&[]);
    let err = figures::save(&fig, dir.path().join("x.png"), CURVES_SIZE).unwrap_err();
    assert!(matches!(err, FigureError::NoData(_)));
    let fig = LearningCurves::from_summary(&summary(1.0));
    let err = figures::save(&fig, dir.path().join("x.pdf"), CURVES_SIZE).unwrap_err();
    assert!(err.to_string().contains("x.pdf"));
    let err = figures::save(&fig, dir.path().join("no/such/dir/x.png"), CURVES_SIZE).unwrap_err();
    assert!(matches!(err, FigureError::Write { .. }), "{err:?}");
}

fn pinball_like() -> Geometry {
    let square = |x: f64, y: f64, s: f64| Polygon {
        points: vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]],
    };
    Geometry {
        polygons: vec![
            Polygon {
                points: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.02], [0.0, 0.02]],
            },
            square(0.35, 0.4, 0.2),
            square(0.6, 0.65, 0.15),
        ],
        circles: vec![
            ("ball".to_owned(), [0.2, 0.9], 0.02),
            ("target".to_owned(), [0.9, 0.2], 0.04),
        ],
        ..Geometry::default()
    }
}

#[test]
fn trajectory_figure_draws_geometry_and_segments() {
    let dir = tempfile::tempdir().unwrap();
    let line = |from: [f64; 2], to: [f64; 2]| -> Vec<[f64; 2]> {
        (0..=50)
            .map(|k| {
                let t = f64::from(k) / 50.0;
                [
                    from[0] + t * (to[0] - from[0]),
                    from[1] + t * (to[1] - from[1]),
                ]
            })
            .collect()
    };
    let segments = vec![
        ("o1".to_owned(), line([0.2, 0.9], [0.2, 0.3])),
        ("o2".to_owned(), line([0.2, 0.3], [0.9, 0.2])),
        ("o1".to_owned(), line([0.9, 0.2], [0.8, 0.1])),
    ];
    let fig = TrajectoryFigure::new(pinball_like(), segments).title("one episode");
    assert_eq!(fig.labels(), ["o1", "o2"]);
    let size = (700, 700);
    let written = figures::save_png_and_svg(&fig, dir.path().join("traj"), size).unwrap();
    let img = read_png(&written[0], size);
    assert!(
        count_near(&img, [150, 150, 165], 2) > 2_000,
        "obstacles are filled"
    );
    assert!(
        count_near(&img, opaque(series_color(0)), 10) > 200,
        "o1 segments"
    );
    assert!(
        count_near(&img, opaque(series_color(1)), 10) > 200,
        "o2 segment"
    );
    let svg = read_svg(&written[1]);
    assert!(svg.contains("target") && svg.contains("ball") && svg.contains("o2"));
}

#[test]
fn heatmaps_from_points_and_functions() {
    let dir = tempfile::tempdir().unwrap();
    // Points concentrated around (0.7, 0.3).
    let points: Vec<[f64; 2]> = (0..2_000)
        .map(|k| {
            let a = f64::from(k) * 2.399_963;
            let r = 0.15 * (f64::from(k) / 2_000.0).sqrt();
            [0.7 + r * a.cos(), 0.3 + r * a.sin()]
        })
        .collect();
    let grid = Grid::density(&points, (0.0, 1.0), (0.0, 1.0), (40, 40)).unwrap();
    let fig = Heatmap::new(grid)
        .title("visited states")
        .axes("x", "y")
        .overlay(pinball_like())
        .y_down(true);
    let size = (800, 640);
    let written = figures::save_png_and_svg(&fig, dir.path().join("density"), size).unwrap();
    let img = read_png(&written[0], size);
    // Most cells are empty (the low end of the scale); the colour bar shows the high end.
    assert!(count_near(&img, opaque(viridis(0.0)), 2) > 50_000);
    assert!(count_near(&img, opaque(viridis(1.0)), 8) > 50);
    let svg = read_svg(&written[1]);
    assert!(svg.contains("density") && svg.contains("visited states"));

    let grid = Grid::from_fn((-1.0, 1.0), (-1.0, 1.0), (60, 60), |x, y| x * x + y * y).unwrap();
    let fig = Heatmap::new(grid).value_label("value").axes("ẋ", "ẏ");
    let path = dir.path().join("fn.png");
    figures::save(&fig, &path, size).unwrap();
    let img = read_png(&path, size);
    assert!(
        count_near(&img, opaque(viridis(0.0)), 8) > 50,
        "the minimum at the centre"
    );
}
