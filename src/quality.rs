//! Element and mesh quality: angles, radius ratio, area per triangle, and the
//! spacing conformance of the whole mesh.
//!
//! Every measure is computed from local coordinate differences (edge vectors),
//! never from absolute coordinates, so a mesh in UTM coordinates (x ~ 5e5,
//! y ~ 4e6) gets the same figures as the same mesh near the origin. Twice the
//! signed area comes from the exact-sign orient2d of [`crate::predicates`], so
//! "degenerate" (zero area) is decided exactly, not by a tolerance.
//!
//! Nothing here panics or returns NaN: a degenerate triangle (zero area,
//! repeated node, non-finite coordinate or a node index out of range) is
//! reported with minimum angle 0, maximum angle 180 and radius ratio 0, the
//! worst value of each measure, so it can never hide in a summary.
//!
//! ```
//! use psmesh::quality::triangle_quality;
//! let q = triangle_quality([0.0, 0.0], [1.0, 0.0], [0.5, 0.75f64.sqrt()]);
//! assert!((q.min_angle_deg - 60.0).abs() < 1e-9);
//! assert!((q.radius_ratio - 1.0).abs() < 1e-12);
//! ```

use std::fmt;

use glam::DVec2;

use crate::mesh::Mesh;
use crate::predicates::unit_scale;
pub use crate::shape::{triangle_quality, TriangleQuality};

/// Quality of triangle `t` of `mesh`; `None` when `t` is out of range. A
/// triangle naming a node that does not exist is reported as degenerate.
pub fn element_quality(mesh: &Mesh, t: usize) -> Option<TriangleQuality> {
    let tri = mesh.triangles.get(t)?;
    let corner = |i: usize| mesh.nodes.get(tri[i] as usize).copied();
    Some(match (corner(0), corner(1), corner(2)) {
        (Some(a), Some(b), Some(c)) => triangle_quality(a, b, c),
        _ => TriangleQuality::DEGENERATE,
    })
}

/// Summary quality of a whole mesh, from [`mesh_quality`].
///
/// For an empty mesh every statistic is 0 (no NaN).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MeshQuality {
    /// Number of triangles.
    pub triangles: usize,
    /// Triangles with zero area (or broken node indices / non-finite coordinates).
    pub degenerate_triangles: usize,
    /// Triangles whose corners run clockwise (negative area).
    pub inverted_triangles: usize,
    /// Smallest interior angle over all triangles, degrees.
    pub min_angle_deg: f64,
    /// Mean over triangles of each triangle's smallest angle, degrees.
    pub mean_min_angle_deg: f64,
    /// Largest interior angle over all triangles, degrees.
    pub max_angle_deg: f64,
    /// Mean normalised radius ratio 2 r_in / R_circ (1 = all equilateral).
    pub mean_radius_ratio: f64,
    /// Smallest normalised radius ratio.
    pub min_radius_ratio: f64,
    /// Sum of the absolute triangle areas.
    pub total_area: f64,
    /// Number of unique mesh edges (an edge shared by two triangles counts once).
    pub edges: usize,
    /// Edges with zero or non-finite length or without a usable spacing at an
    /// end node; each makes [`MeshQuality::spacing_efficiency`] 0.
    pub degenerate_edges: usize,
    /// Spacing efficiency tau = exp(mean over unique edges of ln(min(l/s, s/l))),
    /// with l the edge length and s the mean spacing of its two end nodes
    /// ([`Mesh::node_spacing`]). 1 means every edge has exactly the wanted length.
    pub spacing_efficiency: f64,
    /// Smallest l/s over the edges (0 when there are no edges).
    pub min_length_ratio: f64,
    /// Largest l/s over the edges (0 when there are no edges).
    pub max_length_ratio: f64,
}

impl fmt::Display for MeshQuality {
    /// One line for people: `triangles 1234, min angle 31.2 deg (mean 47.9), ...`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "triangles {}, min angle {:.2} deg (mean {:.2}), max angle {:.2} deg, \
             radius ratio min {:.3} mean {:.3}, edges {}, spacing efficiency {:.4} \
             (l/s in [{:.3}, {:.3}])",
            self.triangles,
            self.min_angle_deg,
            self.mean_min_angle_deg,
            self.max_angle_deg,
            self.min_radius_ratio,
            self.mean_radius_ratio,
            self.edges,
            self.spacing_efficiency,
            self.min_length_ratio,
            self.max_length_ratio,
        )?;
        if self.degenerate_triangles + self.inverted_triangles + self.degenerate_edges > 0 {
            write!(
                f,
                ", DEGENERATE triangles {} inverted {} degenerate edges {}",
                self.degenerate_triangles, self.inverted_triangles, self.degenerate_edges
            )?;
        }
        Ok(())
    }
}

