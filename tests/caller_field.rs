//! The caller's spacing fields (`Geometry::caller_fields`): a background
//! mesh, a function and a raster, each combined with the geometry's field
//! by the minimum and graded like it.
//!
//! - psmesh's own output as the background mesh gives the same mesh back;
//! - a function h = 0.01 + 0.1 |x - 0.5| is honoured: the triangle count
//!   within [0.85, 1.2] of the ideal count of the field;
//! - a raster gives the mesh of the function that interpolates it
//!   bilinearly;
//! - the errors name the place; the data points, rings, embedded lines,
//!   domain ids and the subset guarantee hold with a caller field.
//!
//! `cargo test --release --test caller_field -- --nocapture` prints the
//! figures.

mod common;

use common::{ring_edge_nodes, shared_case, verify_mesh};
use psmesh::{
    generate, BackgroundMesh, Geometry, GeometryError, Mesh, MeshError, Options, SpacingRaster,
};

/// The unit square with spacing `h` at its corners.
fn unit_square(h: f64) -> Geometry {
    let mut g = Geometry::new();
    for (x, y) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        g.add_point(x, y, h);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 2, 3], None).unwrap();
    g
}

/// The ideal triangle count of `mesh`'s field over the mesh: the integral
/// of 4 / (sqrt(3) h^2), h queried at the edge midpoints of every triangle.
fn ideal_count(mesh: &Mesh) -> f64 {
    let field = mesh
        .spacing_field
        .as_ref()
        .expect("the mesher keeps its field");
    let node = |n: u32| mesh.nodes[n as usize];
    let mut ideal = 0.0;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(node);
        let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
        let mut mean = 0.0;
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let h = field.at_user(0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]));
            mean += 1.0 / (h * h) / 3.0;
        }
        ideal += area * mean * 4.0 / 3f64.sqrt();
    }
    ideal
}

/// A deterministic stream of numbers in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The background mesh of a finished mesh: its nodes, triangles and the
/// spacing of every node.
fn background_of(mesh: &Mesh) -> BackgroundMesh {
    BackgroundMesh {
        nodes: mesh.nodes.clone(),
        triangles: mesh.triangles.clone(),
        spacing: mesh.node_spacing.clone(),
    }
}

/// The value of a background mesh at (x, y), linear in the triangle that
/// holds it (by a search of every triangle: the test's own reference).
fn background_value(mesh: &BackgroundMesh, x: f64, y: f64) -> Option<f64> {
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| mesh.nodes[v as usize]);
        let total = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        let w =
            |p: [f64; 2], q: [f64; 2]| ((p[0] - x) * (q[1] - y) - (p[1] - y) * (q[0] - x)) / total;
        let (wa, wb, wc) = (w(b, c), w(c, a), w(a, b));
        if wa >= -1e-12 && wb >= -1e-12 && wc >= -1e-12 {
            let h = t.map(|v| mesh.spacing[v as usize]);
            return Some(wa * h[0] + wb * h[1] + wc * h[2]);
        }
    }
    None
}

