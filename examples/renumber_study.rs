//! Bandwidth and profile of the Hilbert and reverse Cuthill-McKee
//! numberings on the 1M-triangle disk (disk.json at spacing factor 0.135),
//! and the time the renumbering takes.
//!
//! `cargo run --release --example renumber_study [GEOMETRY.json] [FACTOR]`

use std::time::Instant;

use psmesh::{generate, Geometry, Options, Renumber};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "../shared/geometries/disk.json".to_owned());
    let factor: f64 = args.next().map_or(Ok(0.135), |a| a.parse())?;
    let geometry = Geometry::from_json_file(path.as_ref())?;
    println!("{path} at spacing factor {factor}");
    println!("numbering  nodes  triangles  bandwidth  profile  output stage (s)");
    for renumber in [Renumber::Hilbert, Renumber::Rcm] {
        let started = Instant::now();
        let mesh = generate(
            &geometry,
            &Options {
                spacing_factor: factor,
                renumber,
                ..Options::default()
            },
        )?;
        let r = &mesh.report;
        println!(
            "{:<9}  {}  {}  {}  {}  {:.3} (total {:.2})",
            renumber.name(),
            r.nodes,
            r.triangles,
            r.bandwidth,
            r.profile,
            r.times.output,
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
