//! End-to-end tests of the stage order on small geometries built without
//! validation.

pub(crate) mod cases {
    use crate::geometry::{
        EdgeKind, EdgeUse, GraphEdge, InputPoint, ValidDomain, ValidGeometry, ValidRing,
    };
    use crate::mesh::Mesh;
    use crate::mesher::{generate_valid, Options};

    /// One domain (id 1) from canonical rings of (x, y, spacing), no validation.
    pub(crate) fn valid_from_rings(rings: &[Vec<[f64; 3]>]) -> ValidGeometry {
        let mut points = Vec::new();
        let mut edges = Vec::new();
        let mut valid_rings = Vec::new();
        for (r, ring) in rings.iter().enumerate() {
            let base = points.len() as u32;
            let n = ring.len() as u32;
            let mut ring_edges = Vec::new();
            for (k, p) in ring.iter().enumerate() {
                points.push(InputPoint {
                    x: p[0],
                    y: p[1],
                    spacing: p[2],
                });
                let k = k as u32;
                ring_edges.push((edges.len() as u32, true));
                edges.push(GraphEdge {
                    a: base + k,
                    b: base + (k + 1) % n,
                    left_domain: Some(1),
                    right_domain: None,
                    curved: false,
                    kind: EdgeKind::Ring,
                    uses: vec![EdgeUse {
                        domain: 1,
                        ring: r as u32,
                        edge: k,
                        forward: true,
                    }],
                });
            }
            valid_rings.push(ValidRing {
                input_ring: r as u32,
                reversed: false,
                points: (base..base + n).collect(),
                edges: ring_edges,
            });
        }
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for p in &points {
            min = [min[0].min(p.x), min[1].min(p.y)];
            max = [max[0].max(p.x), max[1].max(p.y)];
        }
        ValidGeometry {
            points,
            edges,
            domains: vec![ValidDomain {
                id: 1,
                rings: valid_rings,
            }],
            embedded_points: vec![],
            curved_edges: 0,
            segmentation: Default::default(),
            line_splits: Vec::new(),
            ring_splits: Vec::new(),
            crossings: Vec::new(),
            clipped_pieces: Vec::new(),
            repaired: None,
            min,
            max,
            caller_fields: Default::default(),
        }
    }

