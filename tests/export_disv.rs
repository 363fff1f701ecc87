//! The MODFLOW 6 grids psmesh writes, checked in Rust: the per-triangle DISV
//! file's records, and the Voronoi dual's cells (they tile the mesh, each
//! contains its node, no T-junctions, convex unless clipped, clockwise).

mod common;
mod export_support;
mod mf6_support;

use std::collections::HashMap;

use export_support::{boundary_area, boundary_length, mesh, CASES};
use psmesh::export::{voronoi_dual, write_to, DualGrid, Format, WriteOptions};

/// Twice the signed area of a cell (negative: clockwise), from differences to its first vertex.
fn twice_area(grid: &DualGrid, cell: &[u32]) -> f64 {
    let o = grid.vertices[cell[0] as usize];
    let mut twice = 0.0;
    for k in 1..cell.len() - 1 {
        let a = grid.vertices[cell[k] as usize];
        let b = grid.vertices[cell[k + 1] as usize];
        twice += (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]);
    }
    twice
}

/// True when `p` is inside the polygon or on its boundary (tolerance relative to its size).
fn contains(grid: &DualGrid, cell: &[u32], p: [f64; 2]) -> bool {
    let o = grid.vertices[cell[0] as usize];
    let local = |q: [f64; 2]| [q[0] - o[0], q[1] - o[1]];
    let (px, py) = (p[0] - o[0], p[1] - o[1]);
    let size = cell
        .iter()
        .map(|&v| {
            let q = local(grid.vertices[v as usize]);
            q[0].abs() + q[1].abs()
        })
        .fold(0.0, f64::max);
    let mut inside = false;
    for k in 0..cell.len() {
        let a = local(grid.vertices[cell[k] as usize]);
        let b = local(grid.vertices[cell[(k + 1) % cell.len()] as usize]);
        if a == [px, py] {
            return true;
        }
        let cross = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]);
        let within = px >= a[0].min(b[0]) - 1e-12 * size
            && px <= a[0].max(b[0]) + 1e-12 * size
            && py >= a[1].min(b[1]) - 1e-12 * size
            && py <= a[1].max(b[1]) + 1e-12 * size;
        if cross.abs() <= 1e-12 * size * size && within {
            return true;
        }
        if (a[1] > py) != (b[1] > py) && px < a[0] + (b[0] - a[0]) * (py - a[1]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    inside
}

/// Clockwise and convex: every turn is to the right or straight. A vertex
/// between two collinear faces is only straight up to its rounding, which
/// at UTM coordinates is about 1e-9 m: the tolerance includes that.
fn is_convex(grid: &DualGrid, cell: &[u32]) -> bool {
    let n = cell.len();
    (0..n).all(|k| {
        let [a, b, c] = [k, (k + 1) % n, (k + 2) % n].map(|i| grid.vertices[cell[i] as usize]);
        let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        let cross = u[0] * w[1] - u[1] * w[0];
        let (lu, lw) = (u[0].hypot(u[1]), w[0].hypot(w[1]));
        let ulp = b[0].abs().max(b[1].abs()) * f64::EPSILON;
        cross <= 1e-9 * lu * lw + 8.0 * ulp * (lu + lw)
    })
}

#[test]
fn voronoi_cells_tile_the_mesh_and_contain_their_nodes() {
    for case in CASES {
        let mesh = mesh(case);
        let grid = voronoi_dual(mesh).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert_eq!(
            grid.cells.len(),
            mesh.nodes.len(),
            "{case}: one cell per node"
        );
        assert_eq!(grid.centres, mesh.nodes, "{case}: the centre is the node");

        let mut total = 0.0;
        for (c, cell) in grid.cells.iter().enumerate() {
            assert!(
                cell.len() >= 3,
                "{case}: cell {c} has {} vertices",
                cell.len()
            );
            let twice = twice_area(&grid, cell);
            assert!(
                twice < 0.0,
                "{case}: cell {c} is not clockwise (2A = {twice})"
            );
            total -= 0.5 * twice;
            assert!(
                contains(&grid, cell, mesh.nodes[c]),
                "{case}: cell {c} does not contain its node {:?}",
                mesh.nodes[c]
            );
        }
        let area = boundary_area(mesh);
        let relative = (total - area).abs() / area;
        assert!(
            relative < 1e-9,
            "{case}: cells sum to {total}, the mesh to {area} ({relative:e})"
        );

        // Unclipped cells are Voronoi cells: convex.
        let mut unclipped = 0;
        for (c, cell) in grid.cells.iter().enumerate() {
            if !grid.clipped[c] {
                unclipped += 1;
                assert!(
                    is_convex(&grid, cell),
                    "{case}: unclipped cell {c} is not convex: {cell:?}"
                );
            }
        }
        println!(
            "{case}: {} cells, {unclipped} unclipped (Voronoi), {} clipped",
            grid.cells.len(),
            grid.cells.len() - unclipped
        );
        assert!(
            unclipped * 2 > grid.cells.len(),
            "{case}: most cells are Voronoi cells"
        );
    }
}

