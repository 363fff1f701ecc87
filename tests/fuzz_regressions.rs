//! Replays every stored fuzz finding (`tests/data/fuzz/<target>/`) and
//! every seed (`fuzz/corpus/<target>/`) through the checks the fuzz
//! targets run (`tests/fuzz_support`): each must end in a typed error or a
//! mesh that meets the invariants, and never panic. The fuzz targets
//! themselves need nightly (`fuzz/run.sh`); this runs on stable in every
//! `cargo test`.

mod fuzz_support;

use fuzz_support::{json_case, PolygonCase};
use std::path::{Path, PathBuf};

const MANIFEST_DIR: &str = env!("CARGO_MANIFEST_DIR");

/// The files of `dir`, sorted (none when it does not exist).
fn inputs(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| Some(e.ok()?.path()))
        .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "md"))
        .collect();
    files.sort();
    files
}

/// Runs `check` on every input of `target` (findings and seeds); fails with
/// all the failures together.
fn replay(target: &str, check: impl Fn(&[u8]) -> Result<(), String>) -> usize {
    let dirs = [
        Path::new(MANIFEST_DIR).join("tests/data/fuzz").join(target),
        Path::new(MANIFEST_DIR).join("fuzz/corpus").join(target),
    ];
    let mut failures = Vec::new();
    let mut count = 0;
    for path in dirs.iter().flat_map(|d| inputs(d)) {
        let bytes = std::fs::read(&path).expect("readable input");
        count += 1;
        // A panic is a failure of this input, reported with the others.
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(&bytes)))
            .unwrap_or_else(|panic| {
                let text = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                Err(format!("panicked: {text}"))
            });
        if let Err(report) = outcome {
            failures.push(format!("{}:\n{report}", path.display()));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {count} {target} inputs fail:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    count
}

/// A geometry of one domain (id 1): the points `points` ([x, y, spacing]),
/// one ring through `ring` with its edges curved as `curved` says, and the
/// wells `wells`.
fn one_ring(points: &[[f64; 3]], ring: &[u32], curved: &[bool], wells: &[u32]) -> psmesh::Geometry {
    let mut geometry = psmesh::Geometry::new();
    for &[x, y, spacing] in points {
        geometry.add_point(x, y, spacing);
    }
    geometry.add_domain(1).unwrap();
    geometry.add_ring(1, ring, Some(curved)).unwrap();
    for &p in wells {
        geometry.add_embedded_point(p).unwrap();
    }
    geometry
}

#[test]
fn json_reader_findings_and_seeds_give_a_typed_error_or_a_valid_mesh() {
    let count = replay("json_reader", json_case);
    assert!(count >= 4, "only {count} json_reader inputs");
}

#[test]
fn random_polygons_findings_and_seeds_give_a_typed_error_or_a_valid_mesh() {
    let count = replay("random_polygons", |bytes| {
        PolygonCase::from_bytes(bytes).run()
    });
    assert!(count >= 1, "only {count} random_polygons inputs");
}

/// The polygon target's first finding, a fault of the check, not of
/// psmesh: a run over domain 1 alone (`Options::domains`) was checked
/// against every domain of the input, so domain 2's edges were "missing".
/// Kept as the geometry the finding printed, since the byte input it came
/// from reads differently under the input model of today.
#[test]
fn a_subset_run_is_checked_against_its_own_domains() {
    let mut geometry = psmesh::Geometry::new();
    for [x, y, spacing] in [
        [514595.0, 4201000.0, 87.5],
        [512345.0, 4203750.0, 750.0],
        [515345.0, 4204000.0, 87.5],
        [512345.0, 4201000.0, 87.5],
        [512595.0, 4201000.0, 87.5],
        [512595.0, 4201250.0, 87.5],
        [512345.0, 4201250.0, 87.5],
    ] {
        geometry.add_point(x, y, spacing);
    }
    geometry.add_domain(1).unwrap();
    geometry.add_ring(1, &[0, 1, 2], Some(&[true; 3])).unwrap();
    geometry.add_domain(2).unwrap();
    geometry
        .add_ring(2, &[3, 4, 5, 6], Some(&[true; 4]))
        .unwrap();
    let options = psmesh::Options {
        smoothing_iterations: 0,
        spline_degree: 1,
        domains: vec![1],
        threads: 1,
        max_nodes: fuzz_support::MAX_NODES,
        ..psmesh::Options::default()
    };
    let mesh = psmesh::generate(&geometry, &options).expect("domain 1 meshes");
    assert!(mesh.triangle_domain.iter().all(|&d| d == 1));
    fuzz_support::check_outcome(&geometry, &options, Ok(mesh)).unwrap();
}

