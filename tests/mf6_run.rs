//! The Thiem pumping test run by MODFLOW 6 itself on psmesh's DISV files:
//! the program named by the environment variable `MF6` (MODFLOW 6 6.x).
//! Without `MF6` the test says so on stderr and passes (MODFLOW 6 is not
//! part of the build). Bars: the Voronoi dual within 0.3 % of Thiem's
//! drawdown, one cell per triangle with XT3D within 0.5 %, the well's rate
//! shared by `psmesh::export::point_source_shares` (centred on the well);
//! the figures of the plain angle shares and of the triangle grid without
//! XT3D (its centroids are not K-orthogonal) are printed.

mod common;
mod mf6_support;

use mf6_support::{
    layered_exact, parse_disv, read_heads, relative_errors, thiem, thiem_disk, well_cells,
    write_mf6_layered, write_mf6_thiem, LAYER_BOTM,
};
use psmesh::export::{point_source_shares, write_to, Format, WriteOptions};

/// How the well's rate is shared on the one-cell-per-triangle grid.
#[derive(Clone, Copy)]
enum Wells {
    /// The cell whose centre is the well, or the angle shares ([`well_cells`]).
    FromFile,
    /// `psmesh::export::point_source_shares` at the well's node.
    Centred,
}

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
fn run(
    mf6: &str,
    mesh: &psmesh::Mesh,
    format: Format,
    xt3d: bool,
    wells: Wells,
) -> (usize, f64, f64) {
    let mut bytes = Vec::new();
    let options = WriteOptions {
        top: 10.0,
        botm: 0.0,
        ..WriteOptions::default()
    };
    write_to(mesh, &mut bytes, format, &options).expect("write");
    let text = String::from_utf8(bytes).expect("UTF-8");
    let disv = parse_disv(&text);
    let shares: Vec<(usize, f64)> = match wells {
        Wells::FromFile => well_cells(&disv),
        Wells::Centred => {
            let node = mesh
                .nodes
                .iter()
                .position(|&p| p == [0.0, 0.0])
                .expect("the well is a node") as u32;
            let source = point_source_shares(mesh, node).expect("shares");
            let shares: Vec<(usize, f64)> = source
                .cells
                .iter()
                .map(|&(t, share)| (t as usize, share))
                .collect();
            // Checked on the file: positive shares adding up to 1, around
            // the well, their centre-weighted mean the well.
            let total: f64 = shares.iter().map(|s| s.1).sum();
            assert!((total - 1.0).abs() < 1e-12, "shares add up to {total}");
            let (mut x, mut y) = (0.0, 0.0);
            for &(c, share) in &shares {
                assert!(share > 0.0, "cell {c}: share {share}");
                let well = disv.vertices.iter().position(|&v| v == [0.0, 0.0]);
                assert!(
                    well.is_some_and(|w| disv.cells[c].contains(&w)),
                    "cell {c} is around the well"
                );
                x += share * disv.centres[c][0];
                y += share * disv.centres[c][1];
            }
            assert!(x.hypot(y) < 1e-9, "source centred at ({x}, {y})");
            assert_eq!(
                shares.len(),
                well_cells(&disv).len(),
                "every cell around the well"
            );
            shares
        }
    };
    let dir = tempfile::tempdir().expect("temp dir");
    write_mf6_thiem(dir.path(), &text, xt3d, &shares);
    run_mf6(mf6, dir.path());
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
        (
            "Voronoi dual",
            Format::DisvVoronoi,
            false,
            Wells::FromFile,
            Some(0.003),
        ),
        (
            "one cell per triangle, XT3D",
            Format::Disv,
            true,
            Wells::Centred,
            Some(0.005),
        ),
        (
            "one cell per triangle, XT3D, rate by angle at the well",
            Format::Disv,
            true,
            Wells::FromFile,
            None,
        ),
        (
            "one cell per triangle, no XT3D",
            Format::Disv,
            false,
            Wells::Centred,
            None,
        ),
    ];
    let mut failures = Vec::new();
    for (name, format, xt3d, wells, bar) in runs {
        let (cells, max, mean) = run(&mf6, &mesh, format, xt3d, wells);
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