/// The unique edges of the triangles, each as (smaller node, larger node),
/// sorted. Built from the triangle list alone (not from the neighbour links),
/// so the figures stay honest even when the links are wrong.
pub fn unique_edges(mesh: &Mesh) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = Vec::with_capacity(mesh.triangles.len() * 3);
    for tri in &mesh.triangles {
        for i in 0..3 {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            edges.push([a.min(b), a.max(b)]);
        }
    }
    edges.sort_unstable();
    edges.dedup();
    edges
}

/// Measures every triangle and every unique edge of `mesh`.
pub fn mesh_quality(mesh: &Mesh) -> MeshQuality {
    let mut q = triangle_figures(mesh, |_, _| {});
    edge_figures(mesh, &mut q);
    q
}

/// The triangle figures of [`MeshQuality`], calling `each(t, quality)` for
/// every triangle on the way.
fn triangle_figures(mesh: &Mesh, mut each: impl FnMut(usize, &TriangleQuality)) -> MeshQuality {
    let mut q = MeshQuality {
        triangles: mesh.triangles.len(),
        min_angle_deg: f64::INFINITY,
        min_radius_ratio: f64::INFINITY,
        ..MeshQuality::default()
    };
    let mut sum_min_angle = 0.0;
    let mut sum_ratio = 0.0;
    for t in 0..mesh.triangles.len() {
        let e = element_quality(mesh, t).unwrap_or(TriangleQuality::DEGENERATE);
        each(t, &e);
        if e.is_degenerate() {
            q.degenerate_triangles += 1;
        } else if e.area < 0.0 {
            q.inverted_triangles += 1;
        }
        q.min_angle_deg = q.min_angle_deg.min(e.min_angle_deg);
        q.max_angle_deg = q.max_angle_deg.max(e.max_angle_deg);
        q.min_radius_ratio = q.min_radius_ratio.min(e.radius_ratio);
        sum_min_angle += e.min_angle_deg;
        sum_ratio += e.radius_ratio;
        q.total_area += e.area.abs();
    }
    if q.triangles > 0 {
        q.mean_min_angle_deg = sum_min_angle / q.triangles as f64;
        q.mean_radius_ratio = sum_ratio / q.triangles as f64;
    } else {
        q.min_angle_deg = 0.0;
        q.min_radius_ratio = 0.0;
    }
    q
}

/// The edge figures of [`MeshQuality`] (count, degenerate edges, tau, the
/// smallest and largest l/s), from one pass over [`unique_edges`]; returns
/// the number of edges with l/s in [`LENGTH_BAND`].
fn edge_figures(mesh: &Mesh, q: &mut MeshQuality) -> usize {
    let edges = unique_edges(mesh);
    q.edges = edges.len();
    let mut sum_log = 0.0;
    let mut min_ratio = f64::INFINITY;
    let mut max_ratio = 0.0f64;
    let mut within = 0usize;
    for [a, b] in edges {
        match edge_length_ratio(mesh, a, b) {
            Some(ratio) => {
                // ln(min(r, 1/r)) = -|ln r|.
                sum_log -= ratio.ln().abs();
                min_ratio = min_ratio.min(ratio);
                max_ratio = max_ratio.max(ratio);
                within += usize::from((LENGTH_BAND.0..=LENGTH_BAND.1).contains(&ratio));
            }
            None => q.degenerate_edges += 1,
        }
    }
    if q.edges > 0 {
        q.spacing_efficiency = if q.degenerate_edges > 0 {
            0.0 // one edge with ratio 0 (or unknown) drives the geometric mean to 0
        } else {
            (sum_log / q.edges as f64).exp()
        };
        q.min_length_ratio = if q.degenerate_edges > 0 {
            0.0
        } else {
            min_ratio
        };
        q.max_length_ratio = max_ratio;
    }
    within
}

