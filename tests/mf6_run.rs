//! The Thiem pumping test run by MODFLOW 6 itself on psmesh's DISV files:
//! the program named by the environment variable `MF6` (MODFLOW 6 6.x).
//! Without `MF6` the test says so on stderr and passes (MODFLOW 6 is not
//! part of the build). Bars: the Voronoi dual within 0.3 % of Thiem's
//! drawdown, one cell per triangle with XT3D within 0.5 %; without XT3D the
//! triangle grid's figures are printed (its centroids are not K-orthogonal).

mod common;
mod mf6_support;

use mf6_support::{
    layered_exact, parse_disv, read_heads, relative_errors, thiem, thiem_disk, write_mf6_layered,
    write_mf6_thiem, LAYER_BOTM,
};
use psmesh::export::{write_to, Format, WriteOptions};

/// Runs `mf6` in `dir`; panics with its listing when it does not end normally.
fn run_mf6(mf6: &str, dir: &std::path::Path) {
    let output = std::process::Command::new(mf6)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("running {mf6}: {e}"));
    let listing = std::fs::read_to_string(dir.join("mfsim.lst")).unwrap_or_default();
    assert!(
        output.status.success() && listing.contains("Normal termination"),
        "{mf6} failed ({:?}):\n{}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        listing
            .lines()
            .rev()
            .take(30)
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// Runs MODFLOW 6 on the Thiem test; returns (cells, max, mean) relative drawdown error.
fn run(mf6: &str, mesh: &psmesh::Mesh, format: Format, xt3d: bool) -> (usize, f64, f64) {
    let mut bytes = Vec::new();
    let options = WriteOptions {
        top: 10.0,
        botm: 0.0,
        ..WriteOptions::default()
    };
    write_to(mesh, &mut bytes, format, &options).expect("write");
    let text = String::from_utf8(bytes).expect("UTF-8");
    let dir = tempfile::tempdir().expect("temp dir");
    write_mf6_thiem(dir.path(), &text, xt3d);
    run_mf6(mf6, dir.path());
    let disv = parse_disv(&text);
    let heads = read_heads(&dir.path().join("model.hds"));
    assert_eq!(heads[0].len(), disv.cells.len(), "one head per cell");
    let drawdown: Vec<f64> = heads[0].iter().map(|h| -h).collect();
    let (max, mean, _) = relative_errors(&disv.centres, &drawdown, thiem);
    (disv.cells.len(), max, mean)
}

#[test]
fn modflow_6_on_the_thiem_disk() {
    let Ok(mf6) = std::env::var("MF6") else {
        eprintln!(
            "\n*** mf6_run: MF6 is not set, so MODFLOW 6 was NOT run. Set MF6 to the path of \
             the mf6 program to run the Thiem test with MODFLOW 6 itself. ***\n"
        );
        return;
    };
    let mesh = common::mesh_default(&thiem_disk());
    let runs = [
        ("Voronoi dual", Format::DisvVoronoi, false, Some(0.003)),
        (
            "one cell per triangle, XT3D",
            Format::Disv,
            true,
            Some(0.005),
        ),
        ("one cell per triangle, no XT3D", Format::Disv, false, None),
    ];
    let mut failures = Vec::new();
    for (name, format, xt3d, bar) in runs {
        let (cells, max, mean) = run(&mf6, &mesh, format, xt3d);
        println!(
            "MODFLOW 6, {name}: {cells} cells, max relative drawdown error {:.3} %, mean {:.3} %",
            100.0 * max,
            100.0 * mean
        );
        if let Some(bar) = bar {
            if max > bar {
                failures.push(format!("{name}: {max} > {bar}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn modflow_6_on_the_layered_thiem_disk() {
    let Ok(mf6) = std::env::var("MF6") else {
        eprintln!(
            "\n*** mf6_run: MF6 is not set, so MODFLOW 6 was NOT run on the layered Thiem test. ***\n"
        );
        return;
    };
    let mesh = common::mesh_default(&thiem_disk());
    let options = WriteOptions {
        top: 0.0,
        layer_botm: LAYER_BOTM.to_vec(),
        ..WriteOptions::default()
    };
    let mut bytes = Vec::new();
    write_to(&mesh, &mut bytes, Format::DisvVoronoi, &options).expect("write");
    let text = String::from_utf8(bytes).expect("UTF-8");
    let dir = tempfile::tempdir().expect("temp dir");
    write_mf6_layered(dir.path(), &text);
    run_mf6(&mf6, dir.path());
    let disv = parse_disv(&text);
    let heads = read_heads(&dir.path().join("model.hds"));
    assert_eq!(heads.len(), 3, "three layers of heads");
    for (layer, name) in [(0, "upper aquifer"), (2, "lower aquifer (pumped)")] {
        let drawdown: Vec<f64> = heads[layer].iter().map(|h| -h).collect();
        let (max, mean, _) = relative_errors(&disv.centres, &drawdown, |r| layered_exact(layer, r));
        println!(
            "MODFLOW 6, three layers, Voronoi dual, {name}: {} cells, max relative drawdown error {:.3} %, mean {:.3} %",
            disv.cells.len(),
            100.0 * max,
            100.0 * mean
        );
        assert!(max <= 0.005, "{name}: {max}");
    }
}

#[test]
fn modflow_6_on_the_layered_thiem_disk_with_elevations_by_domain() {
    use mf6_support::{thiem_disk_two_domains, two_domain_elevations};
    let Ok(mf6) = std::env::var("MF6") else {
        eprintln!(
            "\n*** mf6_run: MF6 is not set, so MODFLOW 6 was NOT run on the layered Thiem test \
             with elevations by domain. ***\n"
        );
        return;
    };
    let mesh = common::mesh_default(&thiem_disk_two_domains());
    let mut bytes = Vec::new();
    write_to(
        &mesh,
        &mut bytes,
        Format::DisvVoronoi,
        &two_domain_elevations(),
    )
    .expect("write");
    let text = String::from_utf8(bytes).expect("UTF-8");
    assert!(text.contains("  TOP\n    INTERNAL\n"), "TOP per cell");
    let dir = tempfile::tempdir().expect("temp dir");
    write_mf6_layered(dir.path(), &text);
    run_mf6(&mf6, dir.path());
    let disv = parse_disv(&text);
    let heads = read_heads(&dir.path().join("model.hds"));
    assert_eq!(heads.len(), 3, "three layers of heads");
    for (layer, name) in [(0, "upper aquifer"), (2, "lower aquifer (pumped)")] {
        let drawdown: Vec<f64> = heads[layer].iter().map(|h| -h).collect();
        let (max, mean, _) = relative_errors(&disv.centres, &drawdown, |r| layered_exact(layer, r));
        println!(
            "MODFLOW 6, three layers, two domains 3 m apart, Voronoi dual, {name}: {} cells, max relative drawdown error {:.3} %, mean {:.3} %",
            disv.cells.len(),
            100.0 * max,
            100.0 * mean
        );
        assert!(max <= 0.005, "{name}: {max}");
    }
}
