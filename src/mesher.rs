//! Options (with documented defaults) -> [`generate`] -> [`Mesh`] with its [`Report`].
//!
//! CONTRACT (shared by the FFI layer, the CLI and the tests; keep names stable).

use crate::geometry::{Geometry, GeometryError};

/// How interior points are generated (paper III.F).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InteriorMethod {
    /// The direct method (III.F.1, eq. 10-11): the centroid of a triangle is
    /// accepted when its practical spacing exceeds the smallest corner spacing.
    #[default]
    Direct,
}

/// Every knob of the mesher, each with a documented default.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Interior point method. Default: [`InteriorMethod::Direct`].
    pub method: InteriorMethod,
    /// The adjust parameter alpha of eq. (10), in [0.5, 2.0]. Default: 1.3.
    ///
    /// The paper gives alpha a range of 0.5 to 1.0. With alpha <= 1 the
    /// direct method stops refining a triangle once the mean distance from
    /// its centroid to its corners reaches the spacing, which leaves edges
    /// of 1.2 to 1.7 times the spacing: on the unit square with spacing 0.05
    /// alpha = 1.0 gives 606 triangles and a spacing efficiency tau of 0.79,
    /// alpha = 1.3 gives 940 triangles (an equilateral mesh has 924) and
    /// tau = 0.87, the best of the range; larger values over-refine (tau
    /// 0.85 at 1.5). psmesh therefore accepts alpha up to 2.0 and defaults
    /// to 1.3; values in [0.5, 1.0] reproduce the paper. The table comes from
    /// `cargo run --release --example alpha_study`.
    pub alpha: f64,
    /// Laplacian smoothing sweeps (eq. 14); 0 turns smoothing off. Default: 4.
    pub smoothing_iterations: u32,
    /// Relaxation factor beta of eq. (14), in (0, 1]. Default: 0.8.
    pub relaxation: f64,
    /// Multiplies every input spacing (as Gmsh's -clscale), > 0. Default: 1.0.
    pub spacing_factor: f64,
    /// Upper bound on the number of mesh nodes; reaching it stops point
    /// insertion and sets [`Report::budget_exhausted`]. Default: 50,000,000.
    pub max_nodes: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            method: InteriorMethod::Direct,
            alpha: 1.3,
            smoothing_iterations: 4,
            relaxation: 0.8,
            spacing_factor: 1.0,
            max_nodes: 50_000_000,
        }
    }
}

/// Wall-clock time of each stage, in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// Geometry validation.
    pub validation: f64,
    /// Boundary points by spacing and their insertion.
    pub boundary: f64,
    /// Lost edges, pseudo-points, exterior removal, pseudo-point removal.
    pub recovery: f64,
    /// Interior points.
    pub interior: f64,
    /// Laplacian smoothing and Delaunay flips.
    pub smoothing: f64,
    /// Building the output arrays.
    pub output: f64,
    /// Sum of all stages (the meshing time alone).
    pub total: f64,
}

/// Counts per stage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Data points referenced by rings or embedded features.
    pub input_points: usize,
    /// Points added on boundary edges by recursive midpoint insertion (eq. 5-6).
    pub boundary_points: usize,
    /// Boundary segments found missing after boundary-point insertion (counted each time one is found missing).
    pub lost_edges: usize,
    /// Pseudo-points inserted to recover lost edges.
    pub pseudo_points_added: usize,
    /// Pseudo-points removed again by a removal mode.
    pub pseudo_points_removed: usize,
    /// Pseudo-points kept because no removal mode was valid.
    pub pseudo_points_left: usize,
    /// Interior points inserted.
    pub interior_points: usize,
    /// Interior candidates rejected by the termination rule (III.F.3 as psmesh reads it).
    pub interior_rejected_near_boundary: usize,
    /// Interior candidates rejected because an existing node was too close.
    pub interior_rejected_too_close: usize,
    /// Node moves made by smoothing (summed over sweeps).
    pub smoothing_moves: usize,
    /// Node moves refused because they would invert or flatten a triangle.
    pub smoothing_refused: usize,
    /// Edge flips made to restore the Delaunay property.
    pub flips: usize,
    /// Input edges marked curved that were meshed as straight edges.
    pub curved_edges_as_straight: usize,
    /// True when [`Options::max_nodes`] stopped point insertion.
    pub budget_exhausted: bool,
    /// Nodes in the mesh.
    pub nodes: usize,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// Time of each stage.
    pub times: StageTimes,
}

