//! Bounded work and memory (issue 11, part 2): a spacing that asks for more
//! nodes than `max_nodes` is refused at once with `MeshError::LimitReached`
//! and the predicted count, before any large allocation.
//!
//! This binary holds a single test, so that the process's peak resident set
//! (VmHWM in /proc/self/status) is not raised by other tests running in
//! parallel threads of the same process.

use psmesh::{Geometry, MeshError, Options};

fn unit_square(spacing: f64) -> Geometry {
    let mut g = Geometry::new();
    for (x, y) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        g.add_point(x, y, spacing);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 2, 3], None).unwrap();
    g
}

/// The process's peak resident set size, in bytes (None off Linux).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn tiny_spacings_are_refused_at_once_in_little_memory() {
    // Warm up the allocator and the code pages, so that the measured
    // increase is the refused calls' own.
    psmesh::generate(&unit_square(0.1), &Options::default()).unwrap();
    for (spacing, predicted) in [(1e-12, "4.000e12"), (1e-4, "1.155e8")] {
        let before = peak_rss();
        let started = std::time::Instant::now();
        let result = psmesh::generate(&unit_square(spacing), &Options::default());
        let seconds = started.elapsed().as_secs_f64();
        let grown = peak_rss()
            .zip(before)
            .map(|(after, before)| after.saturating_sub(before));
        let error = result.expect_err("a refusal");
        assert!(
            matches!(error, MeshError::LimitReached { .. }),
            "spacing {spacing}: {error}"
        );
        let text = error.to_string();
        assert!(
            text.contains(predicted) && text.contains("max_nodes = 50000000"),
            "spacing {spacing}: the message names the prediction and the budget: {text}"
        );
        // 0.1 s is the aim (measured: 0.1 ms and 40 ms); 1 s leaves room for
        // a loaded machine.
        assert!(
            seconds < 1.0,
            "spacing {spacing}: refused after {seconds} s"
        );
        if let Some(grown) = grown {
            assert!(
                grown < 50 << 20,
                "spacing {spacing}: peak RSS grew by {} MB",
                grown >> 20
            );
        }
        println!(
            "spacing {spacing}: refused in {:.1} ms, peak RSS grew by {} kB",
            seconds * 1e3,
            grown.unwrap_or(0) >> 10
        );
    }
}
