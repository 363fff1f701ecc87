//! Where the worst triangles of the default method are: for each shared
//! case, the triangles with the smallest angles away from sharp corners,
//! with each corner marked `B` (on a boundary or constraint edge) or `I`
//! (interior), and each side's length over the mean spacing of its ends.
//!
//! ```text
//! cargo run --release --example worst_triangles [CASE.json ...]
//! ```

use psmesh::quality::{element_qualities, excused_triangles, quality_summary};

fn main() {
    let mut files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        files = [
            "square",
            "concave_slots",
            "flange",
            "nine_domains",
            "aquifer_utm",
            "nested_three",
            "curved_two_domains",
            "disk",
        ]
        .iter()
        .map(|c| {
            format!(
                "{}/../shared/geometries/{c}.json",
                env!("CARGO_MANIFEST_DIR")
            )
        })
        .collect();
    }
    let shown: usize = std::env::var("PSMESH_WORST")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(6);
    for file in files {
        let text = std::fs::read_to_string(&file).expect("geometry file");
        let geometry = psmesh::Geometry::from_json_str(&text).expect("geometry");
        let mesh = psmesh::generate(&geometry, &psmesh::Options::default()).expect("mesh");
        let s = quality_summary(&mesh, 0);
        println!("{file}: {s}");
        let mut on_boundary = vec![false; mesh.nodes.len()];
        for e in &mesh.boundary_edges {
            for &v in &e.nodes {
                on_boundary[v as usize] = true;
            }
        }
        let excused = excused_triangles(&mesh);
        let q = element_qualities(&mesh);
        let mut order: Vec<usize> = (0..q.len()).filter(|&t| !excused[t]).collect();
        order.sort_by(|&a, &b| q[a].min_angle_deg.total_cmp(&q[b].min_angle_deg));
        for &t in order.iter().take(shown) {
            let tri = mesh.triangles[t];
            let kinds: String = tri
                .iter()
                .map(|&v| if on_boundary[v as usize] { 'B' } else { 'I' })
                .collect();
            let sides: Vec<String> = (0..3)
                .map(|k| {
                    let (a, b) = (tri[k] as usize, tri[(k + 1) % 3] as usize);
                    let (p, r) = (mesh.nodes[a], mesh.nodes[b]);
                    let l = ((p[0] - r[0]).powi(2) + (p[1] - r[1]).powi(2)).sqrt();
                    let h = 0.5 * (mesh.node_spacing[a] + mesh.node_spacing[b]);
                    format!("{:.2}", l / h)
                })
                .collect();
            let c = tri.map(|v| mesh.nodes[v as usize]);
            println!(
                "  t{t} {:.2} deg, 2r/R {:.3}, {kinds}, l/h [{}], at ({:.4}, {:.4})",
                q[t].min_angle_deg,
                q[t].radius_ratio,
                sides.join(", "),
                (c[0][0] + c[1][0] + c[2][0]) / 3.0,
                (c[0][1] + c[1][1] + c[2][1]) / 3.0,
            );
        }
    }
}