/// One boundary edge of the mesh and where it comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundaryEdge {
    /// The two nodes, ordered so that `domain` lies on the left.
    pub nodes: [u32; 2],
    /// Domain id of the ring (0 for a segment of an embedded line).
    pub domain: i32,
    /// Ring position in the domain as given by the user (embedded line index when `domain == 0`).
    pub ring: u32,
    /// Edge position in the ring as given by the user (segment index for an embedded line).
    pub edge: u32,
}

/// The generated mesh: flat arrays, each with its invariant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Node coordinates (x, y), in the input frame.
    pub nodes: Vec<[f64; 2]>,
    /// Point spacing assigned to each node (`nodes.len()` values, all > 0).
    pub node_spacing: Vec<f64>,
    /// Triangles: three 0-based node indices, counter-clockwise, positive area.
    pub triangles: Vec<[u32; 3]>,
    /// Domain id of each triangle (`triangles.len()` values).
    pub triangle_domain: Vec<i32>,
    /// `neighbors[t][i]` is the triangle across the edge opposite `triangles[t][i]`,
    /// or [`crate::NO_NEIGHBOR`] on the mesh boundary. Links are symmetric.
    pub neighbors: Vec<[u32; 3]>,
    /// Boundary edges, one per ring use (an edge shared by two domains appears
    /// once for each, in opposite directions), then the embedded line segments.
    pub boundary_edges: Vec<BoundaryEdge>,
    /// What each stage did and how long it took.
    pub report: Report,
}

/// Why no mesh was made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The geometry breaks a rule of the format.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// An option is out of its range.
    #[error("option {name} = {value} is invalid: {rule}")]
    InvalidOption {
        /// Option name, as in [`Options`].
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A generated node (boundary point, pseudo-point) fell exactly on an
    /// existing node: the geometry has features closer than floating point
    /// can separate.
    #[error("a node at ({x}, {y}) (local frame) coincides with an existing node: {detail}")]
    CoincidentNodes {
        /// x of the new node, local frame.
        x: f64,
        /// y of the new node, local frame.
        y: f64,
        /// Which node it hit.
        detail: String,
    },
    /// A bounded loop ran out of work budget before the stage could finish.
    #[error("{stage}: limit reached: {detail}")]
    LimitReached {
        /// Stage name.
        stage: &'static str,
        /// What ran out.
        detail: String,
    },
    /// A mesh invariant was found broken: a bug in psmesh, reported rather than panicking.
    #[error("internal error in {stage}: {detail}")]
    Internal {
        /// Stage name.
        stage: &'static str,
        /// What broke.
        detail: String,
    },
}

impl Options {
    /// Checks every option against its documented range.
    pub fn validate(&self) -> Result<(), MeshError> {
        let bad = |name, value, rule| Err(MeshError::InvalidOption { name, value, rule });
        if !(0.5..=2.0).contains(&self.alpha) {
            return bad("alpha", self.alpha, "must be in [0.5, 2.0] (eq. 10)");
        }
        if !(self.relaxation > 0.0 && self.relaxation <= 1.0) {
            return bad("relaxation", self.relaxation, "must be in (0, 1] (eq. 14)");
        }
        if !(self.spacing_factor.is_finite() && self.spacing_factor > 0.0) {
            return bad(
                "spacing_factor",
                self.spacing_factor,
                "must be finite and > 0",
            );
        }
        if self.max_nodes < 3 || self.max_nodes > u32::MAX as usize / 4 {
            return bad(
                "max_nodes",
                self.max_nodes as f64,
                "must be in [3, 1073741823]",
            );
        }
        if self.smoothing_iterations > 1000 {
            return bad(
                "smoothing_iterations",
                self.smoothing_iterations as f64,
                "must be at most 1000",
            );
        }
        Ok(())
    }
}

