//! `waterfall charts --quick` runs every chart group on a small configuration, so the charts
//! cannot silently rot: every PNG is written, decodes, and is not blank; the summary holds the
//! key numbers.

use waterfall_cli::charts::{ChartsArgs, groups, run};

#[test]
fn quick_charts_are_written_and_readable() {
    let out = std::env::temp_dir().join(format!("waterfall-charts-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    run(&ChartsArgs {
        out: out.clone(),
        quick: true,
        only: None,
        runs: Vec::new(),
    })
    .unwrap();
    for (name, _) in groups() {
        let path = out.join(format!("{name}.png"));
        let img = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .to_rgb8();
        assert!(img.width() >= 800 && img.height() >= 400, "{name}");
        // Not blank: a chart has ink (text, axes, series) on white.
        let dark = img
            .pixels()
            .filter(|p| p.0.iter().all(|&c| c < 100))
            .count();
        assert!(dark > 1000, "{name}: only {dark} dark pixels");
        // More than two colours: the series are drawn.
        let coloured = img
            .pixels()
            .filter(|p| {
                let [r, g, b] = p.0;
                r.max(g).max(b) - r.min(g).min(b) > 60
            })
            .count();
        assert!(coloured > 200, "{name}: only {coloured} coloured pixels");
    }
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    for (name, _) in groups() {
        assert!(
            summary.contains(&format!("## {name}")),
            "{name} missing in summary"
        );
    }
    // The droplet validation numbers are there and finite.
    assert!(summary.contains("droplet validation"));
    assert!(!summary.contains("NaN"), "{summary}");
    std::fs::remove_dir_all(&out).unwrap();
}
