//! Domains meshed in parallel: the whole pipeline with 1 and with 2 worker
//! threads on two equal domains side by side and on `nine_domains.json`,
//! each scaled to about 1,000,000 triangles; medians of 3 runs each, the
//! speed-up, and a check that both give the same mesh. It asserts nothing.
//!
//! `cargo bench --bench domains_parallel`; `PSMESH_BENCH_TRIANGLES=200000`
//! picks another size.

use std::time::Instant;

use psmesh::{Geometry, Mesh, Options};

/// Two unit squares side by side sharing the edge x = 1, spacing `s`.
fn two_squares(s: f64) -> Geometry {
    let mut g = Geometry::new();
    for &(x, y) in &[
        (0.0, 0.0),
        (1.0, 0.0),
        (2.0, 0.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (0.0, 1.0),
    ] {
        g.add_point(x, y, s);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 4, 5], None).unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(2, &[1, 2, 3, 4], None).unwrap();
    g.name = "two_squares".into();
    g
}

fn run(geometry: &Geometry, factor: f64, threads: usize) -> (f64, Mesh) {
    let options = Options {
        spacing_factor: factor,
        threads,
        ..Options::default()
    };
    let started = Instant::now();
    let mesh = psmesh::generate(geometry, &options).expect("benchmark mesh");
    (started.elapsed().as_secs_f64(), mesh)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The spacing factor that gives about `target` triangles (triangles grow
/// as 1 / factor^2).
fn calibrate(geometry: &Geometry, target: f64) -> f64 {
    let (_, probe) = run(geometry, 1.0, 0);
    (probe.triangles.len() as f64 / target).sqrt()
}

fn main() {
    let target: f64 = std::env::var("PSMESH_BENCH_TRIANGLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1e6);
    let nine_path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/geometries/nine_domains.json"
    );
    let nine = Geometry::from_json_file(nine_path.as_ref()).expect("nine_domains.json");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("domains in parallel: median of 3 runs each, psmesh::generate, {cores} cores");
    println!("| case | triangles | 1 thread (s) | 2 threads (s) | speed-up | same mesh |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for (geometry, factor) in [(two_squares(0.05), None), (nine.clone(), None)] {
        let factor = factor.unwrap_or_else(|| calibrate(&geometry, target));
        let mut times = [Vec::new(), Vec::new()];
        let mut meshes = Vec::new();
        for _ in 0..3 {
            for (k, threads) in [1usize, 2].into_iter().enumerate() {
                let (t, mesh) = run(&geometry, factor, threads);
                times[k].push(t);
                if meshes.len() < 2 {
                    meshes.push(mesh);
                }
            }
        }
        let same = (
            &meshes[0].nodes,
            &meshes[0].triangles,
            &meshes[0].neighbors,
            &meshes[0].boundary_edges,
        ) == (
            &meshes[1].nodes,
            &meshes[1].triangles,
            &meshes[1].neighbors,
            &meshes[1].boundary_edges,
        );
        let (one, two) = (median(times[0].clone()), median(times[1].clone()));
        println!(
            "| {} | {} | {one:.3} | {two:.3} | {:.2} | {same} |",
            geometry.name,
            meshes[0].triangles.len(),
            one / two
        );
    }
}
