//! The quality method's first step where a domain's spacing is uniform: the
//! points of an equilateral lattice of side h, which frontal-Delaunay
//! placement and the clean-up then join to the boundary.
//!
//! ```text
//!     o   o   o   o   o        rows h sqrt(3) / 2 apart, every other row
//!       o   o   o   o          shifted by h / 2: every Delaunay triangle
//!     o   o   o   o   o        between them is equilateral of side h
//!    ~~~~~~~~~~~~~~~~~~~~~~~   boundary: lattice points keep
//!                              [`VERTEX_CLEARANCE`] x h from every node
//!                              and [`EDGE_CLEARANCE`] x h from every
//!                              constrained edge
//! ```
//!
//! The lattice is laid only when every node of the domain's table has a
//! spacing within [`UNIFORMITY`] of the smallest (a disk, a plate of one
//! spacing): there the lattice is the ideal mesh, and it is built in one
//! batch (BRIO order) instead of one frontal step per point. Elsewhere the
//! frontal placement alone fills the domain. The lattice's origin is the
//! corner of the nodes' bounding box, so the same geometry in any frame gets
//! the same points relative to it.

use super::InteriorCounts;
use crate::error::MeshError;
use crate::spacing::FieldCursor;
use crate::triangulation::{Triangulation, VertexKind, CONSTRAINED, RECTANGLE_VERTICES};
use glam::DVec2;

/// The lattice is laid when the largest spacing of the domain's nodes is at
/// most this times the smallest.
pub const UNIFORMITY: f64 = 1.05;

/// A lattice point closer than this times h to an existing node is left out.
pub const VERTEX_CLEARANCE: f64 = 0.8;

/// A lattice point closer than this times h to a constrained edge is left out.
pub const EDGE_CLEARANCE: f64 = 0.7;

/// Every lattice point is moved by at most this times h/2 in x and y, by a
/// hash of its row and column: four points of an exact lattice are often
/// cocircular (any rectangle of it), and each such incircle test would take
/// the slow exact path of the predicates while the triangulation is built.
/// The moves are far below anything a shape measure sees.
pub const JITTER: f64 = 1e-6;

/// A deterministic offset in [-1/2, 1/2)^2 for lattice point (i, j).
fn jitter(i: usize, j: usize) -> DVec2 {
    let mut z = (i as u64) << 32 ^ j as u64;
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    let unit = |bits: u64| (bits & 0xFFFF_FFFF) as f64 / 4_294_967_296.0 - 0.5;
    DVec2::new(unit(z), unit(z >> 32))
}

/// Row spacing of the lattice over its side.
const ROW_HEIGHT: f64 = 0.866_025_403_784_438_6; // sqrt(3) / 2

/// A uniform grid of cells of side `cell` over the box at `lo`, listing per
/// cell the existing nodes and the constrained edges whose bounding box
/// meets it (compressed rows: `start[c]..start[c + 1]` into `items`).
struct ClearanceGrid {
    lo: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<Item>,
}

#[derive(Clone, Copy)]
enum Item {
    Node(DVec2),
    Edge(DVec2, DVec2),
}