#[test]
fn own_output_as_background_gives_the_same_mesh_back() {
    // A graded field: a fine core inside a coarse frame.
    let geometry = shared_case("nested_three.json");
    let first = generate(&geometry, &Options::default()).unwrap();
    let background = background_of(&first);
    let mut again = geometry.clone();
    again.set_background_mesh(background.clone());
    let second = generate(&again, &Options::default()).unwrap();
    verify_mesh(&second, &again).unwrap();
    let ratio = second.nodes.len() as f64 / first.nodes.len() as f64;
    println!(
        "own output as background: {} nodes, then {} (ratio {ratio:.4})",
        first.nodes.len(),
        second.nodes.len()
    );
    assert!(
        (0.99..=1.01).contains(&ratio),
        "node count {} then {}",
        first.nodes.len(),
        second.nodes.len()
    );
    // At 1,000 random points: where the background is finer than the
    // geometry's own field, the field is the background's spacing (within
    // the 10 % the background is represented to); elsewhere it is the
    // geometry's.
    let own = first.spacing_field.as_ref().unwrap();
    let field = second.spacing_field.as_ref().unwrap();
    let mut random = Lcg(18);
    let (mut finer, mut worst) = (0usize, 0.0f64);
    for _ in 0..1000 {
        let (x, y) = (8.0 * random.next(), 8.0 * random.next());
        let wanted = background_value(&background, x, y).expect("inside the background");
        let geometry_h = own.at_user(x, y);
        let h = field.at_user(x, y);
        let expected = wanted.min(geometry_h);
        if wanted < geometry_h {
            finer += 1;
        }
        let error = (h - expected).abs() / expected;
        worst = worst.max(error);
        assert!(
            error <= 0.1,
            "at ({x}, {y}): field {h}, background {wanted}, geometry {geometry_h}"
        );
    }
    println!("  {finer} of 1000 points finer in the background; largest difference {worst:.4}");
}

#[test]
fn a_spacing_function_is_honoured() {
    let mut geometry = unit_square(0.2);
    geometry.set_spacing_function(|x, _| 0.01 + 0.1 * (x - 0.5).abs());
    let mesh = generate(&geometry, &Options::default()).unwrap();
    verify_mesh(&mesh, &geometry).unwrap();
    let ideal = ideal_count(&mesh);
    let ratio = mesh.triangles.len() as f64 / ideal;
    // The field is the function (within its 10 %) where the gradation
    // (0.2 > 0.1) does not lower it.
    let field = mesh.spacing_field.as_ref().unwrap();
    let mut random = Lcg(7);
    for _ in 0..1000 {
        let (x, y) = (random.next(), random.next());
        let wanted = 0.01 + 0.1 * (x - 0.5).abs();
        let h = field.at_user(x, y);
        assert!(
            (h - wanted).abs() <= 0.1 * wanted,
            "at ({x}, {y}): field {h}, function {wanted}"
        );
    }
    println!(
        "function 0.01 + 0.1 |x - 0.5|: {} triangles, ideal {ideal:.0}, ratio {ratio:.3}",
        mesh.triangles.len()
    );
    assert!((0.85..=1.2).contains(&ratio), "count ratio {ratio}");
}