/// l/s of edge (a, b): its length over the mean spacing of its end nodes, or
/// `None` when that is not a positive finite number.
fn edge_length_ratio(mesh: &Mesh, a: u32, b: u32) -> Option<f64> {
    let pa = DVec2::from(*mesh.nodes.get(a as usize)?);
    let pb = DVec2::from(*mesh.nodes.get(b as usize)?);
    let sa = *mesh.node_spacing.get(a as usize)?;
    let sb = *mesh.node_spacing.get(b as usize)?;
    let d = pb - pa;
    let length = d.x.hypot(d.y); // no underflow at 1e-250, no overflow at 1e250
    let spacing = 0.5 * (sa + sb);
    let ratio = length / spacing;
    (sa > 0.0 && sb > 0.0 && ratio > 0.0 && ratio.is_finite()).then_some(ratio)
}

/// Histogram of the triangles' smallest angles over [0, 60] degrees in `bins`
/// equal bins (bin k holds angles in [60 k / bins, 60 (k+1) / bins); 60 itself
/// goes into the last bin). Empty when `bins == 0`. Degenerate triangles count
/// in bin 0.
pub fn min_angle_histogram(mesh: &Mesh, bins: usize) -> Vec<usize> {
    let mut counts = vec![0usize; bins];
    if bins == 0 {
        return counts;
    }
    for t in 0..mesh.triangles.len() {
        let angle = element_quality(mesh, t)
            .unwrap_or(TriangleQuality::DEGENERATE)
            .min_angle_deg;
        let k = ((angle / 60.0) * bins as f64).floor();
        // Clamp: rounding may give an angle a hair above 60 or the cast may saturate.
        let k = if k.is_finite() && k > 0.0 {
            (k as usize).min(bins - 1)
        } else {
            0
        };
        counts[k] += 1;
    }
    counts
}

/// Edges with l/s in this band count as well sized in
/// [`QualitySummary::edges_within_band`].
pub const LENGTH_BAND: (f64, f64) = (0.7, 1.4);

/// The angle bar of the quality summary, degrees.
pub const ANGLE_BAR_DEG: f64 = 30.0;

/// A boundary corner whose angle inside its domain is below this many
/// degrees is sharp: a triangle touching it cannot reach [`ANGLE_BAR_DEG`],
/// so the summary counts those triangles apart.
pub const SHARP_CORNER_DEG: f64 = 60.0;

/// Number of 5-degree bins of [`QualitySummary::min_angle_histogram`].
pub const HISTOGRAM_BINS: usize = 12;

/// Everything measured on one element.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ElementQuality {
    /// Smallest angle, degrees.
    pub min_angle_deg: f64,
    /// Largest angle, degrees.
    pub max_angle_deg: f64,
    /// Normalised radius ratio 2 r / R, 1 for an equilateral triangle.
    pub radius_ratio: f64,
    /// The Jacobian of eq. (7) and eq. (8): det [[xi - xk, yi - yk], [xj - xi, yj - yi]],
    /// the same at the three corners (twice the signed area); > 0 for a
    /// counter-clockwise triangle.
    pub jacobian: f64,
}

/// Quality of every triangle, in triangle order.
pub fn element_qualities(mesh: &Mesh) -> Vec<ElementQuality> {
    (0..mesh.triangles.len())
        .map(|t| {
            let q = element_quality(mesh, t).unwrap_or(TriangleQuality::DEGENERATE);
            ElementQuality {
                min_angle_deg: q.min_angle_deg,
                max_angle_deg: q.max_angle_deg,
                radius_ratio: q.radius_ratio,
                jacobian: 2.0 * q.area,
            }
        })
        .collect()
}

/// l/s of every unique edge (the order of [`unique_edges`]); 0 for an edge
/// without a usable length or spacing.
pub fn edge_length_ratios(mesh: &Mesh) -> Vec<f64> {
    unique_edges(mesh)
        .into_iter()
        .map(|[a, b]| edge_length_ratio(mesh, a, b).unwrap_or(0.0))
        .collect()
}

