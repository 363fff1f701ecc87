//! The spacing field and the quality guarantee, case by case: for every
//! shared geometry and the awkward cases of the tests, with the default
//! options and with the paper's direct method, the triangle count against
//! the field's ideal count (the integral of 4 / (sqrt(3) h^2)), the share
//! of edges within [0.7, 1.4] x h at their midpoint, the smallest angle
//! away from sharp corners, the triangles below 30 degrees there, the mean
//! radius ratio and the time (median of `PSMESH_STUDY_REPEATS`, 3).
//!
//! `cargo run --release --example field_study`

#[path = "../tests/common/awkward.rs"]
#[allow(dead_code)]
mod awkward;

use std::time::Instant;

use psmesh::quality::quality_summary;
use psmesh::{generate, Geometry, InteriorMethod, Mesh, Options};

fn band(mesh: &Mesh) -> f64 {
    let field = mesh.spacing_field.as_ref().expect("field");
    let mut edges = std::collections::HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            edges.insert((u.min(v), u.max(v)));
        }
    }
    let inside = edges
        .iter()
        .filter(|&&(u, v)| {
            let (p, q) = (mesh.nodes[u as usize], mesh.nodes[v as usize]);
            let l = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            let h = field.at_user(0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]));
            (0.7 * h..=1.4 * h).contains(&l)
        })
        .count();
    inside as f64 / edges.len().max(1) as f64
}

fn row(name: &str, geometry: &Geometry, method: InteriorMethod, repeats: usize) {
    let options = Options {
        method,
        ..Options::default()
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let started = Instant::now();
        match generate(geometry, &options) {
            Ok(mesh) => {
                times.push(started.elapsed().as_secs_f64());
                last = Some(mesh);
            }
            Err(e) => {
                println!("| {name} | {method:?} | {e} |");
                return;
            }
        }
    }
    let mesh = last.expect("a mesh");
    times.sort_by(f64::total_cmp);
    let ideal = mesh
        .spacing_field
        .as_ref()
        .expect("field")
        .ideal_triangles(&[]);
    let s = quality_summary(&mesh, 0);
    println!(
        "| {name} | {method:?} | {} | {ideal:.0} | {:.3} | {:.1} % | {:.2} | {} | {:.4} | {:.3} s |",
        mesh.triangles.len(),
        mesh.triangles.len() as f64 / ideal,
        100.0 * band(&mesh),
        s.min_angle_away_from_sharp_corners_deg,
        s.triangles_below_bar_away_from_sharp_corners,
        s.mesh.mean_radius_ratio,
        times[times.len() / 2]
    );
}

fn main() {
    let repeats: usize = std::env::var("PSMESH_STUDY_REPEATS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/geometries");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("../shared/geometries")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".json"))
        .collect();
    names.sort();
    println!("| case | method | triangles | ideal | ratio | band | min angle | below 30 | mean 2r/R | time |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut cases: Vec<(String, Geometry)> = names
        .iter()
        .map(|n| {
            (
                n.trim_end_matches(".json").to_owned(),
                Geometry::from_json_file(&dir.join(n)).expect("case"),
            )
        })
        .collect();
    cases.extend(
        awkward::all()
            .into_iter()
            .map(|c| (c.name.to_owned(), c.geometry)),
    );
    for (name, geometry) in &cases {
        for method in [InteriorMethod::Quality, InteriorMethod::Direct] {
            row(name, geometry, method, repeats);
        }
    }
}
