//! [`Mesh`]: the generated mesh as flat arrays, each with its invariant
//! written beside it. Everything downstream (quality, export, the C ABI)
//! reads a `Mesh` and never changes it.

use std::sync::Arc;

use crate::report::Report;
use crate::spacing::SpacingField;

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
    /// Quadratic (6-node) triangles, empty for a mesh of order 1. Triangle
    /// `t`'s corners are `triangles[t]` (counter-clockwise), then the
    /// mid-edge nodes of its edges 0-1, 1-2 and 2-0 (VTK's and Gmsh's
    /// order); the two triangles of an edge share its mid-edge node.
    pub triangles6: Vec<[u32; 6]>,
    /// Boundary edges, one per ring use (an edge shared by two domains appears
    /// once for each, in opposite directions), then the embedded line segments.
    pub boundary_edges: Vec<BoundaryEdge>,
    /// What each stage did and how long it took.
    pub report: Report,
    /// The spacing field the mesh was made for ([`SpacingField::at_user`]
    /// gives it at any point, in the user's units; `node_spacing` is its
    /// value at the nodes). `None` for a mesh not made by the mesher.
    pub spacing_field: Option<Arc<SpacingField>>,
}

/// One domain's own mesh, with its own node numbering (see
/// [`Mesh::domain_mesh`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DomainMesh {
    /// Domain id.
    pub domain: i32,
    /// Node coordinates, local numbering.
    pub nodes: Vec<[f64; 2]>,
    /// Point spacing of each local node.
    pub node_spacing: Vec<f64>,
    /// Triangles of the domain (local node indices, counter-clockwise), in
    /// the whole mesh's order.
    pub triangles: Vec<[u32; 3]>,
    /// `global_node[l]`: the whole mesh's node for local node `l`, ascending.
    pub global_node: Vec<u32>,
    /// `global_triangle[k]`: the whole mesh's triangle for local triangle `k`.
    pub global_triangle: Vec<u32>,
}

impl Mesh {
    /// The mesh of domain `domain` alone, for codes that store domains
    /// separately: its triangles with the nodes they use renumbered from 0
    /// in the order of the whole mesh's numbering, and the maps back to the
    /// whole mesh. `None` when no triangle has that domain id.
    pub fn domain_mesh(&self, domain: i32) -> Option<DomainMesh> {
        let mut local = vec![u32::MAX; self.nodes.len()];
        let mut global_triangle = Vec::new();
        for (t, &d) in self.triangle_domain.iter().enumerate() {
            if d == domain {
                global_triangle.push(t as u32);
                for &n in &self.triangles[t] {
                    local[n as usize] = 0;
                }
            }
        }
        if global_triangle.is_empty() {
            return None;
        }
        let mut global_node = Vec::new();
        for (n, slot) in local.iter_mut().enumerate() {
            if *slot == 0 {
                *slot = global_node.len() as u32;
                global_node.push(n as u32);
            }
        }
        Some(DomainMesh {
            domain,
            nodes: global_node
                .iter()
                .map(|&n| self.nodes[n as usize])
                .collect(),
            node_spacing: global_node
                .iter()
                .map(|&n| self.node_spacing[n as usize])
                .collect(),
            triangles: global_triangle
                .iter()
                .map(|&t| self.triangles[t as usize].map(|n| local[n as usize]))
                .collect(),
            global_node,
            global_triangle,
        })
    }
}
