//! Meshing throughput on `square.json` at about 100,000 and 1,000,000 triangles.
//!
//! ```text
//! cargo bench --bench mesh_throughput
//! PSMESH_BENCH_TRIANGLES=20000,200000 cargo bench --bench mesh_throughput
//! ```
//!
//! For each size: the spacing factor is calibrated so the mesh has about the
//! target number of triangles (triangles scale with 1 / factor^2), then one
//! `psmesh::generate` run is measured: triangles per second of meshing time
//! (`Report::times.total`) and of wall time around the call, peak heap bytes
//! per triangle (a counting global allocator below), peak RSS (getrusage, and
//! VmHWM from /proc/self/status, which unlike ru_maxrss restarts at exec).
//! The peer, measured in the same process on the same nodes: `spade`'s
//! Delaunay bulk load of the final node set. Its ratio to psmesh says how far
//! the full pipeline (boundary, recovery, interior insertion, smoothing) is
//! from one plain Delaunay triangulation of the result. Writing the `.vtu`
//! (to a byte counter, so the disk is not measured) is timed as well.
//!
//! One run per size and no assertions: this is a report, not a timed test.
#![allow(unsafe_code)] // The counting allocator and getrusage; nothing else.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::{self, Write};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use psmesh::export::write_vtu;
use psmesh::{Geometry, Mesh, Options};
use spade::{DelaunayTriangulation, Point2, Triangulation};

/// Counts live heap bytes and their peak; forwards to the system allocator.
struct CountingAllocator;

static LIVE_BYTES: AtomicUsize = AtomicUsize::new(0);
static PEAK_BYTES: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let live = LIVE_BYTES.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK_BYTES.fetch_max(live, Ordering::Relaxed);
}

fn shrank(bytes: usize) {
    LIVE_BYTES.fetch_sub(bytes, Ordering::Relaxed);
}

// SAFETY: every call is forwarded unchanged to `System`; the counters are
// only updated after the system allocator succeeded.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let pointer = System.alloc(layout);
        if !pointer.is_null() {
            grew(layout.size());
        }
        pointer
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let pointer = System.alloc_zeroed(layout);
        if !pointer.is_null() {
            grew(layout.size());
        }
        pointer
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        System.dealloc(pointer, layout);
        shrank(layout.size());
    }

    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let moved = System.realloc(pointer, layout, new_size);
        if !moved.is_null() {
            if new_size >= layout.size() {
                grew(new_size - layout.size());
            } else {
                shrank(layout.size() - new_size);
            }
        }
        moved
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Starts a new peak measurement; returns the live bytes at the start.
fn reset_peak() -> usize {
    let live = LIVE_BYTES.load(Ordering::Relaxed);
    PEAK_BYTES.store(live, Ordering::Relaxed);
    live
}

/// Peak heap bytes above `baseline` since the matching [`reset_peak`].
fn peak_above(baseline: usize) -> usize {
    PEAK_BYTES.load(Ordering::Relaxed).saturating_sub(baseline)
}

/// Peak resident set size of this process so far, in bytes.
fn peak_rss_bytes() -> u64 {
    // SAFETY: getrusage only writes into the zero-initialised struct we pass.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let status = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
    if status != 0 {
        return 0;
    }
    // Linux reports ru_maxrss in KiB.
    usage.ru_maxrss.max(0) as u64 * 1024
}

/// Peak resident set size of this process image, in bytes, from VmHWM in
/// /proc/self/status (Linux). Unlike ru_maxrss, which survives execve and so
/// starts at the size of the process that launched the bench (cargo), VmHWM
/// starts afresh with the new image. None where /proc is not available.
fn high_water_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// A writer that only counts bytes: times `.vtu` formatting without the disk.
struct ByteCounter(u64);