/// The first psmesh fault the fuzzers found: a well a third of a grid step
/// from a ring edge met the boundary point beside it in the user's
/// coordinates, and the output stage reported the turned triangle as an
/// internal error. It is a feature below the coordinates' resolution.
#[test]
fn a_triangle_turned_by_rounding_to_the_user_frame_is_below_resolution() {
    let path = Path::new(MANIFEST_DIR)
        .join("tests/data/fuzz/json_reader/well_a_third_of_a_grid_step_from_an_edge.json");
    let geometry = psmesh::Geometry::from_json_file(&path).expect("valid JSON");
    geometry.validate().expect("valid in its own coordinates");
    match psmesh::generate(&geometry, &psmesh::Options::default()) {
        Err(psmesh::MeshError::Geometry(psmesh::GeometryError::BelowResolution {
            points,
            detail,
        })) => {
            assert!(points.contains(&6), "the well is named: {points:?}");
            assert!(detail.contains("user's coordinates"), "{detail}");
        }
        // The feature size places boundary points there again, finer, and
        // the turned triangle no longer forms: a valid mesh is the other
        // right answer.
        Ok(mesh) => {
            fuzz_support::check_outcome(&geometry, &psmesh::Options::default(), Ok(mesh))
                .unwrap_or_else(|e| panic!("{e}"));
        }
        Err(other) => panic!("expected BelowResolution or a valid mesh, got {other}"),
    }
}

/// The second psmesh fault the fuzzers found: a spline of degree 4 through
/// a thin 0.1 x 1.1 outline bulges out of the data points' box by more than
/// the bounding rectangle's margin, and its boundary points fell outside the
/// rectangle (`MeshError::Internal` "a point fell outside the bounding
/// rectangle"). The rectangle now encloses the planned boundary points.
#[test]
fn a_curve_bulging_beyond_the_rectangle_meshes() {
    let geometry = one_ring(
        &[
            [-1.9, 7.1, 0.1],
            [-1.7999999999999998, 7.1, 0.05],
            [-1.7999999999999998, 7.2, 0.30000000000000004],
            [-1.7999999999999998, 8.2, 0.1],
            [-1.9, 8.2, 0.17],
            [-1.9, 8.0, 0.034999999999999996],
            [-1.9, 7.8, 0.17],
        ],
        &[0, 1, 2, 3, 4, 5, 6],
        &[true, true, true, true, true, false, true],
        &[],
    );
    let options = psmesh::Options {
        method: psmesh::InteriorMethod::PreTest,
        alpha: 0.5,
        smoothing_iterations: 2,
        boundary_method: psmesh::BoundaryMethod::Halving,
        spline_degree: 4,
        gradation: 1.0,
        threads: 1,
        max_nodes: fuzz_support::MAX_NODES,
        ..psmesh::Options::default()
    };
    let mesh = psmesh::generate(&geometry, &options).expect("the bulging curve meshes");
    // The data points' box is x in [-1.9, -1.8], y in [7.1, 8.2]; the old
    // rectangle reached one larger side (1.1) beyond it, to x = -3.0.
    let leftmost = mesh
        .nodes
        .iter()
        .map(|p| p[0])
        .fold(f64::INFINITY, f64::min);
    assert!(
        leftmost < -3.0,
        "the curve bulges past the old rectangle: {leftmost}"
    );
    fuzz_support::check_outcome(&geometry, &options, Ok(mesh)).unwrap();
}

