//! Determinism (issue 2): the same input twice gives bitwise-identical
//! output; the input translated by (5e5, 4.2e6) (UTM-sized coordinates) gives
//! the same connectivity and coordinates equal to the translated ones within
//! 1e-6 x the node spacing.

mod common;

use common::*;
use psmesh::{Geometry, Mesh, Report, StageTimes};

const SHIFT: [f64; 2] = [5e5, 4.2e6];

fn cases() -> Vec<Geometry> {
    vec![
        shared_case("square.json"),
        shared_case("concave_slots.json"),
        data_case("square_with_square_hole.json"),
    ]
}

/// The report without its stage times (wall-clock, never reproducible).
fn counts(report: &Report) -> Report {
    Report {
        times: StageTimes::default(),
        ..report.clone()
    }
}

/// First difference between two meshes, comparing every f64 by its bits.
fn bitwise_difference(a: &Mesh, b: &Mesh) -> Option<String> {
    if let Some(difference) = connectivity_difference(a, b) {
        return Some(difference);
    }
    let bits = |p: &[f64; 2]| p.map(f64::to_bits);
    if let Some(n) = (0..a.nodes.len()).find(|&n| bits(&a.nodes[n]) != bits(&b.nodes[n])) {
        return Some(format!("node {n}: {:?} vs {:?}", a.nodes[n], b.nodes[n]));
    }
    let spacing_bits = |m: &Mesh| {
        m.node_spacing
            .iter()
            .map(|s| s.to_bits())
            .collect::<Vec<_>>()
    };
    if spacing_bits(a) != spacing_bits(b) {
        return Some("node_spacing differs".into());
    }
    (counts(&a.report) != counts(&b.report)).then(|| {
        format!(
            "reports differ: {:?} vs {:?}",
            counts(&a.report),
            counts(&b.report)
        )
    })
}

fn translated(geometry: &Geometry) -> Geometry {
    let mut moved = geometry.clone();
    for p in &mut moved.points {
        p.x += SHIFT[0];
        p.y += SHIFT[1];
    }
    moved
}

#[test]
fn same_input_twice_gives_bitwise_identical_mesh() {
    for geometry in cases() {
        let first = mesh_default(&geometry);
        let second = mesh_default(&geometry);
        if let Some(why) = bitwise_difference(&first, &second) {
            panic!("{}: two runs differ: {why}", geometry.name);
        }
    }
}

/// The options each translated case is meshed with: the paper's direct
/// method (the default quality method has a test of its own below).
/// Translation rounds the input coordinates, so connectivity can only
/// survive it where no decision of the mesher is an exact tie. The square with its square hole is a
/// lattice: its equidistributed boundary points (steps of L / n) make
/// exactly cocircular quadruples whose incircle tests the rounding of the
/// translation tips one way or the other, so it is checked with the paper's
/// halving, whose dyadic steps stay a lattice in either frame.
fn translation_options(geometry: &Geometry) -> psmesh::Options {
    let boundary_method = if geometry.name == "square_with_square_hole" {
        psmesh::BoundaryMethod::Halving
    } else {
        psmesh::BoundaryMethod::Equidistributed
    };
    psmesh::Options {
        method: psmesh::InteriorMethod::Direct,
        boundary_method,
        ..psmesh::Options::default()
    }
}

/// The quality method places points on a near-equilateral lattice, full of
/// nearly cocircular quadruples whose exact incircle sign follows the
/// rounding of the local frame (about 1e-10 here), so a translated input may
/// take a different diagonal and then different points. Its translated mesh
/// must still be valid and of the same size within 1 %. The square with
/// its square hole is again checked with the paper's halving on the
/// boundary (see [`translation_options`]): with equidistributed points its
/// lattice of exact ties tips with the last bit of every boundary point.
#[test]
fn translated_input_with_the_quality_method_gives_a_valid_mesh_of_the_same_size() {
    assert_eq!(
        psmesh::Options::default().method,
        psmesh::InteriorMethod::Quality
    );
    for geometry in cases() {
        let options = psmesh::Options {
            boundary_method: translation_options(&geometry).boundary_method,
            ..psmesh::Options::default()
        };
        let here = psmesh::generate(&geometry, &options).unwrap();
        let far = psmesh::generate(&translated(&geometry), &options).unwrap();
        let (a, b) = (here.triangles.len() as f64, far.triangles.len() as f64);
        assert!(
            (a - b).abs() <= 0.01 * a,
            "{}: {a} vs {b} triangles",
            geometry.name
        );
        if let Err(text) = verify_mesh(&far, &translated(&geometry)) {
            panic!("{text}");
        }
    }
}

#[test]
fn translated_input_gives_same_connectivity_and_translated_nodes() {
    for geometry in cases() {
        let options = translation_options(&geometry);
        let here = psmesh::generate(&geometry, &options).unwrap();
        let far = psmesh::generate(&translated(&geometry), &options).unwrap();
        if let Some(why) = connectivity_difference(&here, &far) {
            panic!("{}: translated by {SHIFT:?}: {why}", geometry.name);
        }
        let mut worst = 0.0f64;
        for (n, (p, q)) in here.nodes.iter().zip(&far.nodes).enumerate() {
            let error = (q[0] - (p[0] + SHIFT[0]))
                .abs()
                .max((q[1] - (p[1] + SHIFT[1])).abs());
            let relative = error / here.node_spacing[n];
            worst = worst.max(relative);
            assert!(
                relative <= 1e-6,
                "{}: node {n}: {p:?} translated is {q:?}, off by {error:e} = {relative:e} x spacing",
                geometry.name
            );
            let spacing_error =
                (far.node_spacing[n] - here.node_spacing[n]).abs() / here.node_spacing[n];
            assert!(
                spacing_error <= 1e-6,
                "{}: node {n}: spacing {} vs {}",
                geometry.name,
                here.node_spacing[n],
                far.node_spacing[n]
            );
        }
        println!(
            "{}: translated mesh: worst node offset {worst:e} x spacing",
            geometry.name
        );
        // The translated mesh must itself be a valid mesh of the translated input.
        if let Err(text) = verify_mesh(&far, &translated(&geometry)) {
            panic!("{text}");
        }
    }
}