/// Per node: true when the node is a sharp corner, a node of the boundary
/// edges with a sector below [`SHARP_CORNER_DEG`]: the triangles around it
/// between two consecutive input edges (ring edges, interfaces and
/// embedded lines alike, or the mesh's boundary) meet there at a total
/// angle below it. So a river that turns sharply, or meets a ring at a
/// small angle, makes a sharp corner as a ring's corner does (the same
/// rule as the guarantee's, `interior::cleanup::smallest_sector_deg`).
pub fn sharp_corners(mesh: &Mesh) -> Vec<bool> {
    let n = mesh.nodes.len();
    let mut on_boundary = vec![false; n];
    let mut constrained = std::collections::HashSet::new();
    for e in &mesh.boundary_edges {
        for &v in &e.nodes {
            if let Some(b) = on_boundary.get_mut(v as usize) {
                *b = true;
            }
        }
        constrained.insert((e.nodes[0].min(e.nodes[1]), e.nodes[0].max(e.nodes[1])));
    }
    // Every corner (3 t + k) of a triangle at a boundary node, with its
    // angle; corners across an unconstrained side at the same node are one
    // sector (union-find).
    let corners = 3 * mesh.triangles.len();
    let mut parent: Vec<u32> = (0..corners as u32).collect();
    let mut angle = vec![0.0f64; corners];
    let mut node_of = vec![u32::MAX; corners];
    let mut side_corners: std::collections::HashMap<(u32, u32), u32> =
        std::collections::HashMap::new();
    fn root(parent: &mut [u32], mut c: u32) -> u32 {
        while parent[c as usize] != c {
            let up = parent[parent[c as usize] as usize];
            parent[c as usize] = up;
            c = up;
        }
        c
    }
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let Some(p) = tri
            .iter()
            .map(|&v| mesh.nodes.get(v as usize).map(|&q| DVec2::from(q)))
            .collect::<Option<Vec<DVec2>>>()
        else {
            continue;
        };
        for k in 0..3 {
            let v = tri[k];
            if !on_boundary.get(v as usize).copied().unwrap_or(false) {
                continue;
            }
            let c = (3 * t + k) as u32;
            let (u, w) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            // A power of two brings both to order one (exact): the angle's
            // products neither underflow nor overflow at any scale.
            let scale = unit_scale(u.abs().max(w.abs()).max_element());
            let (u, w) = (u * scale, w * scale);
            angle[c as usize] = u.perp_dot(w).abs().atan2(u.dot(w)).to_degrees();
            node_of[c as usize] = v;
            for other in [tri[(k + 1) % 3], tri[(k + 2) % 3]] {
                if constrained.contains(&(v.min(other), v.max(other))) {
                    continue;
                }
                match side_corners.entry((v, other)) {
                    std::collections::hash_map::Entry::Vacant(slot) => {
                        slot.insert(c);
                    }
                    std::collections::hash_map::Entry::Occupied(slot) => {
                        let (a, b) = (root(&mut parent, *slot.get()), root(&mut parent, c));
                        if a != b {
                            parent[a.max(b) as usize] = a.min(b);
                        }
                    }
                }
            }
        }
    }
    drop(side_corners);
    let mut sum = vec![0.0f64; corners];
    for c in 0..corners as u32 {
        if node_of[c as usize] != u32::MAX {
            let r = root(&mut parent, c);
            sum[r as usize] += angle[c as usize];
        }
    }
    let mut sharp = vec![false; n];
    for c in 0..corners {
        if node_of[c] != u32::MAX && parent[c] == c as u32 && sum[c] < SHARP_CORNER_DEG {
            sharp[node_of[c] as usize] = true;
        }
    }
    sharp
}

/// Per triangle: true when the angle bar does not apply to it, because it
/// touches a sharp corner ([`sharp_corners`]) or spans its wedge (its three
/// nodes all lie on the input edges that meet at the corner, in the
/// triangle's domain: no mesh keeps the bar across a narrow wedge near its
/// apex). The input edges are those of [`Mesh::boundary_edges`], by
/// (domain, ring, edge).
pub fn excused_triangles(mesh: &Mesh) -> Vec<bool> {
    let sharp = sharp_corners(mesh);
    let n = mesh.nodes.len();
    let is_sharp = |v: u32| sharp.get(v as usize).copied().unwrap_or(false);
    // The nodes of every input edge, and the input edges at every node.
    let mut nodes_of: std::collections::BTreeMap<(i32, u32, u32), Vec<u32>> =
        std::collections::BTreeMap::new();
    for e in &mesh.boundary_edges {
        let list = nodes_of.entry((e.domain, e.ring, e.edge)).or_default();
        list.extend(e.nodes.iter().copied().filter(|&v| (v as usize) < n));
    }
    let mut keys_at: Vec<Vec<(i32, u32, u32)>> = vec![Vec::new(); n];
    for (key, list) in &mut nodes_of {
        list.sort_unstable();
        list.dedup();
        for &v in list.iter() {
            keys_at[v as usize].push(*key);
        }
    }
    // Per node: the (sharp corner, domain) wedges it lies in.
    let mut wedges: Vec<Vec<(u32, i32)>> = vec![Vec::new(); n];
    for c in (0..n as u32).filter(|&c| is_sharp(c)) {
        for key in &keys_at[c as usize] {
            for &v in &nodes_of[key] {
                if !wedges[v as usize].contains(&(c, key.0)) {
                    wedges[v as usize].push((c, key.0));
                }
            }
        }
    }
    mesh.triangles
        .iter()
        .enumerate()
        .map(|(t, tri)| {
            if tri.iter().any(|&v| is_sharp(v)) {
                return true;
            }
            let domain = mesh.triangle_domain.get(t).copied().unwrap_or(0);
            let Some(first) = wedges.get(tri[0] as usize) else {
                return false;
            };
            first.iter().any(|&(c, d)| {
                (d == domain || d == 0)
                    && tri[1..].iter().all(|&v| {
                        wedges
                            .get(v as usize)
                            .is_some_and(|w| w.iter().any(|&(c2, _)| c2 == c))
                    })
            })
        })
        .collect()
}