/// The third psmesh fault the fuzzers found: a well within rounding of a
/// ring edge, inside by exact predicates, fell on the edge's other side in
/// the local frame and the mesh came back without it. Validation now
/// refuses it as below the resolution, naming the well.
#[test]
fn a_well_off_its_domain_once_rounded_is_below_resolution() {
    let mut geometry = psmesh::Geometry::new();
    for [x, y, spacing] in [
        [-2.7, 7.6, 0.05],
        [-2.4, 7.4, 0.05],
        [-2.0, 7.8, 0.08],
        [-2.3, 8.0, 0.3],
        [-2.5, 7.9, 0.1],
        [-2.6, 7.9, 0.17],
        [-2.5, 7.5, 0.17],
    ] {
        geometry.add_point(x, y, spacing);
    }
    // Three quarters along edge 1-2, as the polygon target computes it.
    let well = geometry.add_point(-3.0 + 9.0 * 0.1, 7.0 + 7.0 * 0.1, 0.1);
    geometry.add_domain(1).unwrap();
    geometry.add_ring(1, &[0, 1, 2, 3, 4, 5], None).unwrap();
    geometry.add_embedded_point(6).unwrap();
    geometry.add_embedded_point(well).unwrap();
    match geometry.validate() {
        Err(psmesh::GeometryError::BelowResolution { points, .. }) => {
            assert_eq!(points, vec![well]);
        }
        other => panic!("expected BelowResolution, got {other:?}"),
    }
}

/// How the inputs of a corpus end (meshed, or which error), for judging a
/// target's input model: `PSMESH_FUZZ_CORPUS=fuzz/target/corpus/random_polygons
/// cargo test --release --test fuzz_regressions corpus_outcomes -- --ignored --nocapture`.
#[test]
#[ignore = "statistics over a corpus named by PSMESH_FUZZ_CORPUS"]
fn corpus_outcomes() {
    let Ok(dir) = std::env::var("PSMESH_FUZZ_CORPUS") else {
        return;
    };
    let dir = PathBuf::from(dir);
    let json = dir.to_string_lossy().contains("json");
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for path in inputs(&dir) {
        let bytes = std::fs::read(&path).expect("readable input");
        let word = if json {
            match std::str::from_utf8(&bytes).map(psmesh::Geometry::from_json_str) {
                Err(_) => "not UTF-8".into(),
                Ok(Err(e)) => format!("reader: {:?}", e.kind()),
                Ok(Ok(g)) => {
                    fuzz_support::outcome_word(&psmesh::generate(&g, &fuzz_support::json_options()))
                }
            }
        } else {
            let case = PolygonCase::from_bytes(&bytes);
            let word = match &case.refused {
                Some(_) => "refused by the builder".into(),
                None => {
                    fuzz_support::outcome_word(&psmesh::generate(&case.geometry, &case.options))
                }
            };
            if std::env::var_os("PSMESH_FUZZ_LIST").is_some() {
                let g = &case.geometry;
                println!(
                    "{} domains {} rings {} wells {} rivers {} curved {} {:?}: {word}",
                    path.display(),
                    g.domains.len(),
                    g.domains.iter().map(|d| d.rings.len()).sum::<usize>(),
                    g.embedded.points.len(),
                    g.embedded.lines.len(),
                    g.domains
                        .iter()
                        .flat_map(|d| &d.rings)
                        .any(|r| r.curved.contains(&true)),
                    case.options.method,
                );
            }
            word
        };
        *counts.entry(word).or_default() += 1;
    }
    for (word, count) in counts {
        println!("{count:7} {word}");
    }
}

