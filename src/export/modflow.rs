//! MODFLOW 6 DISV (discretization by vertices) files, one layer or more.
//!
//! ```text
//! BEGIN OPTIONS
//! END OPTIONS
//! BEGIN DIMENSIONS
//!   NLAY <1, or WriteOptions::layer_botm's count>
//!   NCPL <cells>
//!   NVERT <vertices>
//! END DIMENSIONS
//! BEGIN GRIDDATA
//!   TOP
//!     CONSTANT <WriteOptions::top>
//!   BOTM LAYERED
//!     CONSTANT <WriteOptions::botm, or each of layer_botm>
//!                                  (with WriteOptions::domain_elevations, TOP
//!                                   and each layer's BOTM are INTERNAL, one
//!                                   value per cell, from the cell's domain)
//!   IDOMAIN LAYERED                (with WriteOptions::active_domains)
//!     INTERNAL
//!       1 0 1 ...                  (per layer, one value per cell)
//! END GRIDDATA
//! BEGIN VERTICES
//!   iv xv yv                       (1, 2, 3, ... one record per line)
//! END VERTICES
//! BEGIN CELL2D
//!   icell2d xc yc ncvert icvert... (clockwise, one record per line)
//! END CELL2D
//! ```
//!
//! What MODFLOW 6 requires beyond the block syntax (see the project's notes
//! on DISV grids): clockwise vertex lists (a counter-clockwise cell is
//! refused), cells connected only through vertex pairs both list (no
//! T-junctions), cell centres inside their cells, coordinates at full
//! precision (shortest round-trip form here).
//!
//! Two grids are written:
//!
//! - [`super::Format::Disv`]: one cell per triangle; the vertices are the mesh
//!   nodes, each triangle's corners reversed to clockwise, the centre its
//!   centroid (always inside; circumcentres of obtuse triangles are not).
//! - [`super::Format::DisvVoronoi`]: one cell per node, the dual of the
//!   triangulation ([`voronoi_dual`]): cell centre = the node, connections
//!   orthogonal to faces where the dual is the Voronoi diagram, the grid
//!   MODFLOW 6's accuracy favours for node-based models.

use std::collections::HashMap;
use std::io::Write;

use glam::DVec2;

use super::{ExportError, Float, WriteOptions};
use crate::mesh::Mesh;
use crate::predicates::{orient2d, Orientation};

/// A polygonal grid: what the DISV writer writes as VERTICES and CELL2D.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DualGrid {
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 2]>,
    /// Each cell's vertices (0-based indices into `vertices`), clockwise, the
    /// first vertex not repeated at the end.
    pub cells: Vec<Vec<u32>>,
    /// Each cell's centre: the mesh node the cell belongs to.
    pub centres: Vec<[f64; 2]>,
    /// True for a cell that is clipped: its node is on the mesh boundary, on
    /// an interface or an embedded line (a constrained edge need not be
    /// Delaunay), or a triangle around it is obtuse (its circumcentre lies
    /// outside it and was replaced by the midpoint of its longest edge).
    /// Every other cell is the node's Voronoi cell, and convex.
    pub clipped: Vec<bool>,
    /// Faces between two cells that stay bent at the midpoint of their mesh
    /// edge: the straight segment between the two dual points would leave
    /// the two triangles of the edge (it would pass beyond one of the edge's
    /// ends), and moving the clamped dual point did not help. Such a face is
    /// two edges of each cell, and MODFLOW 6 counts only the first of them
    /// (see [`voronoi_dual`]). 0 on the default method's meshes of the
    /// project's shared cases; a few on slivers of 165 degrees and more.
    pub bent_faces: usize,
    /// Each cell's domains: the ids of its node's triangles, ascending (what
    /// [`WriteOptions::active_domains`] is matched against; the first, the
    /// lowest, picks the cell's [`WriteOptions::domain_elevations`]). May be
    /// empty for a grid built by hand, which then takes no IDOMAIN and no
    /// elevations by domain.
    pub cell_domains: Vec<Vec<i32>>,
}