impl Write for ByteCounter {
    fn write(&mut self, buffer: &[u8]) -> io::Result<usize> {
        self.0 += buffer.len() as u64;
        Ok(buffer.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

fn mesh_with_factor(geometry: &Geometry, spacing_factor: f64) -> Mesh {
    let options = Options {
        spacing_factor,
        ..Options::default()
    };
    psmesh::generate(geometry, &options)
        .unwrap_or_else(|e| panic!("square.json with spacing factor {spacing_factor}: {e}"))
}

/// The spacing factor that gives about `target` triangles, from a run at
/// `factor` that gave `triangles`: triangles scale with 1 / factor^2.
fn scaled_factor(factor: f64, triangles: usize, target: usize) -> f64 {
    factor * (triangles as f64 / target as f64).sqrt()
}

struct Measured {
    target: usize,
    spacing_factor: f64,
    nodes: usize,
    triangles: usize,
    pseudo_points_left: usize,
    budget_exhausted: bool,
    seconds_meshing: f64,
    seconds_wall: f64,
    stage_seconds: [f64; 6],
    peak_heap_bytes: usize,
    peak_rss_bytes: u64,
    high_water_rss_bytes: Option<u64>,
    spade_seconds: f64,
    spade_triangles: usize,
    spade_peak_heap_bytes: usize,
    vtu_seconds: f64,
    vtu_bytes: u64,
}

fn measure(geometry: &Geometry, target: usize, spacing_factor: f64) -> Measured {
    let options = Options {
        spacing_factor,
        ..Options::default()
    };
    let baseline = reset_peak();
    let started = Instant::now();
    let mesh = psmesh::generate(geometry, &options).expect("benchmark mesh");
    let seconds_wall = started.elapsed().as_secs_f64();
    let peak_heap_bytes = peak_above(baseline);
    let peak_rss_bytes = peak_rss_bytes();
    let high_water_rss_bytes = high_water_rss_bytes();
    let report = &mesh.report;
    let times = report.times;

    let vertices: Vec<Point2<f64>> = mesh.nodes.iter().map(|&[x, y]| Point2::new(x, y)).collect();
    let baseline = reset_peak();
    let started = Instant::now();
    let delaunay =
        DelaunayTriangulation::<Point2<f64>>::bulk_load(vertices).expect("spade bulk load");
    let spade_seconds = started.elapsed().as_secs_f64();
    let spade_peak_heap_bytes = peak_above(baseline);
    let spade_triangles = delaunay.num_inner_faces();
    drop(delaunay);

    let mut counter = ByteCounter(0);
    let started = Instant::now();
    write_vtu(&mesh, &mut counter).expect("write .vtu to a byte counter");
    let vtu_seconds = started.elapsed().as_secs_f64();

    Measured {
        target,
        spacing_factor,
        nodes: mesh.nodes.len(),
        triangles: mesh.triangles.len(),
        pseudo_points_left: report.pseudo_points_left,
        budget_exhausted: report.budget_exhausted,
        seconds_meshing: times.total,
        seconds_wall,
        stage_seconds: [
            times.validation,
            times.boundary,
            times.recovery,
            times.interior,
            times.smoothing,
            times.output,
        ],
        peak_heap_bytes,
        peak_rss_bytes,
        high_water_rss_bytes,
        spade_seconds,
        spade_triangles,
        spade_peak_heap_bytes,
        vtu_seconds,
        vtu_bytes: counter.0,
    }
}

fn targets() -> Vec<usize> {
    match std::env::var("PSMESH_BENCH_TRIANGLES") {
        Ok(list) => list
            .split(',')
            .map(|t| {
                t.trim()
                    .parse()
                    .expect("PSMESH_BENCH_TRIANGLES: comma-separated counts")
            })
            .collect(),
        Err(_) => vec![100_000, 1_000_000],
    }
}

fn main() {
    let rss_at_start = peak_rss_bytes();
    let hwm_at_start = high_water_rss_bytes();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/geometries/square.json"
    );
    let geometry = Geometry::from_json_file(Path::new(path)).expect("read square.json");

    // Calibration: one run at factor 1, then one at about 20,000 triangles so
    // the boundary's share of the count does not skew the final estimate.
    let unit = mesh_with_factor(&geometry, 1.0);
    let calibration_target = 20_000;
    let calibration_factor = scaled_factor(1.0, unit.triangles.len(), calibration_target);
    let calibration = mesh_with_factor(&geometry, calibration_factor);
    let calibrated_triangles = calibration.triangles.len();
    println!(
        "calibration: factor 1 -> {} triangles; factor {calibration_factor:.5} -> {calibrated_triangles} triangles",
        unit.triangles.len()
    );
    drop((unit, calibration));

    let results: Vec<Measured> = targets()
        .into_iter()
        .map(|target| {
            let factor = scaled_factor(calibration_factor, calibrated_triangles, target);
            measure(&geometry, target, factor)
        })
        .collect();

    println!();
    println!("psmesh::generate on square.json (one run per size, this machine, one thread)");
    println!(
        "{:>9} {:>8} {:>9} {:>10} {:>9} {:>9} {:>12} {:>12} {:>9} {:>9} {:>9}",
        "target",
        "factor",
        "nodes",
        "triangles",
        "mesh s",
        "wall s",
        "tri/s mesh",
        "tri/s wall",
        "heap B/t",
        "maxrss",
        "VmHWM"
    );
    for m in &results {
        println!(
            "{:>9} {:>8.5} {:>9} {:>10} {:>9.3} {:>9.3} {:>12.0} {:>12.0} {:>9.1} {:>9.1} {:>9}",
            m.target,
            m.spacing_factor,
            m.nodes,
            m.triangles,
            m.seconds_meshing,
            m.seconds_wall,
            m.triangles as f64 / m.seconds_meshing,
            m.triangles as f64 / m.seconds_wall,
            m.peak_heap_bytes as f64 / m.triangles as f64,
            m.peak_rss_bytes as f64 / (1024.0 * 1024.0),
            m.high_water_rss_bytes
                .map(|b| format!("{:.1}", b as f64 / (1024.0 * 1024.0)))
                .unwrap_or_else(|| "n/a".to_owned()),
        );
    }

    println!(
        "(peak RSS in MiB so far: maxrss from getrusage, {:.1} MiB before any meshing because it \
         survives execve from cargo; VmHWM from /proc/self/status, {} MiB before any meshing)",
        rss_at_start as f64 / (1024.0 * 1024.0),
        hwm_at_start
            .map(|b| format!("{:.1}", b as f64 / (1024.0 * 1024.0)))
            .unwrap_or_else(|| "n/a".to_owned())
    );

    println!();
    println!("stage seconds");
    println!(
        "{:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>8} {:>7}",
        "triangles",
        "validation",
        "boundary",
        "recovery",
        "interior",
        "smoothing",
        "output",
        "pseudo",
        "budget"
    );
    for m in &results {
        let s = m.stage_seconds;
        println!(
            "{:>10} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>8} {:>7}",
            m.triangles,
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            m.pseudo_points_left,
            if m.budget_exhausted { "HIT" } else { "ok" }
        );
    }

    println!();
    println!("peer: spade 2 DelaunayTriangulation::bulk_load of the same nodes; .vtu writing to a byte counter");
    println!(
        "{:>10} {:>9} {:>10} {:>9} {:>13} {:>8} {:>8} {:>9}",
        "triangles",
        "spade s",
        "spade tri",
        "heap B/t",
        "psmesh/spade",
        "vtu s",
        "vtu MB",
        "vtu MB/s"
    );
    for m in &results {
        println!(
            "{:>10} {:>9.3} {:>10} {:>9.1} {:>13.2} {:>8.3} {:>8.1} {:>9.0}",
            m.triangles,
            m.spade_seconds,
            m.spade_triangles,
            m.spade_peak_heap_bytes as f64 / m.spade_triangles.max(1) as f64,
            m.seconds_meshing / m.spade_seconds,
            m.vtu_seconds,
            m.vtu_bytes as f64 / 1e6,
            m.vtu_bytes as f64 / 1e6 / m.vtu_seconds,
        );
    }
}