#[test]
fn a_raster_gives_the_mesh_of_its_bilinear_function() {
    // A 20 x 20 raster over the unit square, a NaN-free ramp.
    let (nx, ny, c) = (20usize, 20usize, 0.05);
    let values: Vec<f64> = (0..nx * ny)
        .map(|k| {
            let (i, j) = (k % nx, k / nx);
            let (x, y) = ((i as f64 + 0.5) * c, (j as f64 + 0.5) * c);
            0.01 + 0.05 * ((x - 0.3).powi(2) + (y - 0.6).powi(2)).sqrt()
        })
        .collect();
    let raster = SpacingRaster {
        origin: [0.0, 0.0],
        cell_size: c,
        nx,
        ny,
        values: values.clone(),
    };
    // The same interpolation, written out: bilinear between the cell
    // centres, clamped to the outer centres.
    let bilinear = move |x: f64, y: f64| -> f64 {
        let fx = (x / c - 0.5).clamp(0.0, (nx - 1) as f64);
        let fy = (y / c - 0.5).clamp(0.0, (ny - 1) as f64);
        let i0 = (fx.floor() as usize).min(nx - 2);
        let j0 = (fy.floor() as usize).min(ny - 2);
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let v = |i: usize, j: usize| values[j * nx + i];
        (1.0 - tx) * (1.0 - ty) * v(i0, j0)
            + tx * (1.0 - ty) * v(i0 + 1, j0)
            + (1.0 - tx) * ty * v(i0, j0 + 1)
            + tx * ty * v(i0 + 1, j0 + 1)
    };
    let mut with_raster = unit_square(0.2);
    with_raster.set_spacing_raster(raster);
    let mut with_function = unit_square(0.2);
    with_function.set_spacing_function(bilinear);
    let a = generate(&with_raster, &Options::default()).unwrap();
    let b = generate(&with_function, &Options::default()).unwrap();
    verify_mesh(&a, &with_raster).unwrap();
    println!(
        "raster: {} nodes; its bilinear function: {} nodes",
        a.nodes.len(),
        b.nodes.len()
    );
    let bits =
        |m: &Mesh| -> Vec<[u64; 2]> { m.nodes.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert_eq!(bits(&a), bits(&b), "the nodes differ");
    assert_eq!(a.triangles, b.triangles, "the triangles differ");
}

#[test]
fn bad_caller_fields_are_refused_naming_the_place() {
    // A function returning NaN, 0 or a negative value: the point is named.
    for (bad, name) in [(f64::NAN, "NaN"), (0.0, "0"), (-1.0, "-1")] {
        let mut g = unit_square(0.1);
        g.set_spacing_function(move |x, y| if x > 0.5 && y > 0.5 { bad } else { 0.1 });
        match generate(&g, &Options::default()) {
            Err(MeshError::InvalidSpacingFunction { x, y, value }) => {
                assert!(x > 0.5 && y > 0.5);
                assert!(value.is_nan() == bad.is_nan());
                let message = MeshError::InvalidSpacingFunction { x, y, value }.to_string();
                assert!(message.contains(&format!("({x}, {y})")), "{message}");
                assert!(message.contains(name), "{message}");
            }
            other => panic!("a function returning {bad}: {other:?}"),
        }
    }
    // A raster of NaN only.
    let mut g = unit_square(0.1);
    g.set_spacing_raster(SpacingRaster {
        origin: [0.0, 0.0],
        cell_size: 0.5,
        nx: 2,
        ny: 2,
        values: vec![f64::NAN; 4],
    });
    let error = generate(&g, &Options::default()).unwrap_err();
    assert_eq!(
        error,
        MeshError::Geometry(GeometryError::RasterNoValidCell { nx: 2, ny: 2 })
    );
    // A raster with a negative cell: column and row named.
    g.set_spacing_raster(SpacingRaster {
        origin: [0.0, 0.0],
        cell_size: 0.5,
        nx: 2,
        ny: 2,
        values: vec![0.1, 0.1, -0.1, f64::NAN],
    });
    assert!(matches!(
        generate(&g, &Options::default()),
        Err(MeshError::Geometry(GeometryError::RasterValue {
            column: 0,
            row: 1,
            ..
        }))
    ));
    // A background mesh with an inverted triangle: the triangle named.
    let mut g = unit_square(0.1);
    g.set_background_mesh(BackgroundMesh {
        nodes: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        triangles: vec![[0, 1, 2], [0, 3, 2]],
        spacing: vec![0.1; 4],
    });
    let error = generate(&g, &Options::default()).unwrap_err();
    match &error {
        MeshError::Geometry(GeometryError::BackgroundMeshTriangle { triangle, .. }) => {
            assert_eq!(*triangle, 1);
            assert!(error.to_string().contains("triangle 1"), "{error}");
            assert!(error.to_string().contains("inverted"), "{error}");
        }
        other => panic!("inverted background triangle: {other:?}"),
    }
    // ... a node with a non-positive spacing, a triangle naming no node.
    g.set_background_mesh(BackgroundMesh {
        nodes: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
        triangles: vec![[0, 1, 2]],
        spacing: vec![0.1, 0.0, 0.1],
    });
    assert!(matches!(
        generate(&g, &Options::default()),
        Err(MeshError::Geometry(GeometryError::BackgroundMeshNode {
            node: 1,
            ..
        }))
    ));
    g.set_background_mesh(BackgroundMesh {
        nodes: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
        triangles: vec![[0, 1, 5]],
        spacing: vec![0.1; 3],
    });
    assert!(matches!(
        generate(&g, &Options::default()),
        Err(MeshError::Geometry(GeometryError::BackgroundMeshTriangle {
            triangle: 0,
            ..
        }))
    ));
}

#[test]
fn what_the_user_fixed_is_kept_with_a_caller_field() {
    // Three nested domains with an embedded point and line in the frame,
    // a function finer than the data points in a band across all three.
    let mut geometry = shared_case("nested_three.json");
    let well = geometry.add_point(1.4, 4.0, 0.4);
    let a = geometry.add_point(0.5, 0.5, 0.4);
    let b = geometry.add_point(1.5, 7.5, 0.4);
    geometry.add_embedded_point(well).unwrap();
    geometry.add_embedded_line(&[a, b]).unwrap();
    geometry.set_spacing_function(|x, y| 0.04 + 0.2 * (x + y - 8.0).abs());
    let whole = generate(&geometry, &Options::default()).unwrap();
    // Every data point a node, every ring and line a chain of edges,
    // orientation, Delaunay, areas (`common::verify_mesh`).
    verify_mesh(&whole, &geometry).unwrap();
    let mut ids: Vec<i32> = whole.triangle_domain.clone();
    ids.sort();
    ids.dedup();
    assert_eq!(ids, vec![1, 2, 3]);
    // Each domain meshed alone: the same interface nodes and triangles.
    for domain in [1, 2, 3] {
        let alone = generate(
            &geometry,
            &Options {
                domains: vec![domain],
                ..Options::default()
            },
        )
        .unwrap();
        assert!(alone.triangle_domain.iter().all(|&d| d == domain));
        assert_eq!(
            ring_edge_nodes(&alone, domain),
            ring_edge_nodes(&whole, domain),
            "domain {domain} alone differs along its rings"
        );
        let (x, w) = (
            alone.domain_mesh(domain).unwrap(),
            whole.domain_mesh(domain).unwrap(),
        );
        assert_eq!(x.triangles, w.triangles, "domain {domain} triangles");
    }
    // The same field and mesh with one worker thread and with four.
    let one = generate(
        &geometry,
        &Options {
            threads: 1,
            ..Options::default()
        },
    )
    .unwrap();
    let four = generate(
        &geometry,
        &Options {
            threads: 4,
            ..Options::default()
        },
    )
    .unwrap();
    let bits =
        |m: &Mesh| -> Vec<[u64; 2]> { m.nodes.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert_eq!(bits(&one), bits(&four));
    assert_eq!(one.triangles, four.triangles);
}

/// A JSON geometry naming a background mesh file (a VTU psmesh wrote,
/// relative to the geometry file) and an inline raster (`null` for no
/// constraint), and `psmesh mesh --background MESH.vtu`: the mesh of the
/// Rust API with the same fields.
#[test]
fn json_spacing_fields_and_the_cli_background_flag() {
    let dir = tempfile::tempdir().unwrap();
    // The background: a coarse square meshed, its spacing edited to a ramp.
    let mut coarse = generate(&unit_square(0.1), &Options::default()).unwrap();
    for (h, p) in coarse.node_spacing.iter_mut().zip(&coarse.nodes) {
        *h = 0.02 + 0.08 * p[0];
    }
    psmesh::export::write_vtu_file(&coarse, &dir.path().join("background.vtu")).unwrap();
    let square = r#"{"format": "psmesh-geometry", "version": 1,
        "points": [[0, 0, 0.2], [1, 0, 0.2], [1, 1, 0.2], [0, 1, 0.2]],
        "domains": [{"id": 1, "rings": [{"points": [0, 1, 2, 3]}]}]"#;
    let with_fields = format!(
        r#"{square}, "spacing_fields": {{"background_mesh": "background.vtu",
        "raster": {{"origin": [0, 0], "cell_size": 0.5, "nx": 2, "ny": 2,
                    "values": [null, 0.03, null, null]}}}}}}"#
    );
    let json_path = dir.path().join("square.json");
    std::fs::write(&json_path, with_fields).unwrap();
    let mut from_json = Geometry::from_json_file(&json_path).unwrap();
    // Named but not read: refused, naming the file.
    let error = generate(&from_json, &Options::default()).unwrap_err();
    assert!(error.to_string().contains("background.vtu"), "{error}");
    psmesh::export::read_background_mesh_file(&mut from_json).unwrap();
    let a = generate(&from_json, &Options::default()).unwrap();
    // The same fields through the API.
    let mut api = unit_square(0.2);
    api.set_background_mesh(background_of(&coarse));
    api.set_spacing_raster(SpacingRaster {
        origin: [0.0, 0.0],
        cell_size: 0.5,
        nx: 2,
        ny: 2,
        values: vec![f64::NAN, 0.03, f64::NAN, f64::NAN],
    });
    let b = generate(&api, &Options::default()).unwrap();
    assert_eq!(a.nodes.len(), b.nodes.len());
    assert_eq!(a.triangles, b.triangles);
    // Finer where the raster's cell (1, 0) is (0.03 against the ramp's
    // 0.06 to 0.1 there): more nodes than the background alone.
    let mut only_background = unit_square(0.2);
    only_background.set_background_mesh(background_of(&coarse));
    let c = generate(&only_background, &Options::default()).unwrap();
    assert!(a.nodes.len() > c.nodes.len() + 100);

    // The CLI: the plain square with --background.
    let plain = dir.path().join("plain.json");
    std::fs::write(&plain, format!("{square}}}")).unwrap();
    let out = dir.path().join("out.vtu");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_psmesh"))
        .args(["mesh", plain.to_str().unwrap(), "--background"])
        .arg(dir.path().join("background.vtu"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let written = psmesh::export::read_vtu_file(&out).unwrap();
    assert_eq!(written.nodes.len(), c.nodes.len());
    assert_eq!(written.triangles, c.triangles);
    // A file that cannot be read: exit status 1, the file named.
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_psmesh"))
        .args([
            "mesh",
            plain.to_str().unwrap(),
            "--background",
            "missing.vtu",
        ])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1), "an unreadable background");
    assert!(String::from_utf8_lossy(&run.stderr).contains("missing.vtu"));
}

