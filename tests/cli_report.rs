//! `run-scenario report` and `run-scenario plot`.

mod common;

use common::{run, scratch};
use std::path::Path;

fn is_png(p: &Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.len() > 10_000 && b.starts_with(&[0x89, b'P', b'N', b'G']))
}

#[test]
fn report_writes_every_figure_and_the_table() {
    let out = scratch("report", "full");
    let o = run(&["report", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for fig in 6..=18 {
        let prefix = format!("fig_6_{fig:02}_");
        let png = std::fs::read_dir(out.join("figures"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with(&prefix)
                    && p.extension().is_some_and(|e| e == "png")
            })
            .unwrap_or_else(|| panic!("no figure 6.{fig}"));
        assert!(is_png(&png), "{}", png.display());
        assert!(png.with_extension("svg").exists());
        assert!(
            md.contains(png.file_name().unwrap().to_str().unwrap()),
            "report.md embeds {}",
            png.display()
        );
    }
    // Every variant of both regulation tasks has a row (the six schemes × two objects, then the
    // classic schemes: four in compress-5mm, three in abs-move), and the sign convention is
    // stated.
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| compress-5mm |") || l.starts_with("| abs-move |"))
            .count(),
        24 + 4 + 3
    );
    assert!(md.contains("compression is negative"));
    // Finding (e): the flutter figure and one spectrum row per alpha0-drift variant.
    let flutter = out.join("figures/alpha0_flutter.png");
    assert!(is_png(&flutter) && flutter.with_extension("svg").exists());
    assert!(md.contains("figures/alpha0_flutter.png"));
    assert!(
        md.contains("| joint-a0-soft-frictionless | 1.00"),
        "the unstable row"
    );
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| joint-a0")
                || l.starts_with("| joint-a1-soft")
                || l.starts_with("| operational-a0"))
            .count(),
        6
    );
}

#[test]
fn plot_draws_a_logged_field_and_names_a_missing_one() {
    let out = scratch("report", "plot");
    let o = run(&[
        "compress-5mm",
        "--variant",
        "joint-a1",
        "--duration",
        "0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = out.join("compress-5mm/joint-a1.mcap");
    let stem = out.join("fx");
    let o = run(&[
        "plot",
        log.to_str().unwrap(),
        "/object/wrench.internal_planar.f_x",
        "--out",
        stem.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(is_png(&stem.with_extension("png")));
    let o = run(&[
        "plot",
        log.to_str().unwrap(),
        "/object/wrench.no_such_field",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no_such_field"));
}