/// Writes the seed corpus of the polygon target (`fuzz/corpus/random_polygons`):
/// deterministic pseudo-random byte strings, the first of each kind that
/// meshes (neighbouring domains, holes, a nested domain, wells and rivers,
/// curves, each interior method):
/// `PSMESH_FUZZ_MAKE_SEEDS=fuzz/corpus/random_polygons cargo test --release
/// --test fuzz_regressions make_polygon_seeds -- --ignored`.
#[test]
#[ignore = "writes the seed corpus named by PSMESH_FUZZ_MAKE_SEEDS"]
fn make_polygon_seeds() {
    let Ok(dir) = std::env::var("PSMESH_FUZZ_MAKE_SEEDS") else {
        return;
    };
    let mut state = 0x2026_1218_u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as u8
    };
    type Kind = (&'static str, fn(&PolygonCase) -> bool);
    let kinds: [Kind; 7] = [
        ("two_domains", |c| c.geometry.domains.len() == 2),
        ("three_domains", |c| c.geometry.domains.len() == 3),
        ("hole", |c| {
            c.geometry.domains.iter().any(|d| d.rings.len() > 1)
        }),
        ("wells_and_river", |c| {
            !c.geometry.embedded.points.is_empty() && !c.geometry.embedded.lines.is_empty()
        }),
        ("curved", |c| {
            c.geometry
                .domains
                .iter()
                .flat_map(|d| &d.rings)
                .any(|r| r.curved.contains(&true))
        }),
        ("quality", |c| {
            c.options.method == psmesh::InteriorMethod::Quality
        }),
        ("pretest", |c| {
            c.options.method == psmesh::InteriorMethod::PreTest
        }),
    ];
    let mut found = vec![false; kinds.len()];
    for _ in 0..200_000 {
        if found.iter().all(|&f| f) {
            break;
        }
        let length = 24 + usize::from(next()) % 96;
        let bytes: Vec<u8> = (0..length).map(|_| next()).collect();
        let case = PolygonCase::from_bytes(&bytes);
        if case.refused.is_some() {
            continue;
        }
        let wanted: Vec<usize> = (0..kinds.len())
            .filter(|&k| !found[k] && (kinds[k].1)(&case))
            .collect();
        if wanted.is_empty() || psmesh::generate(&case.geometry, &case.options).is_err() {
            continue;
        }
        let k = wanted[0];
        found[k] = true;
        std::fs::write(Path::new(&dir).join(kinds[k].0), &bytes).expect("write a seed");
        println!("{}: {} bytes", kinds[k].0, bytes.len());
    }
}

/// `random_polygons/curve_reaches_a_boundary_between_its_points.bin`: the
/// degree-4 spline through the left side of a 0.1 x 1.1 strip bulges right
/// up to the straight right side between two of its boundary points. The
/// chords the boundary stage checks stay clear of it, but a pseudo-point of
/// boundary recovery, on the curve, landed on a segment of the right side
/// and split it (`MeshError::Internal`, "segment 19-20 missing after
/// recovery"). It is the input's fault, named as such.
#[test]
fn a_curve_reaching_a_boundary_between_its_points_is_refused() {
    let geometry = one_ring(
        &[
            [-1.9, 7.1, 0.17],
            [-1.7999999999999998, 7.1, 0.30000000000000004],
            [-1.7999999999999998, 7.3, 0.034999999999999996],
            [-1.7999999999999998, 8.0, 0.05],
            [-1.7999999999999998, 8.2, 0.17],
            [-1.9, 8.2, 0.08000000000000002],
            [-1.9, 8.1, 0.08000000000000002],
            [-1.7999999999999998, 8.1, 0.30000000000000004],
            [-1.7999999999999998, 7.2, 0.1],
            [-1.9, 7.6, 0.08000000000000002],
        ],
        &[0, 1, 2, 3, 4, 5, 6],
        &[false, false, true, false, true, true, true],
        &[7, 8, 9],
    );
    let options = psmesh::Options {
        method: psmesh::InteriorMethod::Direct,
        smoothing_iterations: 0,
        spline_degree: 4,
        min_points_per_turn: 8.0,
        gradation: 1.0,
        threads: 1,
        max_nodes: fuzz_support::MAX_NODES,
        ..psmesh::Options::default()
    };
    match psmesh::generate(&geometry, &options) {
        Err(psmesh::MeshError::Geometry(psmesh::GeometryError::CurveCrosses {
            points,
            breaks,
        })) => {
            assert_eq!(points, vec![0, 9, 6, 5, 4], "{breaks}");
            assert_eq!(
                breaks,
                // The feature size of the thin strip places the curve's
                // boundary points again, closer together; the curve's piece
                // beyond the straight side then crosses the other curve.
                "reaches the curve through points [2, 3] between its boundary points"
            );
        }
        other => panic!("expected CurveCrosses, got {other:?}"),
    }
    // Without the curvature refinement the boundary stage's own check of
    // the chords already sees the curves meet.
    let plain = psmesh::Options {
        min_points_per_turn: 0.0,
        ..options
    };
    assert!(matches!(
        psmesh::generate(&geometry, &plain),
        Err(psmesh::MeshError::Geometry(
            psmesh::GeometryError::CurveCrosses { .. }
        ))
    ));
}