/// Meshes `geometry` with `options`: validation, boundary points (III.C-D),
/// boundary integrity (III.E), interior points (III.F.1-3), smoothing
/// (III.F.4), output.
pub fn generate(geometry: &Geometry, options: &Options) -> Result<Mesh, MeshError> {
    use std::time::Instant;

    let started = Instant::now();
    options.validate()?;
    let valid = geometry.validate()?;
    let mut mesh = generate_valid(&valid, options)?;
    mesh.report.times.validation = started.elapsed().as_secs_f64() - mesh.report.times.total;
    mesh.report.times.total = started.elapsed().as_secs_f64();
    Ok(mesh)
}

/// Meshes a geometry that already passed validation.
pub fn generate_valid(
    valid: &crate::geometry::ValidGeometry,
    options: &Options,
) -> Result<Mesh, MeshError> {
    use crate::boundary::{insert_boundary_points, VertexKind};
    use crate::predicates::LocalFrame;
    use crate::recovery::{
        recover_lost_edges, remove_exterior, remove_pseudo_points, RecoveryCounts,
    };
    use crate::triangulation::Triangulation;
    use std::time::Instant;

    let started = Instant::now();
    options.validate()?;
    let mut report = Report {
        curved_edges_as_straight: valid.curved_edges,
        ..Report::default()
    };
    let mut clock = Instant::now();
    let lap = |clock: &mut Instant| {
        let now = Instant::now();
        let dt = now.duration_since(*clock).as_secs_f64();
        *clock = now;
        dt
    };

    // III.B: the bounding rectangle, in the local frame.
    let frame = LocalFrame::centred(valid.min, valid.max);
    let lo = frame.to_local(valid.min[0], valid.min[1]);
    let hi = frame.to_local(valid.max[0], valid.max[1]);
    let mut tri = Triangulation::with_bounds(lo, hi);
    let max_nodes = options
        .max_nodes
        .saturating_add(crate::triangulation::RECTANGLE_VERTICES as usize);

    // III.C-D: boundary points.
    let mut boundary =
        insert_boundary_points(valid, &frame, options.spacing_factor, max_nodes, &mut tri)?;
    report.input_points = boundary
        .kind
        .iter()
        .filter(|k| **k == VertexKind::Input)
        .count();
    report.boundary_points = boundary.boundary_points;
    report.times.boundary = lap(&mut clock);

    // III.E: boundary integrity.
    let mut recovery = RecoveryCounts::default();
    recover_lost_edges(&mut tri, &mut boundary, max_nodes, &mut recovery)?;
    remove_exterior(&mut tri, &boundary, valid)?;
    remove_pseudo_points(&mut tri, &mut boundary, &mut recovery)?;
    report.flips += legalize(&mut tri, "boundary recovery")?;
    tri.compact();
    report.lost_edges = recovery.lost_edges;
    report.pseudo_points_added = recovery.pseudo_points_added;
    report.pseudo_points_removed = recovery.pseudo_points_removed;
    report.pseudo_points_left = recovery.pseudo_points_left;
    report.times.recovery = lap(&mut clock);

    // III.F.1-3: interior points. Reserve for the expected node count so the
    // tables grow once instead of doubling (an equilateral triangle of side s
    // covers 0.433 s^2; a mesh has about half as many nodes as triangles).
    let expected_nodes: f64 = tri
        .live_triangles()
        .map(|t| {
            let [a, b, c] = tri.corners(t);
            let v = tri.triangles[t as usize].v;
            let s = (tri.spacing[v[0] as usize]
                + tri.spacing[v[1] as usize]
                + tri.spacing[v[2] as usize])
                / 3.0;
            0.5 * (b - a).perp_dot(c - a) / (0.433 * s * s) * 0.55
        })
        .sum();
    let room = max_nodes.saturating_sub(tri.vertex_count());
    tri.reserve((expected_nodes.max(0.0) as usize).min(room));
    match options.method {
        InteriorMethod::Direct => {
            let counts = crate::interior::insert_direct(
                &mut tri,
                &mut boundary.kind,
                options.alpha,
                max_nodes,
            );
            report.interior_points = counts.inserted;
            report.interior_rejected_near_boundary = counts.rejected_near_boundary;
            report.interior_rejected_too_close = counts.rejected_too_close;
            report.budget_exhausted = counts.budget_exhausted;
        }
    }
    let new_of_old = tri.reorder_spatially();
    boundary.renumber(&new_of_old);
    report.times.interior = lap(&mut clock);

    // III.F.4: smoothing and flips.
    let smooth = crate::smooth::smooth(
        &mut tri,
        &boundary.kind,
        options.smoothing_iterations,
        options.relaxation,
    )?;
    report.smoothing_moves = smooth.moves;
    report.smoothing_refused = smooth.refused;
    report.flips += smooth.flips;
    report.times.smoothing = lap(&mut clock);

    // Into the user's frame: input points take their exact input coordinates,
    // the others local + origin, rounded. Rounding can tip a nearly
    // cocircular quadrilateral, so the Delaunay property is restored once more
    // in the coordinates the mesh is returned in; orientation is re-checked.
    to_user_frame(&mut tri, &boundary, valid, &frame)?;
    report.flips += legalize(&mut tri, "output")?;
    tri.release_scratch();
    let mut mesh = build_output(tri, &boundary, valid)?;
    report.nodes = mesh.nodes.len();
    report.triangles = mesh.triangles.len();
    report.times.output = lap(&mut clock);
    report.times.total = started.elapsed().as_secs_f64();
    mesh.report = report;
    Ok(mesh)
}

