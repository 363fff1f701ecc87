//! The spacing field and the quality guarantee with the default options,
//! on every shared case and on awkward geometries drawn the way people
//! draw them (`common::awkward`):
//!
//! - the field is honoured: the triangle count is within [0.85, 1.2] of the
//!   ideal count, the integral of 4 / (sqrt(3) h^2) over the mesh computed
//!   here from the field alone (`Mesh::spacing_field`, queried at Gauss
//!   points of every triangle), and at least 90 % of the edges are within
//!   [0.7, 1.4] x h at their midpoint;
//! - the angle guarantee: no triangle below 30 degrees but those touching
//!   a boundary corner sharper than 60 degrees;
//! - the field does not depend on the order the geometry is given in.
//!
//! `cargo test --release --test field_guarantee -- --nocapture` prints the
//! table of figures.

mod common;

use common::{awkward, shared_case, shared_case_names, verify_mesh_by_design};
use psmesh::quality::{quality_summary, ANGLE_BAR_DEG};
use psmesh::{generate, Geometry, Mesh, Options};

/// The figures of one mesh against its field.
#[derive(Debug)]
struct Figures {
    triangles: usize,
    ideal: f64,
    band: f64,
    min_angle_away: f64,
    below_bar_away: usize,
    mean_radius_ratio: f64,
}

/// Measures `mesh` against the field it keeps.
fn figures(mesh: &Mesh) -> Figures {
    let field = mesh
        .spacing_field
        .as_ref()
        .expect("the mesher keeps its field");
    let node = |n: u32| mesh.nodes[n as usize];
    // Three-point Gauss rule (edge midpoints) of 4 / (sqrt 3 h^2).
    let mut ideal = 0.0;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(node);
        let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
        let mut mean = 0.0;
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let h = field.at_user(0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]));
            mean += 1.0 / (h * h) / 3.0;
        }
        ideal += area * mean * 4.0 / 3f64.sqrt();
    }
    let mut edges = std::collections::HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            edges.insert((u.min(v), u.max(v)));
        }
    }
    let in_band = edges
        .iter()
        .filter(|&&(u, v)| {
            let (p, q) = (node(u), node(v));
            let length = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            let h = field.at_user(0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]));
            (0.7 * h..=1.4 * h).contains(&length)
        })
        .count();
    let summary = quality_summary(mesh, 0);
    Figures {
        triangles: mesh.triangles.len(),
        ideal,
        band: in_band as f64 / edges.len() as f64,
        min_angle_away: summary.min_angle_away_from_sharp_corners_deg,
        below_bar_away: summary.triangles_below_bar_away_from_sharp_corners,
        mean_radius_ratio: summary.mesh.mean_radius_ratio,
    }
}