/// The Voronoi dual of `mesh`, clipped to the mesh: one cell per node.
///
/// Each triangle is split into three pieces, one per corner, by the
/// segments from its dual point to the midpoints of its edges; the cell of a
/// node is the union of its pieces, so the cells tile the mesh exactly and
/// share every vertex they touch (no T-junctions). The dual point of a
/// triangle is its circumcentre when that lies inside it (the pieces are
/// then the Voronoi regions, and a node's cell is its Voronoi cell when all
/// its triangles are so), otherwise the midpoint of its longest edge. So a
/// cell never leaves the triangles around its node: it is clipped to the
/// domain boundary, to holes and to the interfaces between domains (a node on
/// an interface or an embedded line gets one cell on both sides; a node off
/// them keeps its cell inside its domain), and it contains its node (inside,
/// or on the boundary for a boundary node, where the node is a vertex of its
/// cell, as in FloPy's `VoronoiGrid`).
///
/// One straight edge per face: MODFLOW 6 connects two cells through the
/// first vertex pair both list (in reverse order) and takes that one edge as
/// the whole face, so a face written as two segments (dual point, edge
/// midpoint, dual point) would count half its width. The midpoint of an
/// interior mesh edge is therefore a vertex only where it is the dual point
/// of a triangle (a clamped obtuse triangle, or a right triangle's
/// circumcentre). Elsewhere the face is the segment between the two dual
/// points: exactly the Voronoi face where both are circumcentres (both lie
/// on the edge's perpendicular bisector), and where a clamped dual point
/// made the face bend, the straight segment moves a small triangle between
/// the edge's two cells. That is done only when the segment crosses the
/// edge strictly between its ends, so the moved triangle lies in the edge's
/// two triangles and in the two cells, away from both nodes: the tiling,
/// the cells' validity and their nodes are kept. Other bent faces are kept
/// and counted in [`DualGrid::bent_faces`], unless moving the clamped dual
/// point onto the bent edge's bisector, halfway between the edge and the
/// triangle's far side, makes every face of that triangle one segment (any
/// point inside a triangle splits it into three valid pieces). Dual points
/// at the same coordinates (cocircular nodes) are one vertex, so no face has
/// zero length.
///
/// An obtuse triangle keeps its circumcentre, though it lies outside, when
/// it lies inside the neighbour across the long edge, that edge is no
/// constraint, and the neighbour's circumcentre is inside the neighbour and
/// further from the edge: the cells there are the Voronoi cells (the
/// Voronoi diagram of a Delaunay triangulation needs no clamping away from
/// its constraints), which halves the drawdown error of the Thiem test
/// against clamping every obtuse triangle.
///
/// Fails with [`ExportError::InconsistentMesh`] for a node used by no
/// triangle or whose triangles do not form one fan (a pinch point).
pub fn voronoi_dual(mesh: &Mesh) -> Result<DualGrid, ExportError> {
    super::check_mesh(mesh)?;
    let n = mesh.nodes.len();
    let p = |v: u32| DVec2::from(mesh.nodes[v as usize]);

    // Directed edge (a, b) of a CCW triangle -> that triangle.
    let mut edge_triangle: HashMap<(u32, u32), u32> =
        HashMap::with_capacity(3 * mesh.triangles.len());
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for i in 0..3 {
            if edge_triangle
                .insert((tri[i], tri[(i + 1) % 3]), t as u32)
                .is_some()
            {
                return Err(ExportError::InconsistentMesh(format!(
                    "edge {}-{} is used twice in the same direction (triangle {t})",
                    tri[i],
                    tri[(i + 1) % 3]
                )));
            }
        }
    }

    let mut grid = DualGrid::default();
    let mut midpoint: HashMap<(u32, u32), u32> =
        HashMap::with_capacity(3 * mesh.triangles.len() / 2 + n);
    let mut midpoint_vertex = |grid: &mut DualGrid, a: u32, b: u32| -> u32 {
        *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (pa, pb) = (p(a), p(b));
            // a + (b - a) / 2: exact for the differences, fine at UTM coordinates.
            let m = pa + 0.5 * (pb - pa);
            grid.vertices.push(m.to_array());
            (grid.vertices.len() - 1) as u32
        })
    };
    // Circumcentres by their exact coordinates: cocircular nodes share one.
    let mut centre_vertex: HashMap<[u64; 2], u32> = HashMap::with_capacity(mesh.triangles.len());

    // Each triangle's circumcentre and the edge it lies on or beyond (the
    // exact side of each edge decides), if any.
    let mut constrained_edge: std::collections::HashSet<(u32, u32)> =
        std::collections::HashSet::with_capacity(mesh.boundary_edges.len());
    for e in &mesh.boundary_edges {
        let [x, y] = e.nodes;
        constrained_edge.insert((x.min(y), x.max(y)));
    }
    let mut centres = Vec::with_capacity(mesh.triangles.len());
    let mut outside = Vec::with_capacity(mesh.triangles.len());
    for &[a, b, c] in &mesh.triangles {
        let (pa, pb, pc) = (p(a), p(b), p(c));
        let (u, w) = (pb - pa, pc - pa);
        let d = 2.0 * u.perp_dot(w);
        let centre = pa
            + DVec2::new(
                w.y * u.length_squared() - u.y * w.length_squared(),
                u.x * w.length_squared() - w.x * u.length_squared(),
            ) / d;
        centres.push(centre);
        outside.push([(a, b), (b, c), (c, a)].into_iter().find(|&(x, y)| {
            !centre.is_finite() || orient2d(p(x), p(y), centre) != Orientation::CounterClockwise
        }));
    }
    let strictly_inside = |t: u32, q: DVec2| {
        let [a, b, c] = mesh.triangles[t as usize];
        [(a, b), (b, c), (c, a)]
            .into_iter()
            .all(|(x, y)| orient2d(p(x), p(y), q) == Orientation::CounterClockwise)
    };
    // An obtuse triangle keeps its circumcentre (the Voronoi vertex) when it
    // lies inside the neighbour across the long edge, that edge is no
    // constraint, and the neighbour's own circumcentre lies inside it,
    // further from the edge: the face of the edge is then the Voronoi face,
    // on the edge's bisector between the two circumcentres.
    let keeps_centre = |t: usize, x: u32, y: u32| -> bool {
        if constrained_edge.contains(&(x.min(y), x.max(y))) {
            return false;
        }
        let Some(&neighbour) = edge_triangle.get(&(y, x)) else {
            return false;
        };
        if outside[neighbour as usize].is_some() || !strictly_inside(neighbour, centres[t]) {
            return false;
        }
        let (px, py) = (p(x), p(y));
        let inward = -(py - px).perp(); // points to the right of x -> y, into the neighbour
        let m = px + 0.5 * (py - px);
        let (near, far) = (
            (centres[t] - m).dot(inward),
            (centres[neighbour as usize] - m).dot(inward),
        );
        near > 0.0 && near < far
    };

    // Dual point of each triangle, and the edge whose midpoint it was clamped to.
    let mut dual = Vec::with_capacity(mesh.triangles.len());
    let mut clamped: Vec<Option<(u32, u32)>> = vec![None; mesh.triangles.len()];
    for (t, &[a, b, c]) in mesh.triangles.iter().enumerate() {
        let centre = centres[t];
        let vertex = match outside[t] {
            Some((x, y)) if centre.is_finite() && !keeps_centre(t, x, y) => {
                clamped[t] = Some((x.min(y), x.max(y)));
                midpoint_vertex(&mut grid, x, y)
            }
            Some(_) if !centre.is_finite() => {
                // Zero area: psmesh meshes have none; take the longest edge.
                let edges = [(a, b), (b, c), (c, a)];
                let (x, y) = edges
                    .into_iter()
                    .max_by(|e, f| {
                        (p(e.0) - p(e.1))
                            .length_squared()
                            .total_cmp(&(p(f.0) - p(f.1)).length_squared())
                    })
                    .unwrap_or((a, b));
                clamped[t] = Some((x.min(y), x.max(y)));
                midpoint_vertex(&mut grid, x, y)
            }
            _ => *centre_vertex
                .entry(centre.to_array().map(f64::to_bits))
                .or_insert_with(|| {
                    grid.vertices.push(centre.to_array());
                    (grid.vertices.len() - 1) as u32
                }),
        };
        dual.push(vertex);
    }

    // Interior edges whose midpoint is no vertex: the face is the straight
    // segment between the dual points of the edge's two triangles. A face
    // left bent by a clamped dual point gets a second chance: that
    // triangle's dual point moves to its edge's bisector, halfway between
    // the edge and the triangle's far side, when every face of the triangle
    // is then one segment.
    let mut is_centre: Vec<bool> = clamped.iter().map(Option::is_none).collect();
    let mut moved = vec![false; mesh.triangles.len()];
    let mut interior_edges: Vec<(u32, u32, u32, u32)> = edge_triangle
        .iter()
        .filter(|(&(a, b), _)| a < b)
        .filter_map(|(&(a, b), &t1)| edge_triangle.get(&(b, a)).map(|&t2| (a, b, t1, t2)))
        .collect();
    interior_edges.sort_unstable();
    let state = |dual: &[u32],
                 clamped: &[Option<(u32, u32)>],
                 is_centre: &[bool],
                 vertices: &[[f64; 2]],
                 a: u32,
                 b: u32| {
        let (Some(&t1), Some(&t2)) = (edge_triangle.get(&(a, b)), edge_triangle.get(&(b, a)))
        else {
            return Face::Boundary;
        };
        let (t1, t2) = (t1 as usize, t2 as usize);
        if clamped[t1] == Some((a.min(b), a.max(b))) || clamped[t2] == Some((a.min(b), a.max(b))) {
            return Face::MidpointIsDual;
        }
        let (d1, d2) = (dual[t1], dual[t2]);
        let (q1, q2) = (
            DVec2::from(vertices[d1 as usize]),
            DVec2::from(vertices[d2 as usize]),
        );
        let (pa, pb) = (p(a), p(b));
        let straddles = d1 == d2
            || (is_centre[t1] && is_centre[t2])
            || (orient2d(pa, pb, q1) != Orientation::Clockwise
                && orient2d(pa, pb, q2) != Orientation::CounterClockwise
                && matches!(
                    (orient2d(q1, q2, pa), orient2d(q1, q2, pb)),
                    (Orientation::CounterClockwise, Orientation::Clockwise)
                        | (Orientation::Clockwise, Orientation::CounterClockwise)
                ));
        if straddles {
            Face::Straight
        } else {
            Face::Bent
        }
    };
    for &(a, b, t1, t2) in &interior_edges {
        if state(&dual, &clamped, &is_centre, &grid.vertices, a, b) != Face::Bent {
            continue;
        }
        for (t, x, y) in [(t1, a, b), (t2, b, a)] {
            let t = t as usize;
            if clamped[t].is_none() {
                continue;
            }
            // x -> y runs counter-clockwise around t: its inside is on the left.
            let (px, py) = (p(x), p(y));
            let m = px + 0.5 * (py - px);
            let inward = (py - px).perp();
            let [u, v, w] = mesh.triangles[t];
            let exit = [(u, v), (v, w), (w, u)]
                .into_iter()
                .filter(|&(e, f)| (e, f) != (x, y))
                .filter_map(|(e, f)| {
                    // m + s inward on the line e f: s = cross(e - m, f - e) / cross(inward, f - e).
                    let (pe, pf) = (p(e), p(f));
                    let denominator = inward.perp_dot(pf - pe);
                    let s = (pe - m).perp_dot(pf - pe) / denominator;
                    (denominator != 0.0 && s > 0.0 && s.is_finite()).then_some(s)
                })
                .fold(f64::INFINITY, f64::min);
            if !exit.is_finite() {
                continue;
            }
            let candidate = m + 0.5 * exit * inward;
            if !strictly_inside(t as u32, candidate) {
                continue;
            }
            let (old_dual, old_clamped) = (dual[t], clamped[t]);
            grid.vertices.push(candidate.to_array());
            dual[t] = (grid.vertices.len() - 1) as u32;
            clamped[t] = None;
            is_centre[t] = false;
            let all_straight = [(u, v), (v, w), (w, u)].into_iter().all(|(e, f)| {
                state(&dual, &clamped, &is_centre, &grid.vertices, e, f) != Face::Bent
            });
            if all_straight {
                moved[t] = true;
                break;
            }
            grid.vertices.pop();
            dual[t] = old_dual;
            clamped[t] = old_clamped;
            is_centre[t] = !moved[t] && old_clamped.is_none();
        }
    }
    let mut straight: std::collections::HashSet<(u32, u32)> =
        std::collections::HashSet::with_capacity(interior_edges.len());
    for &(a, b, _, _) in &interior_edges {
        match state(&dual, &clamped, &is_centre, &grid.vertices, a, b) {
            Face::Straight => {
                straight.insert((a, b));
            }
            Face::Bent => grid.bent_faces += 1,
            Face::Boundary | Face::MidpointIsDual => {}
        }
    }
    let is_straight = |a: u32, b: u32| straight.contains(&(a.min(b), a.max(b)));

    // One triangle of each node's fan, preferring one that starts the fan
    // (no triangle before it, clockwise): then the node is on the boundary.
    let mut start: Vec<Option<(u32, usize)>> = vec![None; n];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for i in 0..3 {
            let (v, next) = (tri[i], tri[(i + 1) % 3]);
            let opens = !edge_triangle.contains_key(&(next, v));
            if opens || start[v as usize].is_none() {
                start[v as usize] = Some((t as u32, i));
            }
        }
    }

    let mut constrained = vec![false; n];
    for e in &mesh.boundary_edges {
        for v in e.nodes {
            constrained[v as usize] = true;
        }
    }
    let mut fan_size = vec![0u32; n];
    grid.cell_domains = vec![Vec::new(); n];
    for (tri, &domain) in mesh.triangles.iter().zip(&mesh.triangle_domain) {
        for &v in tri {
            fan_size[v as usize] += 1;
            let domains = &mut grid.cell_domains[v as usize];
            if let Err(at) = domains.binary_search(&domain) {
                domains.insert(at, domain);
            }
        }
    }
    for v in 0..n as u32 {
        let Some((first, _)) = start[v as usize] else {
            return Err(ExportError::InconsistentMesh(format!(
                "node {v} belongs to no triangle, so it has no cell"
            )));
        };
        let tri = |t: u32| mesh.triangles[t as usize];
        let corner = |t: u32| tri(t).iter().position(|&x| x == v).unwrap_or(0);
        let first_corner = corner(first);
        let before = tri(first)[(first_corner + 1) % 3];
        let on_boundary = !edge_triangle.contains_key(&(before, v));
        let mut ring: Vec<u32> = Vec::new();
        let mut is_clipped = on_boundary || constrained[v as usize];
        if on_boundary {
            grid.vertices.push(mesh.nodes[v as usize]);
            ring.push((grid.vertices.len() - 1) as u32);
        }
        let mut t = first;
        let mut visited = 0u32;
        loop {
            let i = corner(t);
            let (next, previous) = (tri(t)[(i + 1) % 3], tri(t)[(i + 2) % 3]);
            if !is_straight(v, next) {
                ring.push(midpoint_vertex(&mut grid, v, next));
            }
            ring.push(dual[t as usize]);
            is_clipped |= !is_centre[t as usize];
            visited += 1;
            match edge_triangle.get(&(v, previous)) {
                Some(&u) if u == first => break,
                Some(&u) if visited < fan_size[v as usize] => t = u,
                Some(_) => break,
                None => {
                    ring.push(midpoint_vertex(&mut grid, v, previous));
                    break;
                }
            }
        }
        if visited != fan_size[v as usize] {
            return Err(ExportError::InconsistentMesh(format!(
                "node {v} is a pinch point: its {} triangles form more than one fan",
                fan_size[v as usize]
            )));
        }
        // Counter-clockwise so far: drop repeats (a clamped dual point equals a
        // midpoint, cocircular triangles share their dual point), then reverse
        // to MODFLOW's clockwise order.
        ring.dedup();
        while ring.len() > 1 && ring.first() == ring.last() {
            ring.pop();
        }
        ring.reverse();
        grid.cells.push(ring);
        grid.centres.push(mesh.nodes[v as usize]);
        grid.clipped.push(is_clipped);
    }
    Ok(grid)
}