impl ClearanceGrid {
    fn new(lo: DVec2, hi: DVec2, cell: f64, nodes: &[DVec2], edges: &[(DVec2, DVec2)]) -> Self {
        let nx = (((hi.x - lo.x) / cell).ceil() as usize).max(1) + 1;
        let ny = (((hi.y - lo.y) / cell).ceil() as usize).max(1) + 1;
        let mut grid = Self {
            lo,
            cell,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: Vec::new(),
        };
        // Two passes over the same cell lists: count, then fill.
        let cells_of = |item: &Item, f: &mut dyn FnMut(usize)| {
            let (a, b) = match *item {
                Item::Node(p) => (p, p),
                Item::Edge(p, q) => (p.min(q), p.max(q)),
            };
            let (x0, y0) = grid.cell_of(a);
            let (x1, y1) = grid.cell_of(b);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    f(y * grid.nx + x);
                }
            }
        };
        let all: Vec<Item> = nodes
            .iter()
            .map(|&p| Item::Node(p))
            .chain(edges.iter().map(|&(p, q)| Item::Edge(p, q)))
            .collect();
        let mut count = vec![0u32; nx * ny];
        for item in &all {
            cells_of(item, &mut |c| count[c] += 1);
        }
        let mut start = vec![0u32; nx * ny + 1];
        for c in 0..nx * ny {
            start[c + 1] = start[c] + count[c];
        }
        let mut fill = start.clone();
        let mut items = vec![Item::Node(DVec2::ZERO); start[nx * ny] as usize];
        for item in &all {
            cells_of(item, &mut |c| {
                items[fill[c] as usize] = *item;
                fill[c] += 1;
            });
        }
        grid.start = start;
        grid.items = items;
        grid
    }

    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let q = ((p - self.lo) / self.cell).max(DVec2::ZERO);
        (
            (q.x as usize).min(self.nx - 1),
            (q.y as usize).min(self.ny - 1),
        )
    }

    /// True when `p` keeps `node_gap` from every node and `edge_gap` from
    /// every edge of the grid (both at most the cell side).
    fn is_clear(&self, p: DVec2, node_gap: f64, edge_gap: f64) -> bool {
        let (cx, cy) = self.cell_of(p);
        for y in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            for x in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                let c = y * self.nx + x;
                for item in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    let close = match *item {
                        Item::Node(q) => p.distance_squared(q) < node_gap * node_gap,
                        Item::Edge(a, b) => {
                            let ab = b - a;
                            let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                            p.distance_squared(a + t * ab) < edge_gap * edge_gap
                        }
                    };
                    if close {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// Lays the equilateral lattice in a domain table whose nodes all have
/// about the same spacing (see the module's text); does nothing elsewhere.
/// Stops at `max_nodes` vertices.
pub fn insert_lattice(
    tri: &mut Triangulation,
    field: &FieldCursor<'_>,
    max_nodes: usize,
) -> Result<InteriorCounts, MeshError> {
    let mut counts = InteriorCounts::default();
    // The field inside must be as uniform as the nodes (a feature-size or
    // gradation limit inside the domain asks for more than one lattice).
    let domain = tri.live_triangles().next().map(|t| tri.domain(t));
    let uniform_inside = domain
        .and_then(|d| field.field().range_in_domain(d))
        .is_some_and(|(lo, hi)| lo > 0.0 && hi <= UNIFORMITY * lo);
    if !uniform_inside {
        return Ok(counts);
    }
    let n = tri.vertex_count() as u32;
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    let (mut smallest, mut largest, mut sum) = (f64::INFINITY, 0.0f64, 0.0);
    let mut nodes = Vec::new();
    for v in RECTANGLE_VERTICES..n {
        if tri.kind(v) == VertexKind::Removed {
            continue;
        }
        let p = tri.point(v);
        lo = lo.min(p);
        hi = hi.max(p);
        smallest = smallest.min(tri.spacing(v));
        largest = largest.max(tri.spacing(v));
        sum += tri.spacing(v);
        nodes.push(p);
    }
    if nodes.len() < 3
        || smallest.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || largest > UNIFORMITY * smallest
    {
        return Ok(counts);
    }
    let h = sum / nodes.len() as f64;
    let columns = ((hi.x - lo.x) / h).floor() as usize + 1;
    let rows = ((hi.y - lo.y) / (ROW_HEIGHT * h)).floor() as usize + 1;
    // The candidate list is bounded before it is built: a lattice over the
    // box of more than four times the room the budget leaves is not laid
    // (frontal placement then meets the budget one point at a time).
    let room = max_nodes.saturating_sub(tri.vertex_count());
    let cells = columns.saturating_mul(rows);
    if cells / 2 > room.saturating_mul(2) || room == 0 {
        counts.budget_exhausted = room == 0;
        return Ok(counts);
    }
    let mut edges = Vec::new();
    for t in tri.live_triangles() {
        if tri.domain(t) == 0 {
            continue;
        }
        let tr = tri.triangle(t);
        for i in 0..3 {
            if tri.edge_flags(t, i) & CONSTRAINED != 0 {
                edges.push((tri.point(tr.v[(i + 1) % 3]), tri.point(tr.v[(i + 2) % 3])));
            }
        }
    }
    let grid = ClearanceGrid::new(lo, hi, h, &nodes, &edges);
    drop((nodes, edges));
    let at = |i: usize, j: usize| {
        let shift = if j % 2 == 1 { 0.5 * h } else { 0.0 };
        let exact = DVec2::new(
            lo.x + i as f64 * h + shift,
            lo.y + j as f64 * ROW_HEIGHT * h,
        );
        exact + JITTER * h * jitter(i, j)
    };
    let (node_gap, edge_gap) = (VERTEX_CLEARANCE * h, EDGE_CLEARANCE * h);
    // The points kept, as cell numbers j * columns + i (4 bytes a point; the
    // positions are recomputed when inserted). A lattice of more cells than
    // that numbering holds would have more points than vertex ids.
    let Ok(cells) = u32::try_from(cells) else {
        return Ok(counts);
    };
    let mut kept: Vec<u32> = Vec::new();
    for cell in 0..cells {
        let (i, j) = (cell as usize % columns, cell as usize / columns);
        let p = at(i, j);
        if p.x <= hi.x && grid.is_clear(p, node_gap, edge_gap) {
            kept.push(cell);
        }
    }
    drop(grid);
    let batch = tri.insert_positions(
        kept.len(),
        |k| {
            let cell = kept[k] as usize;
            at(cell % columns, cell / columns)
        },
        h,
        VertexKind::Interior,
        max_nodes,
        "interior points",
    )?;
    counts.inserted = batch.inserted;
    counts.budget_exhausted = batch.budget_exhausted;
    Ok(counts)
}