/// Flip budget of a legalisation pass, per triangle.
const FLIPS_PER_TRIANGLE: usize = 64;

/// Restores the Delaunay property of the unconstrained edges; a flip budget
/// that runs out is reported as [`MeshError::LimitReached`] for `stage`.
pub(crate) fn legalize(
    tri: &mut crate::triangulation::Triangulation,
    stage: &'static str,
) -> Result<usize, MeshError> {
    tri.legalize_all(FLIPS_PER_TRIANGLE)
        .map_err(|flips| MeshError::LimitReached {
            stage,
            detail: format!("Delaunay flips did not settle after {flips} flips"),
        })
}

/// Moves every vertex of `tri` into the user's frame (see `generate_valid`)
/// and checks that every triangle is still counter-clockwise there.
fn to_user_frame(
    tri: &mut crate::triangulation::Triangulation,
    boundary: &crate::boundary::Boundary,
    valid: &crate::geometry::ValidGeometry,
    frame: &crate::predicates::LocalFrame,
) -> Result<(), MeshError> {
    use crate::predicates::{orient2d, Orientation};
    for p in tri.points.iter_mut() {
        *p = glam::DVec2::from(frame.to_user(*p));
    }
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        if v != crate::triangulation::NO_VERTEX {
            let p = valid.points[i];
            tri.points[v as usize] = glam::DVec2::new(p.x, p.y);
        }
    }
    for t in tri.live_triangles() {
        let [a, b, c] = tri.corners(t);
        if orient2d(a, b, c) != Orientation::CounterClockwise {
            return Err(MeshError::Internal {
                stage: "output",
                detail: format!(
                    "triangle {t} is not counter-clockwise after translation to the user frame"
                ),
            });
        }
    }
    Ok(())
}