/// The raster's interpolation: a cell's value at its centre, bilinear
/// between centres, constant beyond the outer centres, the valid cells
/// only next to a NaN, nothing outside the grid.
#[test]
fn raster_values_are_bilinear_between_cell_centres() {
    let raster = SpacingRaster {
        origin: [10.0, 20.0],
        cell_size: 2.0,
        nx: 3,
        ny: 2,
        values: vec![1.0, 2.0, 3.0, 4.0, f64::NAN, 6.0],
    };
    // Centres at x = 11, 13, 15 and y = 21, 23.
    assert_eq!(raster.value_at(11.0, 21.0), Some(1.0));
    assert_eq!(raster.value_at(13.0, 21.0), Some(2.0));
    assert_eq!(raster.value_at(12.0, 21.0), Some(1.5));
    assert_eq!(raster.value_at(10.0, 20.0), Some(1.0)); // beyond the outer centres
    assert_eq!(raster.value_at(16.0, 21.0), Some(3.0));
    // Next to the NaN cell (1, 1): the valid ones, weights rescaled.
    let v = raster.value_at(12.0, 22.0).unwrap();
    let expected = (0.25 * 1.0 + 0.25 * 2.0 + 0.25 * 4.0) / 0.75;
    assert!((v - expected).abs() < 1e-12, "{v} against {expected}");
    assert_eq!(raster.value_at(13.0, 23.0), None); // only the NaN centre weighs
    assert_eq!(raster.value_at(9.9, 21.0), None);
    assert_eq!(raster.value_at(11.0, 24.1), None);
}