/// The quality summary of a mesh or of one domain.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct QualitySummary {
    /// Domain id, or 0 for the whole mesh.
    pub domain: i32,
    /// The figures of [`mesh_quality`] over these triangles.
    pub mesh: MeshQuality,
    /// Percentiles 1, 5, 50 of the triangles' smallest angles, degrees
    /// (nearest rank).
    pub min_angle_percentiles_deg: [f64; 3],
    /// Percentiles 1, 5, 50 of the radius ratios 2r/R.
    pub radius_ratio_percentiles: [f64; 3],
    /// Triangles per 5-degree bin of smallest angle: bin k holds [5k, 5k + 5),
    /// 60 in the last bin.
    pub min_angle_histogram: [usize; HISTOGRAM_BINS],
    /// Share of the edges with l/s in [`LENGTH_BAND`].
    pub edges_within_band: f64,
    /// Triangles with a smallest angle below [`ANGLE_BAR_DEG`].
    pub triangles_below_bar: usize,
    /// Triangles touching a sharp corner or spanning its wedge
    /// ([`excused_triangles`]).
    pub triangles_at_sharp_corners: usize,
    /// Triangles below the bar that neither touch a sharp corner nor span
    /// its wedge.
    pub triangles_below_bar_away_from_sharp_corners: usize,
    /// Smallest angle over the triangles that neither touch a sharp corner
    /// nor span its wedge, degrees.
    pub min_angle_away_from_sharp_corners_deg: f64,
}

/// The nearest-rank percentile `p` (0-100) of sorted `values` (0 when empty).
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// The triangles of domain `domain` (all when 0) as a mesh of their own,
/// with the nodes, spacings and boundary edges of the whole.
fn domain_part(mesh: &Mesh, domain: i32) -> Mesh {
    let keep: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&t| domain == 0 || mesh.triangle_domain.get(t) == Some(&domain))
        .collect();
    Mesh {
        nodes: mesh.nodes.clone(),
        node_spacing: mesh.node_spacing.clone(),
        triangles: keep.iter().map(|&t| mesh.triangles[t]).collect(),
        triangle_domain: keep
            .iter()
            .map(|&t| mesh.triangle_domain.get(t).copied().unwrap_or(0))
            .collect(),
        neighbors: Vec::new(),
        triangles6: keep
            .iter()
            .filter_map(|&t| mesh.triangles6.get(t).copied())
            .collect(),
        boundary_edges: mesh.boundary_edges.clone(),
        report: Default::default(),
        spacing_field: None,
    }
}

