//! The boundary row of the quality method, where the first row of interior
//! nodes has one node too many or too few for a boundary node on a
//! straight stretch: `smooth::grow_short_rows` inserts a node beside a
//! boundary node with two triangles, `smooth::mend_boundary_fans` flips the
//! middle edge of one with four, and the nodes around move; each change is
//! kept only where it gains. The floors are just below psmesh's own mean
//! radius ratios 2r/R with both (disk 0.997788, nine_domains 0.973381,
//! ratio_nested 0.981750; with the mending alone 0.997528, 0.973271 and
//! 0.981737; with neither 0.997116, 0.972868 and 0.981621), so a change
//! that loses the disk's gain from either fails.

mod common;

use common::{shared_case, verify_mesh_by_design};
use psmesh::quality::quality_summary;

/// Every invariant holds (on ratio_nested, the node distances its guarantee
/// made by design, `common::CLOSE_BY_DESIGN`), and the mean 2r/R is at
/// least `floor`.
fn mean_ratio_at_least(file: &str, floor: f64) {
    let geometry = shared_case(file);
    let mesh = psmesh::generate(&geometry, &psmesh::Options::default())
        .unwrap_or_else(|e| panic!("{file}: {e}"));
    verify_mesh_by_design(&mesh, &geometry, file).unwrap_or_else(|e| panic!("{file}: {e}"));
    let s = quality_summary(&mesh, 0);
    let mean = s.mesh.mean_radius_ratio;
    println!("{file}: mean 2r/R {mean:.6} (floor {floor})");
    assert!(mean >= floor, "{file}: mean 2r/R {mean} < {floor}");
    assert!(
        s.min_angle_away_from_sharp_corners_deg >= 30.0,
        "{file}: {s}"
    );
}

#[test]
fn disk_mean_radius_ratio_holds_the_mended_row() {
    mean_ratio_at_least("disk.json", 0.99775);
}

#[test]
fn nine_domains_mean_radius_ratio_holds_the_mended_row() {
    mean_ratio_at_least("nine_domains.json", 0.97335);
}

#[test]
fn ratio_nested_mean_radius_ratio_holds_the_mended_row() {
    mean_ratio_at_least("ratio_nested.json", 0.98170);
}