/// Builds the flat output arrays: nodes renumbered densely in vertex order
/// (rectangle corners and removed vertices left out), triangles as in the
/// table; `tri` is already in the user's frame.
fn build_output(
    tri: crate::triangulation::Triangulation,
    boundary: &crate::boundary::Boundary,
    valid: &crate::geometry::ValidGeometry,
) -> Result<Mesh, MeshError> {
    use crate::geometry::EdgeKind;
    use crate::triangulation::NO_VERTEX;
    // The table is consumed array by array, so the output and the table are
    // never both whole in memory.
    let crate::triangulation::Triangulation {
        points,
        spacing,
        triangles,
        domain,
        ..
    } = tri;
    let mut node_of_vertex = vec![NO_VERTEX; points.len()];
    for t in &triangles {
        for &v in &t.v {
            node_of_vertex[v as usize] = 0;
        }
    }
    let used = node_of_vertex.iter().filter(|&&n| n == 0).count();
    let mut mesh = Mesh {
        nodes: Vec::with_capacity(used),
        node_spacing: Vec::with_capacity(used),
        ..Mesh::default()
    };
    for (v, slot) in node_of_vertex.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = mesh.nodes.len() as u32;
            mesh.nodes.push(points[v].to_array());
            mesh.node_spacing.push(spacing[v]);
        }
    }
    drop(points);
    drop(spacing);
    if let Some(t) = (0..triangles.len()).find(|&t| !triangles[t].is_alive() || domain[t] == 0) {
        return Err(MeshError::Internal {
            stage: "output",
            detail: format!("triangle slot {t} is dead or has no domain"),
        });
    }
    mesh.triangles = triangles
        .iter()
        .map(|tr| tr.v.map(|v| node_of_vertex[v as usize]))
        .collect();
    mesh.neighbors = triangles.iter().map(|tr| tr.n).collect();
    drop(triangles);
    mesh.triangle_domain = domain;
    mesh.triangle_domain.shrink_to_fit();
    let node = |v: u32| node_of_vertex[v as usize];
    let mut embedded = Vec::new();
    for chain in &boundary.chains {
        let edge = &valid.edges[chain.edge as usize];
        for u in &edge.uses {
            let mut push = |a: u32, b: u32| {
                mesh.boundary_edges.push(BoundaryEdge {
                    nodes: [node(a), node(b)],
                    domain: u.domain,
                    ring: u.ring,
                    edge: u.edge,
                })
            };
            if u.forward {
                chain.vertices.windows(2).for_each(|w| push(w[0], w[1]));
            } else {
                chain
                    .vertices
                    .windows(2)
                    .rev()
                    .for_each(|w| push(w[1], w[0]));
            }
        }
        if let EdgeKind::Embedded { line, segment } = edge.kind {
            for w in chain.vertices.windows(2) {
                embedded.push(BoundaryEdge {
                    nodes: [node(w[0]), node(w[1])],
                    domain: 0,
                    ring: line,
                    edge: segment,
                });
            }
        }
    }
    mesh.boundary_edges.extend(embedded);
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{
        EdgeKind, EdgeUse, GraphEdge, InputPoint, ValidDomain, ValidGeometry, ValidRing,
    };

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
            min,
            max,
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
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/geometries/concave_slots.json"
        ))
        .unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let ring: Vec<[f64; 3]> = json["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                [
                    p[0].as_f64().unwrap(),
                    p[1].as_f64().unwrap(),
                    p[2].as_f64().unwrap(),
                ]
            })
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

#[cfg(test)]
mod budget_tests {
    use super::tests::valid_from_rings;
    use super::*;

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
    fn interior_budget_is_reported_not_an_error() {
        let s = 0.01;
        let g = valid_from_rings(&[vec![
            [0.0, 0.0, s],
            [1.0, 0.0, s],
            [1.0, 1.0, s],
            [0.0, 1.0, s],
        ]]);
        let mesh = generate_valid(
            &g,
            &Options {
                max_nodes: 2_000,
                ..Options::default()
            },
        )
        .unwrap();
        assert!(mesh.report.budget_exhausted);
        assert!(mesh.nodes.len() <= 2_000);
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
}
