//! The plots write real PNG and SVG files with text (the embedded font is registered).

use shadelab_report::plots::{self, Histogram, LineChart, Mark, Series};

#[test]
fn plots_write_png_and_svg() {
    let dir = std::env::temp_dir().join(format!("shadelab-plots-{}", std::process::id()));
    let chart = LineChart {
        title: "sweep".into(),
        x_label: "N".into(),
        y_label: "error".into(),
        series: vec![
            Series::new(
                "measured",
                (3..40).map(|n| (n as f64, 1.0 / (n * n) as f64)).collect(),
                Mark::Points,
            ),
            Series::new(
                "closed form",
                (3..40).map(|n| (n as f64, 1.0 / (n * n) as f64)).collect(),
                Mark::Line,
            ),
        ],
        vlines: vec![10.0],
        log_x: true,
        log_y: true,
        x_ticks: vec![3.0, 5.0, 10.0, 20.0, 39.0],
        legend: plots::LegendAt::LowerLeft,
        y_range: None,
    };
    let written = plots::line_chart(&dir.join("sweep"), &chart).unwrap();
    assert_eq!(written.len(), 2);
    let svg = std::fs::read_to_string(&written[1]).unwrap();
    assert!(svg.contains("closed form"), "legend text in the SVG");
    // Ticks where the data are, labelled without trailing zeros.
    for tick in ["3", "5", "39"] {
        assert!(
            svg.contains(&format!(">\n{tick}\n<")) || svg.contains(&format!(">{tick}<")),
            "tick {tick}"
        );
    }
    assert!(!svg.contains("10.0"), "no trailing zeros");
    let map = plots::SignedMap {
        title: "signed".into(),
        quantity: "value".into(),
        width: 4,
        height: 3,
        values: &[
            -1.0,
            0.0,
            0.5,
            f32::NAN,
            1.0,
            -0.5,
            0.0,
            0.25,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
    };
    let span = plots::signed_map_png(&dir.join("signed.png"), &map).unwrap();
    assert_eq!(span, 1.0);
    let h = Histogram {
        title: "spread".into(),
        x_label: "deg".into(),
        values: vec![1.0, 2.0, 2.5, 9.0],
        bins: 4,
    };
    plots::histogram(&dir.join("hist"), &h).unwrap();
    plots::bar_chart(
        &dir.join("bars"),
        "schemes",
        "rad",
        &[("uniform".into(), 0.1), ("max".into(), 0.01)],
    )
    .unwrap();
    let (lo, hi) = plots::heatmap_png(
        &dir.join("heat.png"),
        4,
        2,
        &[0.0, 1.0, f32::NAN, 2.0, 0.0, 0.0, 0.0, 0.0],
        None,
    )
    .unwrap();
    assert_eq!((lo, hi), (0.0, 2.0));
    assert!(dir.join("heat.png").metadata().unwrap().len() > 0);
    if std::env::var_os("KEEP_PLOTS").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn bin_counts_every_finite_sample_once() {
    let (lo, w, counts) = plots::bin(&[0.0, 0.5, 1.0, f64::NAN, 0.25], 2);
    assert_eq!(lo, 0.0);
    assert_eq!(w, 0.5);
    assert_eq!(counts, vec![2, 2]);
}