/// The quality summary of domain `domain` of `mesh` (the whole mesh when 0).
/// Measures every triangle once, keeping only its smallest angle and radius
/// ratio (for the percentiles), and every unique edge once.
pub fn quality_summary(mesh: &Mesh, domain: i32) -> QualitySummary {
    let part;
    let whole = domain == 0 || mesh.triangle_domain.iter().all(|&d| d == domain);
    let mesh = if whole {
        mesh
    } else {
        part = domain_part(mesh, domain);
        &part
    };
    let excused = excused_triangles(mesh);
    let mut summary = QualitySummary {
        domain,
        min_angle_away_from_sharp_corners_deg: if mesh.triangles.is_empty() { 0.0 } else { 60.0 },
        ..QualitySummary::default()
    };
    let mut angles: Vec<f64> = Vec::with_capacity(mesh.triangles.len());
    let mut ratios: Vec<f64> = Vec::with_capacity(mesh.triangles.len());
    summary.mesh = triangle_figures(mesh, |t, e| {
        angles.push(e.min_angle_deg);
        ratios.push(e.radius_ratio);
        let k = (e.min_angle_deg / 5.0).floor();
        let k = if k.is_finite() && k > 0.0 {
            (k as usize).min(HISTOGRAM_BINS - 1)
        } else {
            0
        };
        summary.min_angle_histogram[k] += 1;
        let at_sharp = excused.get(t).copied().unwrap_or(false);
        let below = e.min_angle_deg < ANGLE_BAR_DEG;
        summary.triangles_below_bar += usize::from(below);
        if at_sharp {
            summary.triangles_at_sharp_corners += 1;
        } else {
            summary.triangles_below_bar_away_from_sharp_corners += usize::from(below);
            summary.min_angle_away_from_sharp_corners_deg = summary
                .min_angle_away_from_sharp_corners_deg
                .min(e.min_angle_deg);
        }
    });
    drop(excused);
    angles.sort_unstable_by(f64::total_cmp);
    ratios.sort_unstable_by(f64::total_cmp);
    for (k, p) in [1.0, 5.0, 50.0].into_iter().enumerate() {
        summary.min_angle_percentiles_deg[k] = percentile(&angles, p);
        summary.radius_ratio_percentiles[k] = percentile(&ratios, p);
    }
    drop((angles, ratios));
    let within = edge_figures(mesh, &mut summary.mesh);
    if summary.mesh.edges > 0 {
        summary.edges_within_band = within as f64 / summary.mesh.edges as f64;
    }
    summary
}

/// The summary of the whole mesh (domain 0) followed by one per domain id,
/// in increasing id order.
pub fn quality_summaries(mesh: &Mesh) -> Vec<QualitySummary> {
    let mut ids: Vec<i32> = mesh.triangle_domain.clone();
    ids.sort_unstable();
    ids.dedup();
    let whole = quality_summary(mesh, 0);
    if let [only] = ids[..] {
        if only == 0 {
            return vec![whole];
        }
        // One domain: its summary is the whole mesh's.
        let mut domain = whole.clone();
        domain.domain = only;
        return vec![whole, domain];
    }
    let mut out = vec![whole];
    out.extend(
        ids.into_iter()
            .filter(|&d| d != 0)
            .map(|d| quality_summary(mesh, d)),
    );
    out
}

