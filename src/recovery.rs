//! Boundary integrity (III.E): lost edges, pseudo-points, removal of the
//! triangles outside every domain, and removal of pseudo-points by the best
//! removal mode (Fig. 5, Table II, eq. (7), eq. (8) and eq. (9)).
//!
//! psmesh marks every boundary segment as constrained the moment it is found
//! in the triangulation; later pseudo-points are inserted with cavities that
//! never cross a constrained segment, so a recovered segment is never lost
//! again and the loop over segments is a single pass.

use crate::boundary::{curve_reaches, Boundary};
use crate::error::MeshError;
use crate::geometry::ValidGeometry;
use crate::predicates::{orient2d, Orientation};
use crate::shape::min_angle_deg;
use crate::triangulation::{
    ccw, cw, Location, NewTriangle, Triangulation, VertexKind, CONSTRAINED, NO_NEIGHBOR,
    RECTANGLE_VERTICES, TRANSPARENT,
};

/// Counts of the boundary-integrity stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RecoveryCounts {
    /// Segments found missing (each time one was found missing).
    pub lost_edges: usize,
    /// Pseudo-points inserted.
    pub pseudo_points_added: usize,
    /// Pseudo-points removed by a removal mode.
    pub pseudo_points_removed: usize,
    /// Pseudo-points kept.
    pub pseudo_points_left: usize,
}

/// Bound on recursive halving of one lost segment (III.E.1).
const MAX_PSEUDO_DEPTH: u32 = 48;

/// A node or a constrained segment of the table, where a pseudo-point on a
/// curve must not land.
#[derive(Clone, Copy)]
enum Landing {
    Node(u32),
    Segment(u32, u32),
}

impl Landing {
    /// Where a point at `location` lies: on a node, on a constrained
    /// segment, or neither.
    fn of(tri: &Triangulation, location: Location) -> Option<Self> {
        match location {
            Location::OnVertex(u) => Some(Self::Node(u)),
            Location::OnEdge(t, i) if tri.edge_flags(t, i) & CONSTRAINED != 0 => {
                let tr = tri.triangle(t);
                Some(Self::Segment(tr.v[ccw(i)], tr.v[cw(i)]))
            }
            _ => None,
        }
    }

    /// True when the chain of vertices `chain` holds it.
    fn on(self, chain: &[u32]) -> bool {
        match self {
            Self::Node(u) => chain.contains(&u),
            Self::Segment(p, q) => chain
                .windows(2)
                .any(|w| (w[0] == p && w[1] == q) || (w[0] == q && w[1] == p)),
        }
    }
}