/// Meshes `geometry` with the default options and checks every bar.
fn check(name: &str, geometry: &Geometry) -> Figures {
    let mesh = generate(geometry, &Options::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    verify_mesh_by_design(&mesh, geometry, name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let f = figures(&mesh);
    println!(
        "{name:>20}: {:>8} triangles, ideal {:>9.0}, ratio {:.3}, band {:.1} %, min angle {:.2} (away from sharp corners), {} below {ANGLE_BAR_DEG}, mean 2r/R {:.4}",
        f.triangles,
        f.ideal,
        f.triangles as f64 / f.ideal,
        100.0 * f.band,
        f.min_angle_away,
        f.below_bar_away,
        f.mean_radius_ratio
    );
    f
}

/// Cases where a bar is not reached yet: (name, triangles below the bar
/// away from sharp corners reached, largest count ratio reached). The test
/// asserts the figure reached, so a regression fails; everything else is
/// held to the bar. Every case reaches the bars now.
const NOT_YET: &[(&str, usize, f64)] = &[];

fn assert_bars(name: &str, f: &Figures) {
    let ratio = f.triangles as f64 / f.ideal;
    let (below, most) = NOT_YET
        .iter()
        .find(|c| c.0 == name)
        .map_or((0, 1.2), |c| (c.1, c.2));
    assert!(
        (0.85..=most).contains(&ratio),
        "{name}: {} triangles for an ideal {:.0} ({ratio:.3})",
        f.triangles,
        f.ideal
    );
    assert!(
        f.band >= 0.90,
        "{name}: {:.1} % of edges in band",
        100.0 * f.band
    );
    assert!(
        f.below_bar_away <= below,
        "{name}: triangles below {ANGLE_BAR_DEG} degrees away from sharp corners (smallest {:.2})",
        f.min_angle_away
    );
}

#[test]
fn every_shared_case_honours_the_field_and_the_angle() {
    let mut failures = Vec::new();
    for name in shared_case_names() {
        if name == "disk.json" {
            continue; // the uniform disk: tests/quality_bar.rs at a million triangles
        }
        let f = check(&name, &shared_case(&name));
        if let Err(e) = std::panic::catch_unwind(|| assert_bars(&name, &f)) {
            failures.push(e);
        }
    }
    if let Some(first) = failures.into_iter().next() {
        std::panic::resume_unwind(first);
    }
}

#[test]
fn every_awkward_case_honours_the_field_and_the_angle() {
    let mut failures = Vec::new();
    for case in awkward::all() {
        let f = check(case.name, &case.geometry);
        if let Err(e) = std::panic::catch_unwind(|| assert_bars(case.name, &f)) {
            failures.push(e);
        }
    }
    if let Some(first) = failures.into_iter().next() {
        std::panic::resume_unwind(first);
    }
}

/// The same geometry with every ring starting at another point and given
/// the other way round (the validation turns it back: outer rings
/// counter-clockwise, inner ones clockwise), and its domains listed in
/// reverse order.
fn reordered(geometry: &Geometry) -> Geometry {
    let mut other = geometry.clone();
    other.domains.reverse();
    for domain in &mut other.domains {
        for ring in &mut domain.rings {
            let n = ring.points.len();
            let shift = 1 + n / 3;
            ring.points.rotate_left(shift % n);
            ring.points.reverse();
            if !ring.curved.is_empty() {
                ring.curved.rotate_left(shift % n);
                // Edge j of the reversed ring is edge n - 2 - j of the ring.
                let old = ring.curved.clone();
                for (j, flag) in ring.curved.iter_mut().enumerate() {
                    *flag = old[(2 * n - 2 - j) % n];
                }
            }
        }
    }
    other
}

/// Every shared case and every awkward case, meshed as given and as
/// [`reordered`]: the field is the same at 1,000 points over the nodes' box
/// to the last bit, and the triangle count within 1 %.
#[test]
fn the_field_does_not_depend_on_the_order_of_the_input() {
    let mut cases: Vec<(String, Geometry)> = shared_case_names()
        .into_iter()
        .map(|n| {
            let g = shared_case(&n);
            (n, g)
        })
        .collect();
    cases.extend(
        awkward::all()
            .into_iter()
            .map(|c| (c.name.to_owned(), c.geometry)),
    );
    let mut failures = Vec::new();
    for (name, geometry) in cases {
        let options = Options::default();
        let a = generate(&geometry, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        let b = generate(&reordered(&geometry), &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (fa, fb) = (a.spacing_field.unwrap(), b.spacing_field.unwrap());
        // 1,000 points over the bounding box of the nodes.
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &a.nodes {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            (z >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut differ, mut worst) = (0, 0.0f64);
        for _ in 0..1000 {
            let x = lo[0] + (hi[0] - lo[0]) * next();
            let y = lo[1] + (hi[1] - lo[1]) * next();
            let (ha, hb) = (fa.at_user(x, y), fb.at_user(x, y));
            if ha.to_bits() != hb.to_bits() {
                differ += 1;
                worst = worst.max((ha - hb).abs() / ha.min(hb));
            }
        }
        let ratio = a.triangles.len() as f64 / b.triangles.len() as f64;
        println!(
            "{name}: field differs at {differ} of 1000 points (by {worst:.2e} at most, relative); {} and {} triangles ({ratio:.4})",
            a.triangles.len(),
            b.triangles.len()
        );
        if differ != 0 || !(0.99..=1.01).contains(&ratio) {
            failures.push(format!(
                "{name}: {differ} points differ, count ratio {ratio}"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_uniform_field_is_its_spacing_exactly() {
    let geometry = shared_case("square.json");
    let mesh = generate(&geometry, &Options::default()).unwrap();
    let wanted = geometry.points[0].spacing;
    assert!(geometry.points.iter().all(|p| p.spacing == wanted));
    assert!(
        mesh.node_spacing.iter().all(|&s| s == wanted),
        "every node's spacing is {wanted}"
    );
    let field = mesh.spacing_field.unwrap();
    assert_eq!(field.at_user(0.123, 0.456), wanted);
}

/// A strip `width` wide and 1.0 long, turned by `turn` radians, spacing
/// 0.02 at its corners.
fn strip(width: f64, turn: f64) -> Geometry {
    let mut g = Geometry::new();
    let (c, s) = (turn.cos(), turn.sin());
    let ids: Vec<u32> = [(0.0, 0.0), (1.0, 0.0), (1.0, width), (0.0, width)]
        .iter()
        .map(|&(x, y)| g.add_point(c * x - s * y, s * x + c * y, 0.02))
        .collect();
    g.add_domain(1).unwrap();
    g.add_ring(1, &ids, None).unwrap();
    g
}

#[test]
fn a_strip_narrower_than_the_spacing_is_meshed_wall_to_wall() {
    for (width, turn) in [
        (0.018, 0.0),
        (0.02, 0.0),
        (0.023, 0.0),
        (0.02, 0.5),
        (0.023, 1.1),
    ] {
        let geometry = strip(width, turn);
        let mesh = generate(&geometry, &Options::default()).unwrap();
        verify_mesh_by_design(&mesh, &geometry, "strip").unwrap();
        let field = mesh.spacing_field.as_ref().unwrap();
        let (c, s) = (turn.cos(), turn.sin());
        let h = field.at_user(c * 0.5 - s * 0.5 * width, s * 0.5 + c * 0.5 * width);
        assert!(width < 1.2 * h, "{width}: the strip is {} x h", width / h);
        // Nodes off the two walls and the two ends, in the strip's frame.
        let off_wall = mesh
            .nodes
            .iter()
            .filter(|p| {
                let (x, y) = (c * p[0] + s * p[1], -s * p[0] + c * p[1]);
                y.abs().min((y - width).abs()) > 1e-9 && x.abs().min((x - 1.0).abs()) > 1e-9
            })
            .count();
        assert_eq!(off_wall, 0, "{width} at {turn}: nodes off the walls");
        let summary = quality_summary(&mesh, 0);
        assert!(
            summary.min_angle_away_from_sharp_corners_deg >= ANGLE_BAR_DEG,
            "{width} at {turn}: smallest angle {:.2}",
            summary.min_angle_away_from_sharp_corners_deg
        );
    }
}
