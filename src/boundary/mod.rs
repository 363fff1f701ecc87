//! Boundary points by point spacing (III.C, eq. 5-6).
//!
//! Every edge of the global edge graph is discretised exactly once, so an
//! edge shared by two rings yields the same nodes for both. Each edge becomes
//! a [`Chain`] of vertices from its end `a` to its end `b`.
//!
//! Curved edges are meshed as straight ones in this version (the report
//! counts them); segmentation at special corner points and B-splines
//! (eq. 2-4) will replace [`subdivide_straight`] for curved chains.

pub mod bspline;
use crate::geometry::{EdgeKind, ValidGeometry};
use crate::mesher::MeshError;
use crate::predicates::LocalFrame;
use crate::triangulation::{InsertError, Triangulation, CONSTRAINED, NO_VERTEX, TRANSPARENT};
use glam::DVec2;

/// What a vertex of the triangle table stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexKind {
    /// A corner of the bounding rectangle (III.B); never in the output.
    Rectangle,
    /// An input data point.
    Input,
    /// A point added on an edge by eq. (5-6).
    Boundary,
    /// A pseudo-point added on a lost edge (III.E.1).
    Pseudo,
    /// An interior point (III.F).
    Interior,
    /// A vertex removed again (a pseudo-point taken out by a removal mode).
    Removed,
}

impl VertexKind {
    /// True for vertices that smoothing must not move.
    pub fn is_fixed(self) -> bool {
        !matches!(self, VertexKind::Interior)
    }
}

/// The vertices of one edge of the global edge graph, from `a` to `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Index of the edge in [`ValidGeometry::edges`].
    pub edge: u32,
    /// Vertex ids from the edge's end `a` to its end `b`.
    pub vertices: Vec<u32>,
    /// Flags every segment of the chain carries in the triangle table.
    pub flags: u8,
}

/// Result of the boundary stage.
#[derive(Debug, Clone)]
pub struct Boundary {
    /// Vertex id of every input point (NO_VERTEX for points no ring or feature uses).
    pub vertex_of_input: Vec<u32>,
    /// One chain per graph edge, same order as [`ValidGeometry::edges`].
    pub chains: Vec<Chain>,
    /// Kind of every vertex of the triangle table.
    pub kind: Vec<VertexKind>,
    /// Points added on edges by eq. (5-6).
    pub boundary_points: usize,
}

impl Boundary {
    /// Applies a vertex renumbering (`new_of_old[v]` is the new id of `v`).
    pub fn renumber(&mut self, new_of_old: &[u32]) {
        for v in self.vertex_of_input.iter_mut() {
            if *v != NO_VERTEX {
                *v = new_of_old[*v as usize];
            }
        }
        for chain in &mut self.chains {
            for v in chain.vertices.iter_mut() {
                *v = new_of_old[*v as usize];
            }
        }
        let old = self.kind.clone();
        for (v, k) in old.into_iter().enumerate() {
            self.kind[new_of_old[v] as usize] = k;
        }
    }
}

/// Appends to `out` the points eq. (5-6) places strictly between `a` and `b`,
/// in order from `a` to `b`, each with its spacing.
///
/// The midpoint m of an edge is accepted when its practical spacing
/// ps'(m) = (|am| + |mb|) / 2 (eq. 5) exceeds min(ps(a), ps(b)); it then gets
/// ps(m) = (ps(a)|mb| + ps(b)|am|) / (|am| + |mb|) (eq. 6) and both halves are
/// treated the same way. Recursion depth is bounded by `max_depth` and the
/// length of `out` by `max_points`; either bound makes it return false.
pub fn subdivide_straight(
    a: DVec2,
    spacing_a: f64,
    b: DVec2,
    spacing_b: f64,
    max_depth: u32,
    max_points: usize,
    out: &mut Vec<(DVec2, f64)>,
) -> bool {
    if max_depth == 0 || out.len() >= max_points {
        return false;
    }
    let m = 0.5 * (a + b);
    let am = a.distance(m);
    let mb = m.distance(b);
    let practical = 0.5 * (am + mb); // eq. (5)
    if practical <= spacing_a.min(spacing_b) || am + mb == 0.0 {
        return true;
    }
    let spacing_m = (spacing_a * mb + spacing_b * am) / (am + mb); // eq. (6)
    if !subdivide_straight(a, spacing_a, m, spacing_m, max_depth - 1, max_points, out) {
        return false;
    }
    out.push((m, spacing_m));
    subdivide_straight(m, spacing_m, b, spacing_b, max_depth - 1, max_points, out)
}

/// Recursion bound of eq. (5-6): 2^60 pieces per edge is far beyond any budget.
const MAX_SUBDIVISION_DEPTH: u32 = 60;