#[test]
fn voronoi_cells_meet_vertex_to_vertex() {
    for case in CASES {
        let mesh = mesh(case);
        let grid = voronoi_dual(mesh).unwrap();
        // Every face is listed by two cells in opposite directions, except the
        // faces on the mesh boundary; a T-junction would leave unpaired
        // interior faces and make the unpaired length exceed the perimeter.
        let mut faces: HashMap<(u32, u32), usize> = HashMap::new();
        for cell in &grid.cells {
            for k in 0..cell.len() {
                *faces
                    .entry((cell[k], cell[(k + 1) % cell.len()]))
                    .or_default() += 1;
            }
        }
        assert!(
            faces.values().all(|&n| n == 1),
            "{case}: a face listed twice the same way"
        );
        let unpaired: f64 = faces
            .keys()
            .filter(|(a, b)| !faces.contains_key(&(*b, *a)))
            .map(|&(a, b)| {
                let (p, q) = (grid.vertices[a as usize], grid.vertices[b as usize]);
                (q[0] - p[0]).hypot(q[1] - p[1])
            })
            .sum();
        let perimeter = boundary_length(mesh);
        assert!(
            (unpaired - perimeter).abs() < 1e-9 * perimeter,
            "{case}: unpaired faces {unpaired}, perimeter {perimeter}"
        );
        // No zero-length face and no vertex repeated within a cell.
        for (c, cell) in grid.cells.iter().enumerate() {
            let mut sorted = cell.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(
                sorted.len(),
                cell.len(),
                "{case}: cell {c} repeats a vertex"
            );
        }
    }
}

#[test]
fn disv_records_are_one_per_line_numbered_and_clockwise() {
    for case in CASES {
        let mesh = mesh(case);
        let mut bytes = Vec::new();
        write_to(mesh, &mut bytes, Format::Disv, &WriteOptions::default()).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        let block = |name: &str| -> Vec<Vec<String>> {
            let start = text.find(&format!("BEGIN {name}\n")).unwrap() + name.len() + 7;
            let end = text.find(&format!("END {name}")).unwrap();
            text[start..end]
                .lines()
                .map(|l| l.split_whitespace().map(str::to_owned).collect())
                .collect()
        };
        assert!(text.contains(&format!("NCPL {}\n", mesh.triangles.len())));
        assert!(text.contains(&format!("NVERT {}\n", mesh.nodes.len())));
        let vertices = block("VERTICES");
        assert_eq!(vertices.len(), mesh.nodes.len());
        for (i, record) in vertices.iter().enumerate() {
            assert_eq!(record[0], (i + 1).to_string(), "{case}: vertex record {i}");
            // Full precision: the coordinates read back bit for bit.
            let xy = [
                record[1].parse::<f64>().unwrap(),
                record[2].parse::<f64>().unwrap(),
            ];
            assert_eq!(
                xy.map(f64::to_bits),
                mesh.nodes[i].map(f64::to_bits),
                "{case}"
            );
        }
        let cells = block("CELL2D");
        assert_eq!(cells.len(), mesh.triangles.len());
        for (t, record) in cells.iter().enumerate() {
            assert_eq!(record[0], (t + 1).to_string());
            assert_eq!(record[3], "3");
            let corners: Vec<u32> = record[4..]
                .iter()
                .map(|v| v.parse::<u32>().unwrap() - 1)
                .collect();
            let [a, b, c] = mesh.triangles[t];
            assert_eq!(
                corners,
                vec![a, c, b],
                "{case}: triangle {t} reversed to clockwise"
            );
        }
    }
}

#[test]
fn disv_top_must_be_above_bottom() {
    let mesh = mesh(CASES[0]);
    let options = WriteOptions {
        top: 0.0,
        botm: 1.0,
        ..WriteOptions::default()
    };
    let error = write_to(mesh, &mut Vec::new(), Format::Disv, &options).unwrap_err();
    assert!(error.to_string().contains("bottom"), "{error}");
}