    fn ring_area(ring: &[[f64; 3]]) -> f64 {
        (0..ring.len())
            .map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                0.5 * (a[0] * b[1] - b[0] * a[1])
            })
            .sum()
    }

    fn check(mesh: &Mesh, area: f64) {
        let mut sum = 0.0;
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|v| glam::DVec2::from(mesh.nodes[v as usize]));
            let o = crate::predicates::orient2d_value(a, b, c);
            assert!(o > 0.0, "triangle {t:?} not CCW");
            sum += 0.5 * (b - a).perp_dot(c - a);
        }
        assert!((sum - area).abs() < 1e-9 * area, "area {sum} != {area}");
        for (t, n) in mesh.neighbors.iter().enumerate() {
            for &nb in n {
                if nb != crate::NO_NEIGHBOR {
                    assert!(mesh.neighbors[nb as usize].contains(&(t as u32)));
                }
            }
        }
    }

    #[test]
    fn square_end_to_end() {
        let s = 0.05;
        let g = valid_from_rings(&[vec![
            [0.0, 0.0, s],
            [1.0, 0.0, s],
            [1.0, 1.0, s],
            [0.0, 1.0, s],
        ]]);
        let mesh = generate_valid(&g, &Options::default()).unwrap();
        check(&mesh, 1.0);
        assert!(mesh.triangles.len() > 300, "{:?}", mesh.report);
        eprintln!("{:?}", mesh.report);
    }

    #[test]
    fn square_with_hole_end_to_end() {
        let s = 0.05;
        let g = valid_from_rings(&[
            vec![[0.0, 0.0, s], [1.0, 0.0, s], [1.0, 1.0, s], [0.0, 1.0, s]],
            vec![[0.3, 0.3, s], [0.3, 0.7, s], [0.7, 0.7, s], [0.7, 0.3, s]],
        ]);
        let mesh = generate_valid(&g, &Options::default()).unwrap();
        check(&mesh, 1.0 - 0.16);
        eprintln!("{:?}", mesh.report);
    }

    #[test]
    fn concave_slots_end_to_end() {
        let geometry = crate::geometry::Geometry::from_json_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/geometries/concave_slots.json"
        )))
        .unwrap();
        let ring: Vec<[f64; 3]> = geometry
            .points
            .iter()
            .map(|p| [p.x, p.y, p.spacing])
            .collect();
        let area = ring_area(&ring);
        let g = valid_from_rings(&[ring]);
        let mesh = generate_valid(&g, &Options::default()).unwrap();
        check(&mesh, area);
    }

    #[test]
    fn staggered_slot_loses_and_recovers_edges() {
        // A narrow slot whose two sides are discretised with different spacings:
        // the points of one side fall opposite the middle of the other side's
        // pieces and encroach on them.
        let ring = vec![
            [0.0, 0.0, 0.5],
            [4.0, 0.0, 0.5],
            [4.0, 4.0, 0.5],
            [0.0, 4.0, 0.5],
            [0.0, 2.05, 0.5],
            [3.0, 2.02, 0.05],
            [3.0, 1.98, 0.05],
            [0.0, 1.95, 0.13],
        ];
        let area = ring_area(&ring);
        let g = valid_from_rings(&[ring]);
        let mesh = generate_valid(&g, &Options::default()).unwrap();
        check(&mesh, area);
        eprintln!("{:?}", mesh.report);
        assert!(mesh.report.lost_edges > 0);
        assert!(mesh.report.pseudo_points_added > 0);
        assert_eq!(
            mesh.report.pseudo_points_added,
            mesh.report.pseudo_points_removed + mesh.report.pseudo_points_left
        );
    }
}

mod budget {
    use super::cases::valid_from_rings;
    use crate::error::MeshError;
    use crate::mesher::{generate_valid, Options};