impl fmt::Display for QualitySummary {
    /// Two lines for people: the [`MeshQuality`] line, then percentiles,
    /// the bar counts and the 5-degree histogram.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}", self.mesh)?;
        write!(
            f,
            "min angle p1/p5/p50 {:.2}/{:.2}/{:.2} deg, radius ratio p1/p5/p50 {:.3}/{:.3}/{:.3}, \
             edges in [0.7, 1.4] s {:.1} %, below 30 deg {} ({} away from sharp corners, \
             {} triangles at sharp corners; min angle away {:.2} deg), 5-deg histogram {:?}",
            self.min_angle_percentiles_deg[0],
            self.min_angle_percentiles_deg[1],
            self.min_angle_percentiles_deg[2],
            self.radius_ratio_percentiles[0],
            self.radius_ratio_percentiles[1],
            self.radius_ratio_percentiles[2],
            100.0 * self.edges_within_band,
            self.triangles_below_bar,
            self.triangles_below_bar_away_from_sharp_corners,
            self.triangles_at_sharp_corners,
            self.min_angle_away_from_sharp_corners_deg,
            self.min_angle_histogram,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: f64 = 1e-9;

    fn mesh(nodes: Vec<[f64; 2]>, spacing: Vec<f64>, triangles: Vec<[u32; 3]>) -> Mesh {
        Mesh {
            triangle_domain: vec![1; triangles.len()],
            neighbors: vec![[crate::NO_NEIGHBOR; 3]; triangles.len()],
            nodes,
            node_spacing: spacing,
            triangles,
            ..Mesh::default()
        }
    }

    #[test]
    fn equilateral_is_perfect() {
        let h = 0.75f64.sqrt();
        let q = triangle_quality([0.0, 0.0], [1.0, 0.0], [0.5, h]);
        assert!((q.min_angle_deg - 60.0).abs() < TOL);
        assert!((q.max_angle_deg - 60.0).abs() < TOL);
        assert!((q.radius_ratio - 1.0).abs() < 1e-12);
        assert!(q.radius_ratio <= 1.0);
        assert!((q.area - h / 2.0).abs() < 1e-15);
    }

    #[test]
    fn right_isosceles_known_values() {
        let q = triangle_quality([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
        assert!((q.min_angle_deg - 45.0).abs() < TOL);
        assert!((q.max_angle_deg - 90.0).abs() < TOL);
        // r = (2 - sqrt 2)/2, R = sqrt 2 / 2: 2r/R = 2 (sqrt 2 - 1).
        assert!((q.radius_ratio - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-12);
        assert_eq!(q.area, 0.5);
    }

    #[test]
    fn clockwise_has_negative_area_same_shape() {
        let ccw = triangle_quality([0.0, 0.0], [3.0, 0.0], [0.0, 4.0]);
        let cw = triangle_quality([0.0, 0.0], [0.0, 4.0], [3.0, 0.0]);
        assert_eq!(ccw.area, 6.0);
        assert_eq!(cw.area, -6.0);
        assert!(!cw.is_degenerate());
        assert!((ccw.min_angle_deg - cw.min_angle_deg).abs() < 1e-12);
        // 3-4-5 triangle: smallest angle atan(3/4).
        assert!((ccw.min_angle_deg - 0.75f64.atan().to_degrees()).abs() < TOL);
        // r = 1, R = 2.5.
        assert!((ccw.radius_ratio - 0.8).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_give_worst_values_not_nan() {
        let cases = [
            ([0.0, 0.0], [1.0, 0.0], [2.0, 0.0]),      // collinear
            ([1.0, 1.0], [1.0, 1.0], [2.0, 3.0]),      // repeated node
            ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]),      // a point
            ([f64::NAN, 0.0], [1.0, 0.0], [0.0, 1.0]), // not finite
            ([f64::INFINITY, 0.0], [1.0, 0.0], [0.0, 1.0]),
        ];
        for (a, b, c) in cases {
            let q = triangle_quality(a, b, c);
            assert_eq!(q, TriangleQuality::DEGENERATE, "{a:?} {b:?} {c:?}");
            assert!(q.is_degenerate());
        }
    }

    #[test]
    fn tiny_and_huge_triangles_keep_their_shape() {
        // Without scaling, 16 A^2 and the length products underflow (0 / 0)
        // for sides ~1e-90 and overflow for sides ~1e90.
        for scale in [1e-250, 1e-90, 1e-30, 1.0, 1e30, 1e90, 1e250] {
            let q = triangle_quality([0.0, 0.0], [scale, 0.0], [0.0, scale]);
            assert!(!q.is_degenerate(), "{scale}");
            assert!(q.area > 0.0 || scale < 1e-150, "{scale}"); // 1e-500 underflows
            assert!((q.min_angle_deg - 45.0).abs() < 1e-9, "{scale}");
            assert!(
                (q.radius_ratio - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-12,
                "{scale}"
            );
        }
        // Side lengths beyond f64: the shape is still measured (the area
        // in the user's units overflows), never NaN.
        let q = triangle_quality([-1e308, -1e308], [1e308, -1e308], [0.0, 1e308]);
        assert!(!q.is_degenerate());
        assert!((q.min_angle_deg - 53.130102354156).abs() < 1e-6, "{q:?}");
        assert!(!q.min_angle_deg.is_nan() && !q.radius_ratio.is_nan());
        assert!(q.area > 0.0);
    }

    #[test]
    fn needle_angles_accurate() {
        // Angle at the tip is 2 atan(1e-8 / 1) ~ 1.1459e-6 degrees; acos-based
        // formulas lose it entirely.
        let q = triangle_quality([0.0, -1e-8], [1.0, 0.0], [0.0, 1e-8]);
        let expected = (2.0 * 1e-8f64.atan()).to_degrees();
        assert!((q.min_angle_deg - expected).abs() < 1e-6 * expected);
        assert!((q.max_angle_deg - 90.0).abs() < 1e-5);
        assert!(q.radius_ratio > 0.0 && q.radius_ratio < 1e-7);
    }

    #[test]
    fn far_from_origin_same_figures() {
        let (x0, y0) = (5.0e5, 4.2e6);
        let near = triangle_quality([0.0, 0.0], [0.25, 0.0], [0.1, 0.2]);
        let far = triangle_quality([x0, y0], [x0 + 0.25, y0], [x0 + 0.1, y0 + 0.2]);
        assert!((near.min_angle_deg - far.min_angle_deg).abs() < 1e-7);
        assert!((near.radius_ratio - far.radius_ratio).abs() < 1e-9);
        assert!((near.area - far.area).abs() < 1e-9 * near.area);
    }

    #[test]
    fn mesh_quality_of_unit_square_two_triangles() {
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            vec![1.0; 4],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let q = mesh_quality(&m);
        assert_eq!(q.triangles, 2);
        assert_eq!(q.edges, 5);
        assert_eq!(q.degenerate_triangles, 0);
        assert_eq!(q.inverted_triangles, 0);
        assert!((q.min_angle_deg - 45.0).abs() < TOL);
        assert!((q.mean_min_angle_deg - 45.0).abs() < TOL);
        assert!((q.max_angle_deg - 90.0).abs() < TOL);
        assert!((q.total_area - 1.0).abs() < 1e-15);
        // Four edges with l/s = 1 and the diagonal with sqrt 2:
        // tau = exp(-ln(sqrt 2) / 5) = 2^(-1/10).
        assert!((q.spacing_efficiency - 2f64.powf(-0.1)).abs() < 1e-12);
        assert!((q.min_length_ratio - 1.0).abs() < 1e-15);
        assert!((q.max_length_ratio - 2f64.sqrt()).abs() < 1e-15);
        let text = q.to_string();
        assert!(text.contains("triangles 2"), "{text}");
        assert!(!text.contains("DEGENERATE"), "{text}");
    }

    #[test]
    fn spacing_efficiency_symmetric_in_too_long_and_too_short() {
        // Equilateral, side 2: l/s = 2 with spacing 1, l/s = 1/2 with spacing 4.
        let long = mesh(
            vec![[0.0, 0.0], [2.0, 0.0], [1.0, 3f64.sqrt()]],
            vec![1.0; 3],
            vec![[0, 1, 2]],
        );
        let short = Mesh {
            node_spacing: vec![4.0; 3],
            ..long.clone()
        };
        let tl = mesh_quality(&long).spacing_efficiency;
        let ts = mesh_quality(&short).spacing_efficiency;
        assert!((tl - 0.5).abs() < 1e-12, "{tl}");
        assert!((ts - 0.5).abs() < 1e-12, "{ts}");
        // Graded spacing: s is the mean of the end spacings (1 and 3 -> 2).
        let graded = Mesh {
            node_spacing: vec![1.0, 3.0, 2.0],
            ..long.clone()
        };
        let q = mesh_quality(&graded);
        // Edge 0-1: s = 2, edge 1-2: s = 2.5, edge 0-2: s = 1.5.
        let expected = (-(0.0 + (2.5f64 / 2.0).ln() + (2.0f64 / 1.5).ln()) / 3.0).exp();
        assert!((q.spacing_efficiency - expected).abs() < 1e-12);
    }

    #[test]
    fn mesh_quality_counts_broken_triangles_without_panicking() {
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 0.0]],
            vec![1.0, 1.0, 1.0], // one spacing missing
            vec![[0, 1, 2], [0, 2, 1], [0, 1, 3], [0, 1, 9]],
        );
        let q = mesh_quality(&m);
        assert_eq!(q.triangles, 4);
        assert_eq!(q.inverted_triangles, 1);
        assert_eq!(q.degenerate_triangles, 2); // collinear and out-of-range index
        assert_eq!(q.min_angle_deg, 0.0);
        assert_eq!(q.max_angle_deg, 180.0);
        assert_eq!(q.min_radius_ratio, 0.0);
        assert!(q.degenerate_edges >= 2);
        assert_eq!(q.spacing_efficiency, 0.0);
        assert!(q.to_string().contains("DEGENERATE"));
        for v in [q.mean_min_angle_deg, q.mean_radius_ratio, q.total_area] {
            assert!(v.is_finite());
        }
    }

    #[test]
    fn empty_mesh_is_all_zero() {
        let q = mesh_quality(&Mesh::default());
        assert_eq!(q, MeshQuality::default());
        assert!(min_angle_histogram(&Mesh::default(), 6)
            .iter()
            .all(|&c| c == 0));
    }

    #[test]
    fn histogram_bins() {
        let h = 0.75f64.sqrt();
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [0.5, h], [0.0, 1.0], [2.0, 0.0]],
            vec![1.0; 5],
            // 60 deg, 45 deg, degenerate (0 deg).
            vec![[0, 1, 2], [0, 1, 3], [0, 1, 4]],
        );
        assert_eq!(min_angle_histogram(&m, 6), vec![1, 0, 0, 0, 1, 1]);
        assert_eq!(min_angle_histogram(&m, 1), vec![3]);
        assert!(min_angle_histogram(&m, 0).is_empty());
    }

    #[test]
    fn unique_edges_sorted_and_deduplicated() {
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            vec![1.0; 4],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        assert_eq!(
            unique_edges(&m),
            vec![[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
        );
    }
}