/// What the face of one mesh edge is in the dual.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Face {
    /// A boundary edge: no face between two cells.
    Boundary,
    /// The edge's midpoint is a triangle's dual point: one segment already.
    MidpointIsDual,
    /// The straight segment between the two dual points.
    Straight,
    /// Bent at the edge's midpoint.
    Bent,
}

fn write_header<W: Write>(
    w: &mut W,
    what: &str,
    cells: usize,
    vertices: usize,
    options: &WriteOptions,
    active: Option<&[bool]>,
    elevations: Option<&CellElevations>,
) -> std::io::Result<()> {
    writeln!(
        w,
        "# MODFLOW 6 DISV written by psmesh {}: {what}",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(w, "BEGIN OPTIONS\nEND OPTIONS\n")?;
    let bottoms: &[f64] = if options.layer_botm.is_empty() {
        std::slice::from_ref(&options.botm)
    } else {
        &options.layer_botm
    };
    writeln!(
        w,
        "BEGIN DIMENSIONS\n  NLAY {}\n  NCPL {cells}\n  NVERT {vertices}\nEND DIMENSIONS\n",
        bottoms.len()
    )?;
    if let Some(elevations) = elevations {
        writeln!(w, "BEGIN GRIDDATA\n  TOP\n    INTERNAL")?;
        write_values(w, &elevations.top)?;
        writeln!(w, "  BOTM LAYERED")?;
        for layer in &elevations.botm {
            writeln!(w, "    INTERNAL")?;
            write_values(w, layer)?;
        }
    } else {
        writeln!(
            w,
            "BEGIN GRIDDATA\n  TOP\n    CONSTANT {}\n  BOTM LAYERED",
            Float(options.top)
        )?;
        for &bottom in bottoms {
            writeln!(w, "    CONSTANT {}", Float(bottom))?;
        }
    }
    if let Some(active) = active {
        writeln!(w, "  IDOMAIN LAYERED")?;
        for _ in bottoms {
            writeln!(w, "    INTERNAL")?;
            for chunk in active.chunks(40) {
                write!(w, "     ")?;
                for &a in chunk {
                    write!(w, " {}", u8::from(a))?;
                }
                writeln!(w)?;
            }
        }
    }
    writeln!(w, "END GRIDDATA\n")
}

/// One INTERNAL array's values, ten to a line.
fn write_values<W: Write>(w: &mut W, values: &[f64]) -> std::io::Result<()> {
    for chunk in values.chunks(10) {
        write!(w, "     ")?;
        for &v in chunk {
            write!(w, " {}", Float(v))?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Each cell's DISV elevations when [`WriteOptions::domain_elevations`] is set.
struct CellElevations {
    /// Top of layer 1, per cell.
    top: Vec<f64>,
    /// Bottom of each layer, per layer and cell.
    botm: Vec<Vec<f64>>,
}

/// The elevations of each cell from its domain (`cell_domain`, one id per
/// cell): the domain's entry of [`WriteOptions::domain_elevations`], or the
/// options' constants for a domain not listed. Every listed id must be a
/// domain of some cell. None without per-domain elevations.
fn cell_elevations(
    cell_domain: &[i32],
    options: &WriteOptions,
) -> Result<Option<CellElevations>, ExportError> {
    if options.domain_elevations.is_empty() {
        return Ok(None);
    }
    for entry in &options.domain_elevations {
        if !cell_domain.contains(&entry.domain) {
            return Err(ExportError::InvalidOption(format!(
                "DISV elevations are given for domain {}, which is no domain of the grid",
                entry.domain
            )));
        }
    }
    let default_botm: Vec<f64> = if options.layer_botm.is_empty() {
        vec![options.botm]
    } else {
        options.layer_botm.clone()
    };
    let of = |domain: i32| {
        options
            .domain_elevations
            .iter()
            .find(|e| e.domain == domain)
            .map_or((options.top, default_botm.as_slice()), |e| {
                (e.top, e.botm.as_slice())
            })
    };
    let mut elevations = CellElevations {
        top: Vec::with_capacity(cell_domain.len()),
        botm: vec![Vec::with_capacity(cell_domain.len()); default_botm.len()],
    };
    for &domain in cell_domain {
        let (top, botm) = of(domain);
        elevations.top.push(top);
        for (layer, &bottom) in elevations.botm.iter_mut().zip(botm) {
            layer.push(bottom);
        }
    }
    Ok(Some(elevations))
}

/// Which cells are active, one flag per cell, when
/// [`WriteOptions::active_domains`] is set: a cell is active when one of its
/// domains is listed. Every listed id must be a domain of some cell.
fn active_cells(
    cell_domains: impl Iterator<Item = impl AsRef<[i32]>> + Clone,
    options: &WriteOptions,
) -> Result<Option<Vec<bool>>, ExportError> {
    if options.active_domains.is_empty() {
        return Ok(None);
    }
    for &id in &options.active_domains {
        if !cell_domains.clone().any(|d| d.as_ref().contains(&id)) {
            return Err(ExportError::InvalidOption(format!(
                "active domain {id} (IDOMAIN) is no domain of the grid"
            )));
        }
    }
    Ok(Some(
        cell_domains
            .map(|d| {
                d.as_ref()
                    .iter()
                    .any(|id| options.active_domains.contains(id))
            })
            .collect(),
    ))
}

/// The centre written for triangle `t` on the one-cell-per-triangle grid:
/// its centroid, from its first corner (exact differences at UTM
/// coordinates).
fn triangle_centre(mesh: &Mesh, t: usize) -> [f64; 2] {
    let [pa, pb, pc] = mesh.triangles[t].map(|v| mesh.nodes[v as usize]);
    [
        pa[0] + ((pb[0] - pa[0]) + (pc[0] - pa[0])) / 3.0,
        pa[1] + ((pb[1] - pa[1]) + (pc[1] - pa[1])) / 3.0,
    ]
}

/// A point source (a pumping well) at a mesh node, shared among the cells
/// of the one-cell-per-triangle DISV grid: what [`point_source_shares`]
/// returns.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSource {
    /// The cells that take the source, each with its share of the rate:
    /// (triangle index, 0-based, i.e. the DISV cell number minus 1; share),
    /// in triangle order. The shares are positive and add up to 1.
    pub cells: Vec<(u32, f64)>,
    /// The share-weighted mean of the cells' centres minus the node (in the
    /// mesh's units): [0, 0] to rounding when the source is centred, as it is
    /// at every node whose triangles surround it and whose cell centres
    /// surround it too. Elsewhere (a node on the mesh boundary, whose
    /// triangles lie on one side of it) the angle shares are kept, and this
    /// is their offset.
    pub offset: [f64; 2],
}

/// Iterations of the Newton solve for the centred shares (4 to 6 in
/// practice; each one at least halves the offset or the solve stops).
const SHARE_NEWTON_STEPS: usize = 64;

/// How a point source at mesh node `node` (a well given to the mesh as an
/// embedded point) is shared among the cells of [`super::Format::Disv`],
/// one cell per triangle, so that the source stays at the node.
///
/// The triangles around the node take the rate. A cell-centred model such
/// as MODFLOW 6 places each cell's part of it at the cell's centre (the
/// centroid written), so the source acts at the share-weighted mean of
/// those centres. Sharing by the triangles' angles at the node keeps it at
/// the node only where the node's star is regular: on a star whose first
/// ring lies at 7.7 to 11.7 m from a well of spacing 10 m, the angle shares
/// put it 0.85 m off the well, and MODFLOW 6 with XT3D then makes a dipole
/// of drawdown error, 0.55 % at 50 m on the Thiem test (`tests/mf6_run.rs`),
/// where the centred shares give 0.12 %.
///
/// The shares returned are the angle shares tilted as little as possible
/// (least relative entropy, `w_i` proportional to `angle_i exp(lambda .
/// (c_i - node))`, lambda found by Newton's method) so that the share-weighted
/// mean of the centres `c_i` is the node: positive, adding up to 1, equal to
/// the angle shares where those are centred already (a regular rosette).
/// A node on the mesh boundary keeps the angle shares (see
/// [`PointSource::offset`]).
///
/// Fails with [`ExportError::InvalidOption`] for a node that is not in the
/// mesh or that no triangle uses.
pub fn point_source_shares(mesh: &Mesh, node: u32) -> Result<PointSource, ExportError> {
    let Some(&origin) = mesh.nodes.get(node as usize) else {
        return Err(ExportError::InvalidOption(format!(
            "point source at node {node}: the mesh has {} nodes",
            mesh.nodes.len()
        )));
    };
    let origin = DVec2::from(origin);
    // The node's triangles, each with its angle there and its centre
    // relative to the node; the far edges of the fan, to tell whether the
    // triangles surround the node.
    let mut cells = Vec::new();
    let mut angles = Vec::new();
    let mut offsets = Vec::new();
    let mut sides: HashMap<u32, i32> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let Some(k) = tri.iter().position(|&v| v == node) else {
            continue;
        };
        let (next, prev) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
        let a = DVec2::from(mesh.nodes[next as usize]) - origin;
        let b = DVec2::from(mesh.nodes[prev as usize]) - origin;
        cells.push(t as u32);
        angles.push(a.perp_dot(b).abs().atan2(a.dot(b)));
        offsets.push(DVec2::from(triangle_centre(mesh, t)) - origin);
        // Around an interior node each neighbour is once `next` of a
        // triangle and once `prev` of another.
        *sides.entry(next).or_insert(0) += 1;
        *sides.entry(prev).or_insert(0) -= 1;
    }
    if cells.is_empty() {
        return Err(ExportError::InvalidOption(format!(
            "point source at node {node}: no triangle uses the node"
        )));
    }
    let total: f64 = angles.iter().sum();
    let prior: Vec<f64> = angles.iter().map(|a| a / total).collect();
    let moment = |w: &[f64]| -> DVec2 { w.iter().zip(&offsets).map(|(&w, &d)| w * d).sum() };
    let angle_shares = |offset: DVec2| PointSource {
        cells: cells.iter().copied().zip(prior.iter().copied()).collect(),
        offset: offset.to_array(),
    };
    let surrounded = sides.values().all(|&s| s == 0);
    if !surrounded {
        return Ok(angle_shares(moment(&prior)));
    }
    // Newton's method on the convex log-partition function of lambda, in
    // offsets scaled to the largest (so lambda is of order 1).
    let scale = offsets.iter().map(|d| d.length()).fold(0.0, f64::max);
    if scale <= 0.0 || !scale.is_finite() {
        return Ok(angle_shares(moment(&prior)));
    }
    let unit: Vec<DVec2> = offsets.iter().map(|&d| d / scale).collect();
    let tilted = |lambda: DVec2| -> (Vec<f64>, DVec2) {
        let top = unit.iter().map(|u| lambda.dot(*u)).fold(f64::MIN, f64::max);
        let mut w: Vec<f64> = prior
            .iter()
            .zip(&unit)
            .map(|(&p, u)| p * (lambda.dot(*u) - top).exp())
            .collect();
        let sum: f64 = w.iter().sum();
        w.iter_mut().for_each(|w| *w /= sum);
        let m = w.iter().zip(&unit).map(|(&w, &u)| w * u).sum();
        (w, m)
    };
    let mut lambda = DVec2::ZERO;
    let (mut shares, mut m) = tilted(lambda);
    for _ in 0..SHARE_NEWTON_STEPS {
        if m.length() <= 1e-15 {
            break;
        }
        // Hessian: the covariance of the unit offsets under the shares.
        let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
        for (&w, u) in shares.iter().zip(&unit) {
            let d = *u - m;
            xx += w * d.x * d.x;
            xy += w * d.x * d.y;
            yy += w * d.y * d.y;
        }
        let det = xx * yy - xy * xy;
        if det.is_nan() || det <= 1e-30 {
            break;
        }
        let step = -DVec2::new(yy * m.x - xy * m.y, xx * m.y - xy * m.x) / det;
        // Halve the step until the offset shrinks (at most 30 times).
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..30 {
            let (w, next) = tilted(lambda + t * step);
            if next.length() < m.length() {
                accepted = Some((lambda + t * step, w, next));
                break;
            }
            t *= 0.5;
        }
        let Some((l, w, next)) = accepted else { break };
        (lambda, shares, m) = (l, w, next);
    }
    let offset = moment(&shares);
    if offset.is_nan() || offset.length() > 1e-9 * scale {
        // The node is not inside the hull of its cells' centres: no positive
        // shares centre the source; the angle shares are kept.
        return Ok(angle_shares(moment(&prior)));
    }
    Ok(PointSource {
        cells: cells.into_iter().zip(shares).collect(),
        offset: offset.to_array(),
    })
}

/// Writes the one-cell-per-triangle grid.
pub(crate) fn write_triangle_cells<W: Write>(
    mesh: &Mesh,
    w: &mut W,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    let active = active_cells(
        mesh.triangle_domain.iter().map(std::slice::from_ref),
        options,
    )?;
    let elevations = cell_elevations(&mesh.triangle_domain, options)?;
    write_header(
        w,
        "one cell per triangle, centre = centroid",
        mesh.triangles.len(),
        mesh.nodes.len(),
        options,
        active.as_deref(),
        elevations.as_ref(),
    )?;
    writeln!(w, "BEGIN VERTICES")?;
    for (i, &[x, y]) in mesh.nodes.iter().enumerate() {
        writeln!(w, "  {} {} {}", i + 1, Float(x), Float(y))?;
    }
    writeln!(w, "END VERTICES\n\nBEGIN CELL2D")?;
    for (t, &[a, b, c]) in mesh.triangles.iter().enumerate() {
        let [x, y] = triangle_centre(mesh, t);
        // CCW a, b, c -> clockwise a, c, b.
        writeln!(
            w,
            "  {} {} {} 3 {} {} {}",
            t + 1,
            Float(x),
            Float(y),
            a + 1,
            c + 1,
            b + 1
        )?;
    }
    writeln!(w, "END CELL2D")?;
    Ok(())
}

/// Writes the Voronoi-dual grid, one cell per node.
pub(crate) fn write_voronoi_cells<W: Write>(
    mesh: &Mesh,
    w: &mut W,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    let grid = voronoi_dual(mesh)?;
    write_disv_grid(&grid, w, options)
}

/// Writes any [`DualGrid`] as a DISV file.
pub fn write_disv<W: Write>(
    grid: &DualGrid,
    out: W,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    options.validate()?;
    let mut w = std::io::BufWriter::with_capacity(1 << 16, out);
    write_disv_grid(grid, &mut w, options)?;
    w.flush()?;
    Ok(())
}

fn write_disv_grid<W: Write>(
    grid: &DualGrid,
    w: &mut W,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    let active = if options.active_domains.is_empty() {
        None
    } else if grid.cell_domains.len() != grid.cells.len() {
        return Err(ExportError::InvalidOption(format!(
            "active domains (IDOMAIN) need the cells' domains: the grid has {} for {} cells",
            grid.cell_domains.len(),
            grid.cells.len()
        )));
    } else {
        active_cells(grid.cell_domains.iter(), options)?
    };
    let elevations = if options.domain_elevations.is_empty() {
        None
    } else {
        // The lowest of each cell's domains (they are ascending).
        let cell_domain: Option<Vec<i32>> = (grid.cell_domains.len() == grid.cells.len())
            .then(|| {
                grid.cell_domains
                    .iter()
                    .map(|d| d.first().copied())
                    .collect()
            })
            .flatten();
        let Some(cell_domain) = cell_domain else {
            return Err(ExportError::InvalidOption(format!(
                "DISV elevations by domain need every cell's domain: the grid has {} domain lists for {} cells",
                grid.cell_domains.len(),
                grid.cells.len()
            )));
        };
        cell_elevations(&cell_domain, options)?
    };
    write_header(
        w,
        "one cell per node (Voronoi dual), centre = node",
        grid.cells.len(),
        grid.vertices.len(),
        options,
        active.as_deref(),
        elevations.as_ref(),
    )?;
    writeln!(w, "BEGIN VERTICES")?;
    for (i, &[x, y]) in grid.vertices.iter().enumerate() {
        writeln!(w, "  {} {} {}", i + 1, Float(x), Float(y))?;
    }
    writeln!(w, "END VERTICES\n\nBEGIN CELL2D")?;
    for (c, (cell, &[x, y])) in grid.cells.iter().zip(&grid.centres).enumerate() {
        write!(w, "  {} {} {} {}", c + 1, Float(x), Float(y), cell.len())?;
        for &v in cell {
            write!(w, " {}", v + 1)?;
        }
        writeln!(w)?;
    }
    writeln!(w, "END CELL2D")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signed_area(grid: &DualGrid, cell: &[u32]) -> f64 {
        let o = DVec2::from(grid.vertices[cell[0] as usize]);
        let mut twice = 0.0;
        for k in 1..cell.len().saturating_sub(1) {
            let a = DVec2::from(grid.vertices[cell[k] as usize]) - o;
            let b = DVec2::from(grid.vertices[cell[k + 1] as usize]) - o;
            twice += a.perp_dot(b);
        }
        0.5 * twice
    }

    /// A 3 x 3 grid of nodes on the unit square, split into right triangles:
    /// every circumcentre is a hypotenuse midpoint.
    #[test]
    fn dual_of_a_square_grid_tiles_it() {
        let mut mesh = Mesh::default();
        for j in 0..3 {
            for i in 0..3 {
                mesh.nodes.push([0.5 * i as f64, 0.5 * j as f64]);
                mesh.node_spacing.push(0.5);
            }
        }
        for j in 0..2u32 {
            for i in 0..2u32 {
                let v = 3 * j + i;
                mesh.triangles.push([v, v + 1, v + 4]);
                mesh.triangles.push([v, v + 4, v + 3]);
            }
        }
        mesh.triangle_domain = vec![1; mesh.triangles.len()];
        let grid = voronoi_dual(&mesh).unwrap();
        assert_eq!(grid.cells.len(), 9);
        let total: f64 = grid.cells.iter().map(|c| -signed_area(&grid, c)).sum();
        assert!((total - 1.0).abs() < 1e-14, "{total}");
        for cell in &grid.cells {
            assert!(signed_area(&grid, cell) < 0.0, "clockwise: {cell:?}");
        }
        // The centre node's cell is the square [0.25, 0.75]^2.
        assert!((-signed_area(&grid, &grid.cells[4]) - 0.25).abs() < 1e-15);
        assert!(grid.clipped[0], "a corner node is on the boundary");
    }

    #[test]
    fn orphan_node_is_an_error() {
        let mesh = Mesh {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]],
            node_spacing: vec![1.0; 4],
            triangles: vec![[0, 1, 2]],
            triangle_domain: vec![1],
            ..Mesh::default()
        };
        let error = voronoi_dual(&mesh).unwrap_err();
        assert!(error.to_string().contains("node 3"), "{error}");
    }

    /// A fan of triangles around node 0 at the origin through the ring
    /// `ring` (counter-clockwise).
    fn fan(ring: &[[f64; 2]]) -> Mesh {
        let n = ring.len() as u32;
        let mut nodes = vec![[0.0, 0.0]];
        nodes.extend_from_slice(ring);
        Mesh {
            node_spacing: vec![1.0; nodes.len()],
            nodes,
            triangles: (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect(),
            triangle_domain: vec![1; n as usize],
            ..Mesh::default()
        }
    }

    fn centre_of(mesh: &Mesh, source: &PointSource) -> DVec2 {
        source
            .cells
            .iter()
            .map(|&(t, w)| w * DVec2::from(triangle_centre(mesh, t as usize)))
            .sum()
    }

    #[test]
    fn point_source_on_a_regular_rosette_takes_the_angle_shares() {
        let ring: Vec<[f64; 2]> = (0..6)
            .map(|k| {
                let a = std::f64::consts::PI * f64::from(k) / 3.0;
                [a.cos(), a.sin()]
            })
            .collect();
        let mesh = fan(&ring);
        let source = point_source_shares(&mesh, 0).unwrap();
        assert_eq!(source.cells.len(), 6);
        for &(_, w) in &source.cells {
            assert!((w - 1.0 / 6.0).abs() < 1e-14, "{w}");
        }
        assert!(DVec2::from(source.offset).length() < 1e-15);
    }

    #[test]
    fn point_source_on_an_irregular_star_is_centred() {
        // The first ring of a well of spacing 10 as meshed: 7.7 to 11.7 m
        // away, angles 48 to 70 degrees apart.
        let ring: Vec<[f64; 2]> = [
            (7.78, 0.0),
            (10.44, 47.8),
            (11.52, 105.8),
            (11.68, 159.3),
            (7.94, 223.7),
            (7.65, 290.0),
        ]
        .iter()
        .map(|&(r, deg): &(f64, f64)| [r * deg.to_radians().cos(), r * deg.to_radians().sin()])
        .collect();
        let mesh = fan(&ring);
        let source = point_source_shares(&mesh, 0).unwrap();
        let total: f64 = source.cells.iter().map(|c| c.1).sum();
        assert!((total - 1.0).abs() < 1e-14, "{total}");
        assert!(source.cells.iter().all(|c| c.1 > 0.0), "{source:?}");
        let centre = centre_of(&mesh, &source);
        assert!(centre.length() < 1e-12, "{centre}");
        assert!(DVec2::from(source.offset).length() < 1e-12);
        // The angle shares alone put the source off the node.
        let angles: Vec<f64> = (0..6)
            .map(|k| {
                let (a, b) = (DVec2::from(ring[k]), DVec2::from(ring[(k + 1) % 6]));
                a.perp_dot(b).atan2(a.dot(b)) / std::f64::consts::TAU
            })
            .collect();
        let by_angle: DVec2 = angles
            .iter()
            .enumerate()
            .map(|(t, &w)| w * DVec2::from(triangle_centre(&mesh, t)))
            .sum();
        assert!(by_angle.length() > 0.5, "{by_angle}");
    }

    #[test]
    fn point_source_on_the_boundary_keeps_the_angle_shares() {
        // Node 0 on the edge of a half disk: two triangles of 60 and 120 degrees.
        let mesh = Mesh {
            nodes: vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [0.5, 3f64.sqrt() / 2.0],
                [-1.0, 0.0],
            ],
            node_spacing: vec![1.0; 4],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_domain: vec![1; 2],
            ..Mesh::default()
        };
        let source = point_source_shares(&mesh, 0).unwrap();
        assert!((source.cells[0].1 - 1.0 / 3.0).abs() < 1e-14, "{source:?}");
        assert!((source.cells[1].1 - 2.0 / 3.0).abs() < 1e-14, "{source:?}");
        let centre = centre_of(&mesh, &source);
        assert!((centre - DVec2::from(source.offset)).length() < 1e-14);
        assert!(centre.y > 0.1, "{centre}");
        assert!(point_source_shares(&mesh, 4).is_err());
        let orphan = Mesh {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]],
            node_spacing: vec![1.0; 4],
            triangles: vec![[0, 1, 2]],
            triangle_domain: vec![1],
            ..Mesh::default()
        };
        let error = point_source_shares(&orphan, 3).unwrap_err();
        assert!(error.to_string().contains("no triangle"), "{error}");
    }
}