/// Finds every lost boundary segment and recovers it by recursive insertion
/// of pseudo-points at midpoints (III.E.1). Present segments are marked
/// constrained; each pseudo-point joins its segment's chain.
///
/// On a curved chain the pseudo-points go on the curve, which the boundary
/// stage checked only through its chords: when the curve itself reaches
/// another boundary between two boundary points, a pseudo-point lands on a
/// node or a constrained segment, or beyond one (then the piece can never
/// be recovered and the halvings run out). Each is the input's fault,
/// reported as [`crate::geometry::GeometryError::CurveCrosses`].
pub fn recover_lost_edges(
    tri: &mut Triangulation,
    boundary: &mut Boundary,
    valid: &ValidGeometry,
    max_nodes: usize,
    counts: &mut RecoveryCounts,
) -> Result<(), MeshError> {
    // Open pieces (a, u_a, b, u_b, depth); u is the curve parameter of a
    // curved chain's vertex (0 on a straight chain).
    let mut stack: Vec<(u32, f64, u32, f64, u32)> = Vec::new();
    for c in 0..boundary.chains.len() {
        let flags = boundary.chains[c].flags;
        let old = std::mem::take(&mut boundary.chains[c].vertices);
        let mut curve = boundary.chains[c].curve.take();
        let old_parameters = curve.as_mut().map(|(_, u)| std::mem::take(u));
        let parameter = |k: usize| old_parameters.as_ref().map_or(0.0, |u| u[k]);
        let mut rebuilt = Vec::with_capacity(old.len());
        let mut rebuilt_parameters = Vec::with_capacity(old.len());
        rebuilt.push(old[0]);
        rebuilt_parameters.push(parameter(0));
        for k in 0..old.len() - 1 {
            stack.clear();
            stack.push((old[k], parameter(k), old[k + 1], parameter(k + 1), 0));
            // In-order processing: pop the left-most open piece first.
            while let Some((a, ua, b, ub, depth)) = stack.pop() {
                if let Some((t, i)) = tri.find_edge(a, b) {
                    tri.set_edge_flags(t, i, flags);
                    rebuilt.push(b);
                    rebuilt_parameters.push(ub);
                    continue;
                }
                counts.lost_edges += 1;
                if depth >= MAX_PSEUDO_DEPTH {
                    if let Some((s, _)) = &curve {
                        return Err(curve_reaches(valid, *s, None));
                    }
                    return Err(MeshError::LimitReached {
                        stage: "boundary recovery",
                        detail: format!(
                            "edge {} of the edge graph: still lost after {MAX_PSEUDO_DEPTH} halvings",
                            boundary.chains[c].edge
                        ),
                    });
                }
                if tri.vertex_count() >= max_nodes {
                    return Err(MeshError::LimitReached {
                        stage: "boundary recovery",
                        detail: format!(
                            "max_nodes = {} reached while adding pseudo-points",
                            max_nodes.saturating_sub(RECTANGLE_VERTICES as usize)
                        ),
                    });
                }
                // The pseudo-point: the midpoint of the chord, or on a curve
                // the point at the parameter midpoint (III.E).
                let um = 0.5 * (ua + ub);
                let m = match &curve {
                    Some((s, _)) => boundary.curves[*s as usize].point(um),
                    None => 0.5 * (tri.point(a) + tri.point(b)),
                };
                if let Some((s, _)) = &curve {
                    let location = tri.locate(m);
                    if let Some(landing) = Landing::of(tri, location) {
                        // This chain's own vertices are out of `boundary`
                        // while it is rebuilt.
                        let other = if landing.on(&old) || landing.on(&rebuilt) {
                            Some(boundary.chains[c].edge)
                        } else {
                            boundary
                                .chains
                                .iter()
                                .find(|chain| landing.on(&chain.vertices))
                                .map(|chain| chain.edge)
                        };
                        return Err(curve_reaches(valid, *s, other));
                    }
                }
                let s = 0.5 * (tri.spacing(a) + tri.spacing(b));
                let v = tri.push_vertex(m, s, VertexKind::Pseudo);
                tri.insert_for_stage(v, "boundary recovery")?;
                counts.pseudo_points_added += 1;
                stack.push((v, um, b, ub, depth + 1));
                stack.push((a, ua, v, um, depth + 1));
            }
        }
        boundary.chains[c].vertices = rebuilt;
        boundary.chains[c].curve = curve.map(|(s, _)| (s, rebuilt_parameters));
    }
    Ok(())
}

/// Tags every triangle with its domain and deletes the others (III.E.1,
/// "delete outside vertices"): the triangle on the left of each ring segment
/// (in canonical direction) seeds its domain, which floods across edges that
/// are not constrained or are transparent (embedded lines). The rectangle's
/// triangles and holes are reached by no seed and are removed.
pub fn remove_exterior(
    tri: &mut Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
) -> Result<(), MeshError> {
    for t in 0..tri.triangle_slots() as u32 {
        tri.set_domain(t, 0);
    }
    let mut stack: Vec<u32> = Vec::new();
    for chain in &boundary.chains {
        let edge = &valid.edges[chain.edge as usize];
        for w in chain.vertices.windows(2) {
            for (from, to, domain) in [
                (w[0], w[1], edge.left_domain),
                (w[1], w[0], edge.right_domain),
            ] {
                let Some(domain) = domain else { continue };
                let Some((t, _)) = tri.find_edge(from, to) else {
                    return Err(MeshError::Internal {
                        stage: "exterior removal",
                        detail: format!("segment {from}-{to} missing after recovery"),
                    });
                };
                seed(tri, t, domain, &mut stack)?;
            }
        }
    }
    // Flood.
    while let Some(t) = stack.pop() {
        let domain = tri.domain(t);
        let tr = tri.triangle(t);
        for i in 0..3 {
            let nb = tr.n[i];
            if nb == NO_NEIGHBOR {
                continue;
            }
            let f = tri.edge_flags(t, i);
            if f & CONSTRAINED != 0 && f & TRANSPARENT == 0 {
                continue;
            }
            seed(tri, nb, domain, &mut stack)?;
        }
    }
    let dead: Vec<u32> = tri
        .live_triangles()
        .filter(|&t| tri.domain(t) == 0)
        .collect();
    tri.delete_triangles(&dead);
    tri.compact();
    Ok(())
}

