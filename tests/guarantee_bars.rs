//! The quality guarantee above its default bar (`Options::min_angle` up to
//! 34 degrees).
//!
//! - The three `ratio_*` shared cases at 34 degrees: valid meshes, no
//!   triangle below 34 degrees away from sharp corners in the user's
//!   frame, and the report's count left below the bar the same as the
//!   test's; ratio_nested moved to (5e6, -5e6) too.
//! - The first 40 random nested geometries (`common::nested::nested_stars`
//!   0 to 19, straight and curved interfaces, spacing ratios 1 to 1000) at
//!   32, 33 and 34 degrees: each meets its bar away from sharp corners
//!   with a valid mesh; a geometry that ran out of the guarantee's budget
//!   would have to say so with its error (never a silent stop), and fails
//!   the test. Before the guarantee moved a bad triangle's free corners
//!   ahead of inserting a point, 1, 6 and 16 of these 40 ran out at 32, 33
//!   and 34 degrees (a point inserted among the good triangles the
//!   optimisation leaves makes a fan near 30 degrees, which asks for
//!   more). Further on the guarantee runs out on three of the first 300
//!   at 34 degrees (cases 23, 99 and 147 curved), none at 32 or 33; at 34
//!   degrees five (cases 91 and 109 straight, 47, 131 and 135 curved: 7,
//!   2, 50, 14 and 5 triangles, the smallest at 12.2 degrees) and at 33
//!   degrees one (case 91 straight: 2 triangles, at 27.9) mesh with
//!   triangles left below the bar, which the report counts (`budget_study`
//!   lists them). Before the smoothing swept tables of 4,096 to 16,384
//!   nodes in blocks of 2,048 (one block of the whole table), 147 met the
//!   bar and 47 kept 15 triangles, the smallest at 13.2 degrees; the rest
//!   was as now. Before a frontal point was placed for the mean spacing of its
//!   triangle's corners (`frontal::APEX_WEIGHT`) these were, at 34
//!   degrees, one out of budget (23 curved) and three with triangles left
//!   (91 straight, 131 and 147 curved: 3, 73 and 56, the smallest at 4.7
//!   degrees), none at 33; while the frontal queue took the exact size
//!   order, 91, 99 and 131, with 1, 13 and 3 triangles. While the
//!   guarantee tried a bad triangle's centroid beside a segment left
//!   unsplit, 6 ran out at 34 degrees and 1 at 33,
//!   and at 33 cases 71 straight and 99 curved cascaded beside an
//!   interface and left triangles.

mod common;

use common::{shared_case, verify_mesh_with};
use psmesh::{generate, Geometry, Mesh, MeshError, Options};

/// Triangles below `bar` degrees that the quality report does not excuse,
/// and the smallest angle of those it does not excuse; the report's own
/// count of what is left below the bar must be the same (it is measured in
/// the user's frame, as this is).
fn below_bar_away(mesh: &Mesh, bar: f64) -> (usize, f64) {
    let (below, smallest) = common::below_bar_away(mesh, bar);
    assert_eq!(
        mesh.report.guarantee_left, below,
        "{bar} degrees: the report's count left below the bar, smallest {smallest:.12}"
    );
    (below, smallest)
}

fn at(bar: f64) -> Options {
    Options {
        min_angle: bar,
        ..Options::default()
    }
}

#[test]
fn the_ratio_cases_keep_34_degrees_away_from_sharp_corners() {
    for name in ["ratio_holes", "ratio_nested", "ratio_ortho"] {
        let geometry = shared_case(&format!("{name}.json"));
        let mesh = generate(&geometry, &at(34.0)).unwrap_or_else(|e| panic!("{name}: {e}"));
        verify_mesh_with(&mesh, &geometry, false).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (below, smallest) = below_bar_away(&mesh, 34.0);
        assert_eq!(below, 0, "{name}: smallest angle away {smallest:.12}");
    }
}