#[test]
fn disv_layers_and_idomain_follow_the_domains() {
    let mesh = mesh("nested_three.json");
    let options = WriteOptions {
        top: 5.0,
        layer_botm: vec![-1.0, -2.5],
        active_domains: vec![2],
        ..WriteOptions::default()
    };
    for format in [Format::Disv, Format::DisvVoronoi] {
        let mut bytes = Vec::new();
        write_to(mesh, &mut bytes, format, &options).unwrap();
        let disv = mf6_support::parse_disv(&String::from_utf8(bytes).unwrap());
        assert_eq!(disv.nlay, 2);
        assert!(disv.top.iter().all(|&t| t == 5.0));
        assert!(disv.botm[0].iter().all(|&b| b == -1.0) && disv.botm[1].iter().all(|&b| b == -2.5));
        let expected: Vec<i32> = if format == Format::Disv {
            mesh.triangle_domain
                .iter()
                .map(|&d| i32::from(d == 2))
                .collect()
        } else {
            let mut active = vec![0; mesh.nodes.len()];
            for (t, &d) in mesh.triangles.iter().zip(&mesh.triangle_domain) {
                for &v in t {
                    if d == 2 {
                        active[v as usize] = 1;
                    }
                }
            }
            active
        };
        assert_eq!(disv.idomain, vec![expected.clone(), expected], "{format:?}");
    }
    let unknown = WriteOptions {
        active_domains: vec![42],
        ..WriteOptions::default()
    };
    let error = write_to(mesh, &mut Vec::new(), Format::Disv, &unknown).unwrap_err();
    assert!(error.to_string().contains("active domain 42"), "{error}");
    let rising = WriteOptions {
        layer_botm: vec![-1.0, 0.0],
        ..WriteOptions::default()
    };
    let error = write_to(mesh, &mut Vec::new(), Format::Disv, &rising).unwrap_err();
    assert!(error.to_string().contains("layer 2"), "{error}");
}

/// Per-domain elevations reach every cell: a triangle takes its domain's, a
/// Voronoi cell its node's lowest domain id's (found here from the
/// triangles, not from the dual); unlisted domains keep the constants.
#[test]
fn disv_elevations_follow_each_cells_domain() {
    use psmesh::export::DomainElevations;
    let mesh = mesh("nested_three.json");
    let options = WriteOptions {
        top: 5.0,
        layer_botm: vec![-1.0, -2.5],
        domain_elevations: vec![
            DomainElevations {
                domain: 3,
                top: 7.25,
                botm: vec![2.0, -4.0],
            },
            DomainElevations {
                domain: 2,
                top: 6.0,
                botm: vec![0.5, -3.0],
            },
        ],
        ..WriteOptions::default()
    };
    let of = |domain: i32| match domain {
        2 => (6.0, [0.5, -3.0]),
        3 => (7.25, [2.0, -4.0]),
        _ => (5.0, [-1.0, -2.5]),
    };
    let mut lowest = vec![i32::MAX; mesh.nodes.len()];
    for (t, &d) in mesh.triangles.iter().zip(&mesh.triangle_domain) {
        for &v in t {
            lowest[v as usize] = lowest[v as usize].min(d);
        }
    }
    for format in [Format::Disv, Format::DisvVoronoi] {
        let mut bytes = Vec::new();
        write_to(mesh, &mut bytes, format, &options).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        assert!(text.contains("  TOP\n    INTERNAL\n"), "{format:?}");
        let disv = mf6_support::parse_disv(&text);
        let domains: &[i32] = if format == Format::Disv {
            &mesh.triangle_domain
        } else {
            &lowest
        };
        assert_eq!(disv.top.len(), domains.len());
        let mut seen = [0usize; 4];
        for (c, &d) in domains.iter().enumerate() {
            let (top, botm) = of(d);
            assert_eq!(disv.top[c], top, "{format:?}: cell {c} of domain {d}");
            assert_eq!(
                [disv.botm[0][c], disv.botm[1][c]],
                botm,
                "{format:?}: cell {c} of domain {d}"
            );
            seen[d as usize] += 1;
        }
        assert!(seen[1..].iter().all(|&n| n > 0), "{format:?}: {seen:?}");
    }

    // Refused: a bottom above the domain's top, the wrong layer count, a
    // domain given twice, a domain that is not in the mesh.
    let with = |entries: Vec<DomainElevations>| WriteOptions {
        layer_botm: vec![-1.0, -2.5],
        domain_elevations: entries,
        ..WriteOptions::default()
    };
    let entry = |domain: i32, top: f64, botm: Vec<f64>| DomainElevations { domain, top, botm };
    for (options, named) in [
        (
            with(vec![entry(2, 0.0, vec![-1.0, 0.5])]),
            "layer 2 bottom 0.5 of domain 2",
        ),
        (
            with(vec![entry(3, 0.0, vec![1.0, -2.0])]),
            "layer 1 bottom 1 of domain 3",
        ),
        (
            with(vec![entry(2, 0.0, vec![-1.0])]),
            "domain 2 give 1 layer bottom(s), the grid has 2",
        ),
        (
            with(vec![
                entry(2, 0.0, vec![-1.0, -2.0]),
                entry(2, 0.0, vec![-1.0, -2.0]),
            ]),
            "domain 2 are given twice",
        ),
        (
            with(vec![entry(42, 0.0, vec![-1.0, -2.0])]),
            "domain 42, which is no domain",
        ),
    ] {
        for format in [Format::Disv, Format::DisvVoronoi] {
            let error = write_to(mesh, &mut Vec::new(), format, &options).unwrap_err();
            assert!(error.to_string().contains(named), "{format:?}: {error}");
        }
    }
}