fn seed(
    tri: &mut Triangulation,
    t: u32,
    domain: i32,
    stack: &mut Vec<u32>,
) -> Result<(), MeshError> {
    let current = tri.domain(t);
    if current == domain {
        return Ok(());
    }
    if current != 0 {
        return Err(MeshError::Internal {
            stage: "exterior removal",
            detail: format!("a region is claimed by domains {current} and {domain}"),
        });
    }
    tri.set_domain(t, domain);
    stack.push(t);
    Ok(())
}

/// One sector of a pseudo-point's fan: the triangles between two consecutive
/// constrained spokes, counter-clockwise.
struct Sector {
    /// Old triangles, counter-clockwise around the pseudo-point.
    triangles: Vec<u32>,
    /// Link vertices L0..Lk (k = number of triangles).
    link: Vec<u32>,
}

/// A candidate removal mode of one sector (Fig. 5): contracted point and the
/// new triangles it forms.
struct Mode {
    triangles: Vec<[u32; 3]>,
    min_angle: f64,
}

/// Tries to remove every pseudo-point (III.E.2). A pseudo-point P splits a
/// segment a-b into a-P-b. Its fan is cut by the two constrained spokes
/// P-a, P-b into sectors (one on the mesh boundary, two on an edge shared by
/// two domains). For each sector, each link vertex c is a contracted point:
/// the sector's polygon L0..Lk (closed by the restored segment) is fanned from
/// c. A mode whose triangles are not all of positive Jacobian (eq. (7) and eq. (8); for a
/// linear triangle every nodal Jacobian equals twice its area, so the test is
/// the exact orient2d) is rejected; among the valid ones the mode with the
/// largest minimum angle (eq. (9)) is applied. P stays where a sector has no
/// valid mode.
pub fn remove_pseudo_points(
    tri: &mut Triangulation,
    boundary: &mut Boundary,
    counts: &mut RecoveryCounts,
) -> Result<(), MeshError> {
    // The chain and position of each pseudo-point.
    let mut pseudo: Vec<(u32, usize)> = Vec::new();
    for (c, chain) in boundary.chains.iter().enumerate() {
        for &v in &chain.vertices {
            if tri.kind(v) == VertexKind::Pseudo {
                pseudo.push((v, c));
            }
        }
    }
    pseudo.sort_unstable();
    for &(p, c) in &pseudo {
        let chain = &boundary.chains[c];
        let Some(pos) = chain.vertices.iter().position(|&x| x == p) else {
            continue;
        };
        let (a, b) = (chain.vertices[pos - 1], chain.vertices[pos + 1]);
        let flags = chain.flags;
        if try_remove(tri, p, a, b, flags) {
            boundary.chains[c].vertices.remove(pos);
            if let Some((_, parameters)) = &mut boundary.chains[c].curve {
                parameters.remove(pos);
            }
            tri.set_kind(p, VertexKind::Removed);
            counts.pseudo_points_removed += 1;
        } else {
            counts.pseudo_points_left += 1;
        }
    }
    Ok(())
}