/// `random_polygons/well_outside_once_recovery_follows_the_curve.bin`: the
/// planned boundary points of a quadratic spline keep a well inside their
/// chords, and the boundary stage's check passes; boundary recovery then
/// puts pseudo-points on the curve, the chain moves towards it and the well
/// ends up outside, where it went with the exterior (the mesh came back
/// without it). The boundary is checked again after such a recovery and the
/// geometry refused.
#[test]
fn a_well_left_outside_by_recovery_on_a_curve_is_refused() {
    let geometry = one_ring(
        &[
            [513095.0, 4201250.0, 250.0],
            [513095.0, 4201000.0, 200.0],
            [513345.0, 4202000.0, 250.0],
            [512345.0, 4201750.0, 750.0],
            [512845.0, 4201500.0, 250.0],
        ],
        &[0, 1, 2, 3],
        &[true, false, true, true],
        &[4],
    );
    let options = psmesh::Options {
        method: psmesh::InteriorMethod::Direct,
        boundary_method: psmesh::BoundaryMethod::Halving,
        spline_degree: 2,
        gradation: 0.0,
        threads: 1,
        max_nodes: fuzz_support::MAX_NODES,
        ..psmesh::Options::default()
    };
    match psmesh::generate(&geometry, &options) {
        Err(psmesh::MeshError::Geometry(psmesh::GeometryError::CurveCrosses {
            points,
            breaks,
        })) => {
            assert_eq!(points, vec![1, 0, 3, 2], "{breaks}");
            assert!(
                breaks.contains("embedded point 0 (point 4) is not inside any domain"),
                "{breaks}"
            );
        }
        other => panic!("expected CurveCrosses, got {other:?}"),
    }
}

/// The polygon target's input model on 20,000 seeded pseudo-random byte
/// strings (the fuzzer's own inputs are coverage-guided and need nightly;
/// these run in every `cargo test`; most of them draw an invalid geometry,
/// about one in fourteen a mesh): every case the builder keeps ends in
/// a typed error or a mesh that meets the invariants, the quality method's
/// angle guarantee among them (`fuzz_support::check_outcome`). Prints how
/// many meshes the guarantee left a triangle in and said so.
#[test]
fn seeded_polygon_cases_meet_every_invariant_and_the_angle_guarantee() {
    let mut z = 0x1234_5678_9abc_def1u64;
    let mut next = || {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        z
    };
    let (mut ran, mut said, mut quality) = (0, 0, 0);
    let mut failures = Vec::new();
    for k in 0..20_000 {
        let len = 32 + (next() % 480) as usize;
        let bytes: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        let case = PolygonCase::from_bytes(&bytes);
        if case.refused.is_some() {
            continue;
        }
        ran += 1;
        let result = psmesh::generate(&case.geometry, &case.options);
        if std::env::var_os("PSMESH_SEEDED_LIST").is_some() {
            println!(
                "{k} {:?} {}",
                case.options.method,
                fuzz_support::outcome_word(&result)
            );
        }
        if let Ok(mesh) = &result {
            if case.options.method == psmesh::InteriorMethod::Quality {
                quality += 1;
                said += usize::from(mesh.report.guarantee_left > 0);
            }
        }
        if let Err(report) = fuzz_support::check_outcome(&case.geometry, &case.options, result) {
            failures.push(format!(
                "case {k}: {report}\noptions: {:?}\ngeometry:\n{}",
                case.options,
                fuzz_support::geometry_json(&case.geometry)
            ));
        }
    }
    println!(
        "{ran} polygon cases meshed or refused with a typed error; {quality} quality meshes, \
         {said} of them with triangles the guarantee left and reported"
    );
    assert!(quality >= 200, "{quality} quality meshes");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