/// Creates the vertices of all input points and boundary points and inserts
/// them into the triangle table (III.D), edge by edge.
pub fn insert_boundary_points(
    valid: &ValidGeometry,
    frame: &LocalFrame,
    spacing_factor: f64,
    max_nodes: usize,
    tri: &mut Triangulation,
) -> Result<Boundary, MeshError> {
    let mut kind = vec![VertexKind::Rectangle; tri.vertex_count()];
    let mut vertex_of_input = vec![NO_VERTEX; valid.points.len()];
    let mut chains = Vec::with_capacity(valid.edges.len());
    let mut boundary_points = 0usize;
    let mut pieces: Vec<(DVec2, f64)> = Vec::new();

    let mut add_input = |tri: &mut Triangulation,
                         kind: &mut Vec<VertexKind>,
                         index: u32|
     -> Result<u32, MeshError> {
        let slot = &mut vertex_of_input[index as usize];
        if *slot != NO_VERTEX {
            return Ok(*slot);
        }
        let p = valid.points[index as usize];
        let v = tri.push_vertex(frame.to_local(p.x, p.y), p.spacing * spacing_factor);
        kind.push(VertexKind::Input);
        insert_checked(tri, v)?;
        *slot = v;
        Ok(v)
    };

    for (e, edge) in valid.edges.iter().enumerate() {
        let va = add_input(tri, &mut kind, edge.a)?;
        let vb = add_input(tri, &mut kind, edge.b)?;
        pieces.clear();
        let (pa, pb) = (tri.point(va), tri.point(vb));
        let (sa, sb) = (tri.spacing[va as usize], tri.spacing[vb as usize]);
        let room = max_nodes.saturating_sub(tri.vertex_count());
        if !subdivide_straight(pa, sa, pb, sb, MAX_SUBDIVISION_DEPTH, room, &mut pieces) {
            return Err(MeshError::LimitReached {
                stage: "boundary points",
                detail: format!(
                    "edge between input points {} and {}: more than max_nodes = {max_nodes} nodes on the boundary alone (spacing too small for the budget)",
                    edge.a, edge.b
                ),
            });
        }
        let mut vertices = Vec::with_capacity(pieces.len() + 2);
        vertices.push(va);
        for &(p, s) in &pieces {
            let v = tri.push_vertex(p, s);
            kind.push(VertexKind::Boundary);
            insert_checked(tri, v)?;
            vertices.push(v);
        }
        vertices.push(vb);
        boundary_points += pieces.len();
        let flags = match edge.kind {
            EdgeKind::Ring => CONSTRAINED,
            EdgeKind::Embedded { .. } => CONSTRAINED | TRANSPARENT,
        };
        chains.push(Chain {
            edge: e as u32,
            vertices,
            flags,
        });
    }
    for &p in &valid.embedded_points {
        add_input(tri, &mut kind, p)?;
    }
    Ok(Boundary {
        vertex_of_input,
        chains,
        kind,
        boundary_points,
    })
}

/// Inserts a vertex, turning a coincidence into a typed error.
pub(crate) fn insert_checked(tri: &mut Triangulation, v: u32) -> Result<(), MeshError> {
    match tri.insert_vertex(v) {
        Ok(()) => Ok(()),
        Err(InsertError::Duplicate { existing }) => Err(MeshError::CoincidentNodes {
            x: tri.point(v).x,
            y: tri.point(v).y,
            detail: format!("a generated node coincides with node {existing}"),
        }),
        Err(InsertError::Outside) => Err(MeshError::Internal {
            stage: "boundary points",
            detail: "a point fell outside the bounding rectangle".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_spacing_halves_until_met() {
        let mut out = Vec::new();
        assert!(subdivide_straight(
            DVec2::ZERO,
            0.05,
            DVec2::X,
            0.05,
            60,
            1000,
            &mut out
        ));
        // 1 -> 0.5 -> ... -> 0.0625: 16 pieces (ps' = 0.03125 <= 0.05 stops)
        assert_eq!(out.len(), 15);
        for w in out.windows(2) {
            assert!((w[1].0.x - w[0].0.x - 0.0625).abs() < 1e-15);
        }
    }

    #[test]
    fn graded_spacing_interpolates_by_length() {
        let mut out = Vec::new();
        assert!(subdivide_straight(
            DVec2::ZERO,
            0.01,
            DVec2::X,
            0.5,
            60,
            1000,
            &mut out
        ));
        // denser near a
        assert!(out[0].0.x < 0.05);
        for w in out.windows(2) {
            assert!(w[1].0.x > w[0].0.x);
            assert!(w[1].1 >= w[0].1);
        }
        let mid = out.iter().find(|(p, _)| (p.x - 0.5).abs() < 1e-12).unwrap();
        assert!((mid.1 - 0.255).abs() < 1e-12);
    }
}