/// Removes pseudo-point `p` lying between chain neighbours `a` and `b` when
/// every sector of its fan has a valid removal mode.
fn try_remove(tri: &mut Triangulation, p: u32, a: u32, b: u32, flags: u8) -> bool {
    let fan = tri.fan(p);
    if fan.triangles.is_empty() {
        return false;
    }
    // Link vertices and spoke flags.
    let mut link = Vec::with_capacity(fan.triangles.len() + 1);
    for (j, &t) in fan.triangles.iter().enumerate() {
        let tr = tri.triangle(t);
        let k = tr.index_of(p).expect("fan triangle holds p");
        if j == 0 {
            link.push(tr.v[ccw(k)]);
        }
        link.push(tr.v[cw(k)]);
    }
    let m = fan.triangles.len();
    // Spoke j is the edge p-link[j]: a side of fan[j] (and of fan[j-1]); the
    // last spoke of an open fan is a side of fan[m-1] only.
    let spoke_constrained = |j: usize| -> bool {
        let t = if j < m {
            fan.triangles[j]
        } else {
            fan.triangles[m - 1]
        };
        let tr = tri.triangle(t);
        let k = tr.index_of(p).expect("fan triangle holds p");
        // In fan[j], spoke to link[j] is the side opposite v[cw(k)] (edge p -> v[ccw(k)]).
        if j < m {
            tri.edge_flags(t, cw(k)) & CONSTRAINED != 0
        } else {
            tri.edge_flags(t, ccw(k)) & CONSTRAINED != 0
        }
    };
    let spokes: Vec<usize> = if fan.closed {
        (0..m).filter(|&j| spoke_constrained(j)).collect()
    } else {
        (0..=m).filter(|&j| spoke_constrained(j)).collect()
    };
    if spokes.len() != 2 {
        return false;
    }
    let ends = [link[spokes[0]], link[spokes[1]]];
    if !((ends[0] == a && ends[1] == b) || (ends[0] == b && ends[1] == a)) {
        return false;
    }
    let mut sectors = Vec::with_capacity(2);
    if fan.closed {
        let (s0, s1) = (spokes[0], spokes[1]);
        let first: Vec<u32> = fan.triangles[s0..s1].to_vec();
        let second: Vec<u32> = fan.triangles[s1..]
            .iter()
            .chain(fan.triangles[..s0].iter())
            .copied()
            .collect();
        let link_first: Vec<u32> = link[s0..=s1].to_vec();
        let link_second: Vec<u32> = link[s1..m]
            .iter()
            .chain(link[..=s0].iter())
            .copied()
            .collect();
        sectors.push(Sector {
            triangles: first,
            link: link_first,
        });
        sectors.push(Sector {
            triangles: second,
            link: link_second,
        });
    } else {
        if spokes != [0, m] {
            return false;
        }
        sectors.push(Sector {
            triangles: fan.triangles.clone(),
            link: link.clone(),
        });
    }
    // Best mode per sector.
    let mut chosen: Vec<Mode> = Vec::with_capacity(sectors.len());
    for sector in &sectors {
        match best_mode(tri, sector) {
            Some(mode) => chosen.push(mode),
            None => return false,
        }
    }
    apply_removal(tri, &sectors, &chosen, flags);
    true
}

/// Enumerates the removal modes of a sector and returns the best valid one.
fn best_mode(tri: &Triangulation, sector: &Sector) -> Option<Mode> {
    let link = &sector.link;
    let k = link.len() - 1;
    if k < 2 {
        return None;
    }
    let (first, last) = (tri.point(link[0]), tri.point(link[k]));
    // The restored segment Lk -> L0 must keep every other link vertex strictly
    // on its left, or the sector's polygon would not be simple.
    for &v in &link[1..k] {
        if orient2d(last, first, tri.point(v)) != Orientation::CounterClockwise {
            return None;
        }
    }
    let mut best: Option<Mode> = None;
    for ci in 0..=k {
        let c = link[ci];
        let mut triangles = Vec::with_capacity(k - 1);
        let mut valid = true;
        let mut min_angle = f64::INFINITY;
        // Polygon edges (L_j, L_j+1) and the closing edge (L_k, L_0).
        for j in 0..=k {
            let (u, w) = if j < k {
                (link[j], link[j + 1])
            } else {
                (link[k], link[0])
            };
            if u == c || w == c {
                continue;
            }
            let (pc, pu, pw) = (tri.point(c), tri.point(u), tri.point(w));
            if orient2d(pc, pu, pw) != Orientation::CounterClockwise {
                valid = false; // Jacobian <= 0 (eq. (7) and eq. (8))
                break;
            }
            min_angle = min_angle.min(min_angle_deg(pc, pu, pw));
            triangles.push([c, u, w]);
        }
        if !valid || triangles.len() != k - 1 {
            continue;
        }
        if best.as_ref().is_none_or(|b| min_angle > b.min_angle) {
            best = Some(Mode {
                triangles,
                min_angle,
            });
        }
    }
    best
}

/// Replaces the sectors' triangles by the chosen modes' triangles
/// ([`Triangulation::replace_region`]); the restored segment of each sector
/// (its closing edge L_k -> L_0) carries the segment's flags.
fn apply_removal(tri: &mut Triangulation, sectors: &[Sector], modes: &[Mode], flags: u8) {
    let old: Vec<u32> = sectors
        .iter()
        .flat_map(|sector| sector.triangles.iter().copied())
        .collect();
    let new: Vec<NewTriangle> = sectors
        .iter()
        .zip(modes)
        .flat_map(|(sector, mode)| {
            let domain = tri.domain(sector.triangles[0]);
            mode.triangles
                .iter()
                .map(move |&v| NewTriangle { v, domain })
        })
        .collect();
    let restored: Vec<((u32, u32), u8)> = sectors
        .iter()
        .map(|sector| ((sector.link[sector.link.len() - 1], sector.link[0]), flags))
        .collect();
    tri.replace_region(&old, &new, &restored);
}