/// The change to the user's frame rounds every node to the user's doubles,
/// which far from the origin are coarser than the local grid (an ulp of
/// 5e6 is 2,600 cells of a 100-unit box): the guarantee refines that far
/// above the bar, so no angle it left at the bar comes out below it.
/// ratio_nested lies near (-2.5e5, 3.3e5) with spacings down to 7.1e-6;
/// before the margin covered the user's rounding, two of its triangles
/// came out at 33.99997 degrees at a bar of 34, and the report said none.
/// The same case moved to (5e6, -5e6) as well.
#[test]
fn rounding_to_the_users_frame_keeps_the_bar_far_from_the_origin() {
    let geometry = shared_case("ratio_nested.json");
    let mut far = geometry.clone();
    for p in &mut far.points {
        p.x += 5.0e6;
        p.y -= 5.0e6;
    }
    for (label, g) in [("as given", &geometry), ("moved to (5e6, -5e6)", &far)] {
        let mesh = generate(g, &at(34.0)).unwrap_or_else(|e| panic!("{label}: {e}"));
        verify_mesh_with(&mesh, g, false).unwrap_or_else(|e| panic!("{label}: {e}"));
        let (below, smallest) = below_bar_away(&mesh, 34.0);
        assert_eq!(below, 0, "{label}: smallest angle away {smallest:.12}");
    }
}

/// Meshes `geometry` at `bar`: true when it met the bar, false when the
/// guarantee's budget ended it; anything else fails the test.
fn meets_or_says_so(geometry: &Geometry, bar: f64) -> bool {
    match generate(geometry, &at(bar)) {
        Ok(mesh) => {
            verify_mesh_with(&mesh, geometry, false)
                .unwrap_or_else(|e| panic!("{} at {bar}: {e}", geometry.name));
            let (below, smallest) = below_bar_away(&mesh, bar);
            assert_eq!(
                below, 0,
                "{} at {bar}: smallest angle away {smallest:.3}",
                geometry.name
            );
            true
        }
        Err(MeshError::LimitReached { stage, detail }) => {
            assert_eq!(stage, "quality guarantee", "{}: {detail}", geometry.name);
            assert!(detail.contains("below"), "{}: {detail}", geometry.name);
            false
        }
        Err(e) => panic!("{} at {bar}: {e}", geometry.name),
    }
}

#[test]
fn random_nested_geometries_meet_32_to_34_degrees_or_say_so() {
    for bar in [32.0, 33.0, 34.0] {
        let mut failed = Vec::new();
        for k in 0..20 {
            for curved in [false, true] {
                let geometry = common::nested::nested_stars(k, curved);
                if !meets_or_says_so(&geometry, bar) {
                    failed.push((k, curved));
                }
            }
        }
        assert!(
            failed.is_empty(),
            "at {bar} degrees {} of 40 ran out of the guarantee's budget: {failed:?}",
            failed.len()
        );
    }
}

/// The figures of the module docs and ARCHITECTURE.md: of the first 300
/// nested geometries (cases 0 to 149, straight and curved), how many run
/// out of the guarantee's budget at each bar, and how many mesh with
/// triangles left below the bar that the report counts (13 to 22 minutes):
/// `cargo test --release --test guarantee_bars budget_study -- --ignored --nocapture`.
#[test]
#[ignore = "study: 300 random nested geometries at 30 to 34 degrees, run by hand"]
fn budget_study() {
    for bar in [30.0, 32.0, 33.0, 34.0] {
        let (mut failed, mut left) = (Vec::new(), Vec::new());
        for k in 0..150 {
            for curved in [false, true] {
                let geometry = common::nested::nested_stars(k, curved);
                match generate(&geometry, &at(bar)) {
                    Ok(mesh) => {
                        verify_mesh_with(&mesh, &geometry, false)
                            .unwrap_or_else(|e| panic!("{} at {bar}: {e}", geometry.name));
                        let (below, smallest) = below_bar_away(&mesh, bar);
                        if below > 0 {
                            left.push((k, curved, below, smallest));
                        }
                    }
                    Err(MeshError::LimitReached { stage, .. }) => {
                        assert_eq!(stage, "quality guarantee", "{}", geometry.name);
                        failed.push((k, curved));
                    }
                    Err(e) => panic!("{} at {bar}: {e}", geometry.name),
                }
            }
        }
        println!(
            "at {bar} degrees {} of 300 ran out of the guarantee's budget: {failed:?}; {} left triangles below the bar (case, curved, count, smallest): {left:?}",
            failed.len(),
            left.len()
        );
    }
}