    #[test]
    fn tiny_spacing_hits_the_node_budget_quickly() {
        let s = 1e-12;
        let g = valid_from_rings(&[vec![
            [0.0, 0.0, s],
            [1.0, 0.0, s],
            [1.0, 1.0, s],
            [0.0, 1.0, s],
        ]]);
        let err = generate_valid(
            &g,
            &Options {
                max_nodes: 10_000,
                ..Options::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                MeshError::LimitReached {
                    stage: "boundary points",
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn interior_budget_refuses_at_once_or_stops_insertion() {
        let s = 0.01;
        let g = valid_from_rings(&[vec![
            [0.0, 0.0, s],
            [1.0, 0.0, s],
            [1.0, 1.0, s],
            [0.0, 1.0, s],
        ]]);
        let full = generate_valid(&g, &Options::default()).unwrap();
        let n = full.nodes.len();
        // Predicted far above the budget: refused before the interior stage.
        let err = generate_valid(
            &g,
            &Options {
                max_nodes: 2_000,
                ..Options::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                MeshError::LimitReached {
                    stage: "interior points",
                    ..
                }
            ) && err.to_string().contains("max_nodes = 2000"),
            "{err}"
        );
        // A budget just below the count: refused (prediction above it) or
        // insertion stops there (prediction below it); never more nodes.
        match generate_valid(
            &g,
            &Options {
                max_nodes: n - 1,
                ..Options::default()
            },
        ) {
            Ok(mesh) => {
                assert!(mesh.report.budget_exhausted);
                assert!(mesh.nodes.len() < n);
                let area: f64 = mesh
                    .triangles
                    .iter()
                    .map(|t| {
                        let [a, b, c] = t.map(|v| glam::DVec2::from(mesh.nodes[v as usize]));
                        0.5 * (b - a).perp_dot(c - a)
                    })
                    .sum();
                assert!((area - 1.0).abs() < 1e-9);
            }
            Err(MeshError::LimitReached { stage, .. }) => assert_eq!(stage, "interior points"),
            Err(other) => panic!("{other}"),
        }
    }
}

mod field_caps {
    use super::super::{boundary_settings, boundary_stage, field, output};
    use crate::boundary::{along_chain, chain_distances, FieldCaps};
    use crate::mesher::Options;
    use crate::report::Report;
    use crate::spacing::FieldCursor;
    use crate::triangulation::RECTANGLE_VERTICES;

    /// The caps a boundary is placed again with give, along every straight
    /// edge, the field's own value at every point of the edge (to rounding:
    /// the field is linear along each segment of the chain, a side of its
    /// background), and at every input point its value exactly; on a
    /// shared case whose field caps its first boundary and on a square
    /// graded from a corner.
    #[test]
    fn read_off_the_chains_they_are_the_field_along_every_straight_edge() {
        let shared = crate::geometry::Geometry::from_json_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/geometries/ratio_holes.json"
        )))
        .unwrap()
        .validate()
        .unwrap();
        let graded = super::cases::valid_from_rings(&[vec![
            [0.0, 0.0, 1e-3],
            [1.0, 0.0, 0.5],
            [1.0, 1.0, 0.5],
            [0.0, 1.0, 0.5],
        ]]);
        for valid in [shared, graded] {
            let options = Options::default();
            let frame = output::frame_of(&valid);
            let max_nodes = options.max_nodes + RECTANGLE_VERTICES as usize;
            let settings = boundary_settings(&options, max_nodes);
            let mut report = Report::default();
            let stage =
                boundary_stage(&valid, &frame, &settings, max_nodes, None, &mut report).unwrap();
            let (field, known) =
                field::build(&stage.tri, &stage.boundary, &valid, &frame, &options, None).unwrap();
            assert!(field::caps_boundary(&stage.tri, &field, &known, &settings));
            let caps = FieldCaps::new(&field, &stage.boundary, &stage.tri, &known, true);
            let mut cursor = FieldCursor::new(&field);
            for (i, p) in valid.points.iter().enumerate() {
                let h = caps.inputs[i];
                if !h.is_nan() {
                    let at = cursor.at(frame.to_local(p.x, p.y));
                    assert_eq!(h.to_bits(), at.to_bits(), "input point {i}");
                }
            }
            let (mut edges, mut samples, mut worst) = (0, 0, 0.0f64);
            for (e, edge) in valid.edges.iter().enumerate() {
                let Some(nodes) = &caps.chains[e] else {
                    continue;
                };
                let (mut pa, mut pb) = (
                    frame.to_local(
                        valid.points[edge.a as usize].x,
                        valid.points[edge.a as usize].y,
                    ),
                    frame.to_local(
                        valid.points[edge.b as usize].x,
                        valid.points[edge.b as usize].y,
                    ),
                );
                if pb.x.total_cmp(&pa.x).then(pb.y.total_cmp(&pa.y)).is_lt() {
                    std::mem::swap(&mut pa, &mut pb);
                }
                let along = chain_distances(nodes, pa, pb).expect("the chain runs along its edge");
                let length = pa.distance(pb);
                edges += 1;
                for k in 0..=200 {
                    let s = length * k as f64 / 200.0;
                    let want = cursor.at(pa + (pb - pa) * (s / length));
                    let got = along_chain(&along, s);
                    worst = worst.max((got - want).abs() / want);
                    samples += 1;
                }
            }
            // The refinement split some of the sides the chains run along.
            let split = stage
                .boundary
                .chains
                .iter()
                .zip(&caps.chains)
                .filter(|(c, nodes)| nodes.as_ref().is_some_and(|n| n.len() > c.vertices.len()))
                .count();
            eprintln!("{edges} straight chains, {split} with sides split by the refinement");
            assert!(edges > 0 && split > 0);
            assert!(
                worst < 1e-9,
                "{worst} over {samples} samples of {edges} edges"
            );
        }
    }
}
