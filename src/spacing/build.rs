//! Building the spacing field from the boundary stage's table: the local
//! feature size at its nodes, the gradation on its edges, and the
//! refinement that lets the linear interpolant carry the gradation.
//!
//! ```text
//!   recovered table          feature size          graded, refined
//!   (boundary nodes,    ->   h_i <- min(h_i,   ->  centroids of triangles
//!    wells, domains)         dist to the           larger than h / g, then
//!                            nearest feature       h_i <- min_j h_j + g d(i, j)
//!                            not incident)         again, until none is
//! ```

use std::collections::HashMap;

use glam::DVec2;

use super::{SpacingField, StartGrid, NONE};
use crate::error::MeshError;
use crate::grading::grade_spacing;
use crate::predicates::{incircle, CircleSide};
use crate::triangulation::{
    ccw, cw, Location, Triangulation, VertexKind, CONSTRAINED, NO_NEIGHBOR,
};

/// What boundary feature a vertex of the boundary stage's table lies on,
/// for the local feature size: two features limit each other's spacing
/// unless they are incident (the same, or a point and an edge that ends
/// there, or two edges that share an end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// Not a boundary feature (a rectangle corner, a removed vertex).
    None,
    /// An input point (a data point of a ring or a line, or a well).
    Point(u32),
    /// A point inside a graph edge.
    Edge {
        /// The edge, an index into `ValidGeometry::edges`.
        edge: u32,
        /// The input points it runs between.
        ends: [u32; 2],
    },
}

impl Feature {
    /// True when the two features do not limit each other.
    fn incident(self, other: Feature) -> bool {
        match (self, other) {
            (Feature::None, _) | (_, Feature::None) => true,
            (Feature::Point(i), Feature::Point(j)) => i == j,
            (Feature::Point(i), Feature::Edge { ends, .. })
            | (Feature::Edge { ends, .. }, Feature::Point(i)) => ends.contains(&i),
            (Feature::Edge { edge: e, ends: a }, Feature::Edge { edge: f, ends: b }) => {
                e == f || a.iter().any(|x| b.contains(x))
            }
        }
    }
}

/// The feature size lowers a node's spacing by at most this factor: a
/// feature far below the spacing (a sliver of a domain, two points an
/// ulp apart) is meshed at 1/64 of the spacing, not resolved.
const MAX_FEATURE_REFINEMENT: f64 = 64.0;

/// A background triangle is refined when its longest side is above this
/// times h_min / g (h_min its smallest corner spacing): the cone
/// h_j + g |x - x_j| then differs from its linear interpolant by at most
/// about an eighth of h over the triangle.
const REFINE_SIZE_OVER_GRADED: f64 = 1.0;

/// ... and above this times h_min: smaller triangles are the mesh's own
/// business (the interior methods resolve the field there).
const REFINE_SIZE_OVER_SPACING: f64 = 3.0;

/// The cones bend the field in a triangle when they fall below this
/// times its linear interpolant at the centroid.
const BENDS: f64 = 0.98;

/// Most refinement rounds of the background between two gradings.
const MAX_ROUNDS: usize = 64;

/// Most gradings of the background (each followed by refinement rounds).
const MAX_GRADINGS: usize = 6;

/// The caller's spacing at a point of the local frame, in local units
/// (the minimum of the caller's fields there), `None` where the caller sets
/// no constraint; an error stops the build (a spacing function's bad value).
pub type CallerSpacing<'a> = dyn FnMut(DVec2) -> Result<Option<f64>, MeshError> + 'a;

/// The caller's field as [`build_field`] takes it.
pub struct CallerInput<'a, 'b> {
    /// The caller's spacing at a point.
    pub spacing: &'a mut CallerSpacing<'b>,
    /// Points where the caller's field is known to have detail (the nodes
    /// of a background mesh, the centres of a raster's cells, local
    /// frame): each is tried as a background node before the centroid
    /// rounds, so that a fine feature between the background's centroids
    /// is not missed.
    pub seeds: &'a [DVec2],
    /// Most samples of `spacing` (and most background nodes added).
    pub max_samples: usize,
}

/// The background is refined for the caller's field where the linear
/// interpolant of the node spacings differs from the combined field (the
/// minimum of the geometry's and the caller's) at a triangle's centroid by
/// more than this fraction of the combined field.
const CALLER_TOLERANCE: f64 = 0.1;

/// ... and the triangle's longest side is above this times the smallest
/// spacing of its corners and its centroid: smaller triangles are the
/// mesh's own business.
const CALLER_REFINE_OVER_SPACING: f64 = 1.0;

/// ... and its smallest height above this times that spacing (a sliver
/// is left to the mesh).
const CALLER_MIN_HEIGHT: f64 = 0.5;

/// Most refinement rounds for the caller's field.
const MAX_CALLER_ROUNDS: usize = 64;

/// Nodes along a segment, each its position and the field's value there.
pub type NodesAlong = Vec<(DVec2, f64)>;

/// What [`build_field`] knows of the field at the table's
/// vertices and along its constrained segments, exactly.
#[derive(Debug, Clone, Default)]
pub struct FieldAtTable {
    /// The field at every vertex of the table, by id: a vertex of the
    /// background is one of its nodes, where the field is that node's
    /// value exactly, as [`SpacingField::at`] gives it there. NaN for a
    /// vertex that is a corner of no domain triangle (a rectangle corner, a
    /// removed vertex), where the field interpolates others.
    pub at_vertex: Vec<f64>,
    /// For each segment (u, w) of `segment_features` (lower id first): the
    /// background's nodes strictly inside it (where the refinement split the
    /// side) from u to w, with their values; `None` when they could not be
    /// followed along the segment. The field along the segment is linear
    /// between consecutive ones of u, these nodes and w.
    pub inside_segment: HashMap<(u32, u32), Option<NodesAlong>>,
}

/// Builds the field from `tri`, the boundary stage's table after recovery
/// (every live triangle tagged with its domain), whose vertex spacings are
/// the boundary's (eq. (6)) and the wells'. `features[v]` is the feature of
/// vertex v and `segment_features` the feature of every constrained
/// segment (by its end vertices, lower id first); `gradation` is g (0: no
/// gradation limit); at most `max_new` background nodes are added by the
/// refinement (the field is then coarser where the budget stopped it, still
/// well defined). `caller`, when given, is the caller's field with the
/// most samples it may take: it joins as a minimum before the gradation,
/// sampled at the background's nodes and at the centroids of the
/// refinement (`CALLER_TOLERANCE`). The field has no frame for user-unit
/// queries until [`SpacingField::set_frame`]. With the field, what the
/// build knows of it at the table's vertices and along its segments
/// ([`FieldAtTable`]).
pub fn build_field(
    tri: &Triangulation,
    features: &[Feature],
    segment_features: &HashMap<(u32, u32), Feature>,
    gradation: f64,
    max_new: usize,
    caller: Option<CallerInput<'_, '_>>,
) -> Result<(SpacingField, FieldAtTable), MeshError> {
    let mut background = tri.clone();
    let mut ties = Ties::default();
    break_ties(&mut background, &mut ties);
    limit_by_feature_size(&mut background, features, segment_features);
    if let Some(caller) = caller {
        apply_caller(&mut background, &mut ties, caller)?;
    }
    grade_spacing(&mut background, gradation);
    if gradation > 0.0 {
        refine(&mut background, &mut ties, gradation, max_new)?;
    }
    let (field, local_of_vertex) = flatten(&background);
    let at_vertex = (0..tri.vertex_count() as u32)
        .map(|v| match local_of_vertex[v as usize] {
            NONE => f64::NAN,
            _ => background.spacing(v),
        })
        .collect();
    let inside_segment = segment_features
        .keys()
        .map(|&(u, w)| {
            let inside = nodes_inside_segment(&background, tri.vertex_count(), u, w);
            ((u, w), inside)
        })
        .filter(|(_, inside)| inside.as_ref().is_none_or(|nodes| !nodes.is_empty()))
        .collect();
    Ok((
        field,
        FieldAtTable {
            at_vertex,
            inside_segment,
        },
    ))
}

/// The background's nodes strictly inside the table's constrained segment
/// from `u` to `w`, in order from `u`, with their values: the refinement
/// splits a constrained side at its midpoint (the halves stay constrained;
/// [`Refinement::Split`]), so they are followed from `u` along the
/// constrained sides to nodes the refinement made (ids from
/// `table_vertices` on) that lie on the segment's line, up to the rounding
/// of a midpoint, and ahead; `None` when that does not lead to `w` (a
/// bounded walk).
fn nodes_inside_segment(
    background: &Triangulation,
    table_vertices: usize,
    u: u32,
    w: u32,
) -> Option<NodesAlong> {
    let (pu, pw) = (background.point(u), background.point(w));
    let direction = pw - pu;
    let mut nodes = Vec::new();
    let mut fan = crate::triangulation::Fan::default();
    let (mut at, mut progress) = (u, 0.0);
    for _ in 0..background.vertex_count() {
        background.fan_into(at, &mut fan);
        let mut next = None;
        for &t in &fan.triangles {
            let tt = background.triangle(t);
            let k = tt.index_of(at)?;
            // The two sides of t at `at`, each with its far end.
            for (end, side) in [(ccw(k), cw(k)), (cw(k), ccw(k))] {
                let x = tt.v[end];
                if background.edge_flags(t, side) & CONSTRAINED == 0 {
                    continue;
                }
                if x == w {
                    next = Some((x, f64::INFINITY));
                    continue;
                }
                let offset = background.point(x) - pu;
                let ahead = offset.dot(direction);
                let off_line = direction.perp_dot(offset).abs();
                if (x as usize) >= table_vertices
                    && ahead > progress
                    && off_line <= ON_LINE_TOLERANCE * direction.length_squared()
                    && next.is_none()
                {
                    next = Some((x, ahead));
                }
            }
        }
        let (x, ahead) = next?;
        if x == w {
            return Some(nodes);
        }
        nodes.push((background.point(x), background.spacing(x)));
        (at, progress) = (x, ahead);
    }
    None
}

/// A refinement node lies on a segment's line for [`nodes_inside_segment`]
/// when its distance from the line is below this times the segment's
/// length: a midpoint's rounding, far below any angle between two
/// segments at a node.
const ON_LINE_TOLERANCE: f64 = 1e-9;

/// Most flips of [`break_ties`] per side of the table (each flip lowers a
/// sum of ranks, so the pass ends well before; the bound is a guard).
const MAX_TIE_FLIPS_PER_SIDE: usize = 4;

/// What [`break_ties`] must look at again: after a pass that ran to its
/// end every side is settled, and a side can only come unsettled when one
/// of its two triangles is made anew (an insertion makes triangles, all
/// listed by [`Triangulation::new_triangles`]; the triangles outside its
/// cavity keep their corners and change a link only across a new one).
#[derive(Debug, Default)]
struct Ties {
    /// True when the last pass ran to its end and `touched` lists every
    /// triangle made since (some of them dead or made again by now).
    settled: bool,
    /// The triangles made by insertions since the last pass.
    touched: Vec<u32>,
}

impl Ties {
    /// Notes the triangles the table's last insertion made.
    fn note_insertion(&mut self, tri: &Triangulation) {
        if self.settled {
            self.touched.extend_from_slice(tri.new_triangles());
        }
    }
}

/// Makes the background's triangulation a function of its nodes and
/// constrained sides alone. A Delaunay triangulation is unique but where
/// four or more nodes lie on one circle: there the table's diagonals
/// follow the order the nodes were inserted in, which follows the order of
/// the rings and domains. Every unconstrained side whose two triangles
/// share their circumcircle (exactly, or to within a frame's rounding:
/// [`nearly_cocircular`]) is flipped, until each such side
/// ends at the first node, in the order of the coordinates, of its
/// quadrilateral: every cocircular polygon becomes the fan from its first
/// node, whatever the input's order. The feature size, the gradation and
/// the interpolation all read the background's sides, so they then agree
/// to the last bit. Returns the number of flips.
///
/// The pass looks at the sides of every live triangle, in the order of
/// their ids, or, when `ties` is settled, at those of the triangles made
/// since the last pass and of their neighbours alone, in the same order:
/// every other side is settled and stays so until a flip of this pass
/// reaches it (which queues it again), so the same flips are made in the
/// same order and the table ends the same, to the slot.
fn break_ties(tri: &mut Triangulation, ties: &mut Ties) -> usize {
    let incremental = ties.settled;
    let mut work: Vec<(u32, usize)> = if incremental {
        let mut around: Vec<u32> = Vec::with_capacity(4 * ties.touched.len());
        for &t in &ties.touched {
            let tt = tri.triangle(t);
            if !tt.is_alive() {
                continue;
            }
            around.push(t);
            around.extend(
                tt.n.iter()
                    .copied()
                    .filter(|&n| n != NO_NEIGHBOR && tri.triangle(n).is_alive()),
            );
        }
        around.sort_unstable();
        around.dedup();
        around
            .into_iter()
            .flat_map(|t| (0..3).map(move |i| (t, i)))
            .collect()
    } else {
        tri.live_triangles()
            .flat_map(|t| (0..3).map(move |i| (t, i)))
            .collect()
    };
    ties.touched.clear();
    // The bound counts every side of the table; a pass that looks at some
    // of them counts the table only if its flips reach the bound of those.
    let mut limit = MAX_TIE_FLIPS_PER_SIDE.saturating_mul(work.len()) + 64;
    let mut limit_counts_all = !incremental;
    let mut flips = 0usize;
    let mut finished = true;
    while let Some((t, i)) = work.pop() {
        if flips >= limit && !limit_counts_all {
            let live = tri.live_triangles().count();
            limit = MAX_TIE_FLIPS_PER_SIDE.saturating_mul(3 * live) + 64;
            limit_counts_all = true;
        }
        if flips >= limit {
            finished = false;
            break;
        }
        if !is_tie_to_flip(tri, t, i) {
            continue;
        }
        if let Some((t2, u2)) = tri.flip(t, i) {
            flips += 1;
            work.extend([(t2, 0), (t2, 2), (u2, 0), (u2, 2)]);
        }
    }
    #[cfg(test)]
    if incremental && finished {
        let left = tri
            .live_triangles()
            .flat_map(|t| (0..3).map(move |i| (t, i)))
            .filter(|&(t, i)| is_tie_to_flip(tri, t, i) && tri.clone().flip(t, i).is_some())
            .count();
        assert_eq!(left, 0, "the incremental pass left sides to flip");
    }
    ties.settled = finished;
    flips
}

/// True when [`break_ties`] flips side `i` of live triangle `t`: an
/// unconstrained side inside one domain whose quadrilateral is cocircular
/// and whose first node (in the order of the coordinates) is an apex.
fn is_tie_to_flip(tri: &Triangulation, t: u32, i: usize) -> bool {
    let first = |a: DVec2, b: DVec2| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)).is_lt();
    let tt = tri.triangle(t);
    let u = tt.n[i];
    if !tt.is_alive()
        || u == NO_NEIGHBOR
        || tri.edge_flags(t, i) != 0
        || tri.domain(t) != tri.domain(u)
    {
        return false;
    }
    let uu = tri.triangle(u);
    let Some(j) = uu.side_towards(t) else {
        return false;
    };
    let [pp, pa, pb] = [tt.v[i], tt.v[ccw(i)], tt.v[cw(i)]].map(|v| tri.point(v));
    let pq = tri.point(uu.v[j]);
    // The side (a, b) stays when a or b comes first of the four.
    let apex_first = first(lex_min(pp, pq), lex_min(pa, pb));
    apex_first && nearly_cocircular(pp, pa, pb, pq)
}

/// Four points whose incircle determinant is below this times the fourth
/// power of their largest distance from the first are a tie for
/// [`break_ties`]: exactly cocircular ones, and those a frame's rounding
/// (the same geometry translated far from the origin) made so, whose
/// exact sign would follow that rounding.
const COCIRCULAR_TOLERANCE: f64 = 1e-9;

/// True when `d` lies on the circle through `a`, `b`, `c` (exactly, or
/// within [`COCIRCULAR_TOLERANCE`]).
fn nearly_cocircular(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    if incircle(a, b, c, d) == CircleSide::On {
        return true;
    }
    let [u, v, w] = [b - a, c - a, d - a];
    let lift = |p: DVec2| p.length_squared();
    let det = u.x * (v.y * lift(w) - lift(v) * w.y) - u.y * (v.x * lift(w) - lift(v) * w.x)
        + lift(u) * (v.x * w.y - v.y * w.x);
    let scale = lift(u).max(lift(v)).max(lift(w));
    det.abs() <= COCIRCULAR_TOLERANCE * scale * scale
}

/// The first of two points in the order of their coordinates.
fn lex_min(a: DVec2, b: DVec2) -> DVec2 {
    if b.x.total_cmp(&a.x).then(b.y.total_cmp(&a.y)).is_lt() {
        b
    } else {
        a
    }
}

/// Lowers every node's spacing to the local feature size there, measured
/// on the table: the length of each side between nodes of features that
/// are not incident, and the distance from a node to each constrained side
/// of its triangles whose feature is not incident to the node's. (The
/// nearest feature of a node is seen from it in the constrained Delaunay
/// triangulation of the features, up to the triangles around it.)
fn limit_by_feature_size(
    tri: &mut Triangulation,
    features: &[Feature],
    segment_features: &HashMap<(u32, u32), Feature>,
) {
    let feature = |v: u32| features.get(v as usize).copied().unwrap_or(Feature::None);
    let mut size = vec![f64::INFINITY; tri.vertex_count()];
    for t in tri.live_triangles() {
        if tri.domain(t) == 0 {
            continue;
        }
        let v = tri.triangle(t).v;
        let p = v.map(|u| tri.point(u));
        for i in 0..3 {
            let (a, b) = (v[(i + 1) % 3], v[(i + 2) % 3]);
            let (pa, pb) = (p[(i + 1) % 3], p[(i + 2) % 3]);
            if !feature(a).incident(feature(b)) {
                let d = pa.distance(pb);
                size[a as usize] = size[a as usize].min(d);
                size[b as usize] = size[b as usize].min(d);
            }
            if tri.edge_flags(t, i) & CONSTRAINED != 0 {
                let key = (a.min(b), a.max(b));
                let side = segment_features.get(&key).copied().unwrap_or(Feature::None);
                let apex = v[i];
                if !feature(apex).incident(side) {
                    let d = super::segment_distance(p[i], pa, pb);
                    size[apex as usize] = size[apex as usize].min(d);
                }
            }
        }
    }
    for (v, &s) in size.iter().enumerate() {
        let own = tri.spacing(v as u32);
        let limited = s.max(own / MAX_FEATURE_REFINEMENT);
        if limited.is_finite() && limited > 0.0 && limited < own {
            tri.set_spacing(v as u32, limited);
        }
    }
}

/// The caller's field as a minimum on the background: every node of a
/// domain triangle takes min(its spacing, the caller's), then, in rounds,
/// every triangle whose interpolant is not within [`CALLER_TOLERANCE`] of
/// min(the geometry's interpolant, the caller's field) at its centroid gets
/// the centroid with that value. The geometry's own values are kept apart
/// so that a new node gets the geometry's interpolant, not the caller's
/// minimum twice. At most `max_samples` samples (and as many new nodes):
/// past it the field is coarser where the budget stopped it, still well
/// defined. Samples and insertions go in the order of the triangles and
/// of the coordinates, so the caller is called in the same order every run.
fn apply_caller(
    tri: &mut Triangulation,
    ties: &mut Ties,
    input: CallerInput<'_, '_>,
) -> Result<(), MeshError> {
    let CallerInput {
        spacing: caller,
        seeds,
        max_samples,
    } = input;
    let mut own: Vec<f64> = (0..tri.vertex_count() as u32)
        .map(|v| tri.spacing(v))
        .collect();
    let mut used = vec![false; tri.vertex_count()];
    for t in tri.live_triangles() {
        if tri.domain(t) != 0 {
            for &v in &tri.triangle(t).v {
                used[v as usize] = true;
            }
        }
    }
    let mut samples = 0usize;
    for v in 0..tri.vertex_count() as u32 {
        if !used[v as usize] || samples >= max_samples {
            continue;
        }
        samples += 1;
        if let Some(h) = caller(tri.point(v))? {
            if h < tri.spacing(v) {
                tri.set_spacing(v, h);
            }
        }
    }
    // The seeds, in their order, each inserted where the interpolant is
    // not within the tolerance of the combined field there and the seed is
    // not closer than the combined field to a corner.
    let mut added = 0usize;
    let mut hint = NO_NEIGHBOR;
    for &p in seeds {
        if samples >= max_samples || added >= max_samples {
            break;
        }
        if !p.is_finite() {
            continue;
        }
        let location = if hint != NO_NEIGHBOR && tri.triangle(hint).is_alive() {
            tri.locate_from(p, hint)
        } else {
            tri.locate(p)
        };
        let t = match location {
            Location::Inside(t) => t,
            _ => continue, // on a node or a side, or outside: not a seed
        };
        hint = t;
        if tri.domain(t) == 0 {
            continue;
        }
        let v = tri.triangle(t).v;
        let q = v.map(|u| tri.point(u));
        let total = (q[1] - q[0]).perp_dot(q[2] - q[0]);
        if total <= 0.0 {
            continue;
        }
        let w = [
            (q[1] - p).perp_dot(q[2] - p) / total,
            (q[2] - p).perp_dot(q[0] - p) / total,
            (q[0] - p).perp_dot(q[1] - p) / total,
        ];
        let linear: f64 = (0..3).map(|k| w[k] * tri.spacing(v[k])).sum();
        let geometry: f64 = (0..3).map(|k| w[k] * own[v[k] as usize]).sum();
        samples += 1;
        let Some(wanted) = caller(p)? else {
            continue;
        };
        let target = wanted.min(geometry);
        let nearest = q
            .iter()
            .map(|c| c.distance(p))
            .fold(f64::INFINITY, f64::min);
        if linear <= (1.0 + CALLER_TOLERANCE) * target
            || nearest <= CALLER_REFINE_OVER_SPACING * target
        {
            continue;
        }
        let u = tri.push_vertex(p, target, VertexKind::Interior);
        tri.insert_vertex_in(u, t)
            .map_err(|_| MeshError::Internal {
                stage: "spacing field",
                detail: format!(
                    "a background point at ({}, {}) for the caller's field could not be inserted",
                    p.x, p.y
                ),
            })?;
        ties.note_insertion(tri);
        if own.len() <= u as usize {
            own.resize(u as usize + 1, f64::INFINITY);
        }
        own[u as usize] = geometry;
        added += 1;
        hint = NO_NEIGHBOR;
    }
    break_ties(tri, ties);
    // Samples at centroids, by the centroid's bits: a triangle the last
    // round left alone is not sampled again.
    let mut sampled: HashMap<(u64, u64), Option<f64>> = HashMap::new();
    for _ in 0..MAX_CALLER_ROUNDS {
        // The round's new samples first, in the order of a Morton code of
        // the centroid (queries near each other walk a few steps).
        let mut wanted_samples: Vec<(u64, DVec2)> = Vec::new();
        let (lo, hi) = bounding_box(tri);
        for t in tri.live_triangles() {
            if tri.domain(t) == 0 {
                continue;
            }
            let m = sorted_centroid(tri, t);
            if !sampled.contains_key(&(m.x.to_bits(), m.y.to_bits())) {
                wanted_samples.push((morton(m, lo, hi), m));
            }
        }
        wanted_samples.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(a.1.x.total_cmp(&b.1.x))
                .then(a.1.y.total_cmp(&b.1.y))
        });
        for (_, m) in wanted_samples {
            let key = (m.x.to_bits(), m.y.to_bits());
            if samples >= max_samples || sampled.contains_key(&key) {
                continue;
            }
            samples += 1;
            let s = caller(m)?;
            sampled.insert(key, s);
        }
        let mut candidates: Vec<(DVec2, f64, f64, u32)> = Vec::new();
        for t in tri.live_triangles() {
            if tri.domain(t) == 0 {
                continue;
            }
            let (v, p, h, h_min, longest) = sorted_triangle(tri, tri.triangle(t).v);
            if longest <= CALLER_REFINE_OVER_SPACING * h_min * (1.0 - CALLER_TOLERANCE) {
                continue; // cannot pass the test below: no sample
            }
            let m = (p[0] + p[1] + p[2]) / 3.0;
            let key = (m.x.to_bits(), m.y.to_bits());
            let Some(&sample) = sampled.get(&key) else {
                continue; // past the sample budget
            };
            let Some(wanted) = sample else {
                continue;
            };
            let geometry = (own[v[0] as usize] + own[v[1] as usize] + own[v[2] as usize]) / 3.0;
            let target = wanted.min(geometry);
            let linear = (h[0] + h[1] + h[2]) / 3.0;
            // Not a sliver: a centroid closer than a fraction of the
            // spacing to a side (a thin triangle along a boundary segment,
            // which centroids never split) is not a useful node.
            let height = (p[1] - p[0]).perp_dot(p[2] - p[0]).abs() / longest;
            let size = h_min.min(target);
            if (linear - target).abs() <= CALLER_TOLERANCE * target
                || longest <= CALLER_REFINE_OVER_SPACING * size
                || height <= CALLER_MIN_HEIGHT * size
            {
                continue;
            }
            candidates.push((m, target, geometry, walk_corner(tri, v, m)));
        }
        if candidates.is_empty() || added >= max_samples {
            break;
        }
        insertion_order(tri, &mut candidates, |c| c.0);
        candidates.truncate(max_samples - added);
        let mut last = None;
        for (m, target, geometry, corner) in candidates {
            let Some(v) = insert_background_point(
                tri,
                ties,
                m,
                target,
                (last, corner),
                " for the caller's field",
            )?
            else {
                continue;
            };
            if own.len() <= v as usize {
                own.resize(v as usize + 1, f64::INFINITY);
            }
            own[v as usize] = geometry;
            added += 1;
            last = Some(v);
        }
        break_ties(tri, ties);
    }
    Ok(())
}

/// The centroid of live triangle `t`, its corners summed in the order of
/// their coordinates (the same bits however the triangle is numbered).
fn sorted_centroid(tri: &Triangulation, t: u32) -> DVec2 {
    let mut p = tri.triangle(t).v.map(|u| tri.point(u));
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    (p[0] + p[1] + p[2]) / 3.0
}

/// The box of the table's points.
fn bounding_box(tri: &Triangulation) -> (DVec2, DVec2) {
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    for v in 0..tri.vertex_count() as u32 {
        let p = tri.point(v);
        if p.is_finite() {
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (lo, hi)
}

/// A Morton code of `p` in the box [lo, hi], 16 bits per coordinate.
fn morton(p: DVec2, lo: DVec2, hi: DVec2) -> u64 {
    let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
    let q = ((p - lo) / size * 65535.0).clamp(DVec2::ZERO, DVec2::splat(65535.0));
    let spread = |x: u64| {
        let mut x = x & 0xffff;
        x = (x | (x << 8)) & 0x00ff_00ff;
        x = (x | (x << 4)) & 0x0f0f_0f0f;
        x = (x | (x << 2)) & 0x3333_3333;
        (x | (x << 1)) & 0x5555_5555
    };
    spread(q.x as u64) | (spread(q.y as u64) << 1)
}

/// Puts a round's points in their order of insertion, a function of their
/// coordinates alone: a biased randomised order (levels of a hash of the
/// coordinates' bits, each level about half the size of the one after it,
/// and the points of a level along a Morton curve). The table after the
/// round is the same in any order (the constrained Delaunay triangulation
/// of its points, its ties broken after the round); the order sets the
/// work. Along a coordinate sweep, a fine boundary faced by a far coarse
/// node (a fan of thin triangles) is split one thin triangle after the
/// other, each insertion making the fan anew, so the work grows with the
/// square of the fan; in a randomised order the expected work per point
/// is about the logarithm of it, and the Morton order keeps the walks
/// short within a level.
fn insertion_order<T>(tri: &Triangulation, points: &mut [T], at: impl Fn(&T) -> DVec2) {
    let (lo, hi) = bounding_box(tri);
    let level = |p: DVec2| {
        let mut z = p.x.to_bits() ^ p.y.to_bits().rotate_left(32);
        // splitmix64's finaliser.
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        z.trailing_zeros().min(MAX_INSERTION_LEVEL)
    };
    points.sort_by_cached_key(|c| {
        let p = at(c);
        (
            std::cmp::Reverse(level(p)),
            morton(p, lo, hi),
            p.x.to_bits(),
            p.y.to_bits(),
        )
    });
}

/// Levels of [`insertion_order`] (the top one holds about 2^-24 of the
/// points).
const MAX_INSERTION_LEVEL: u32 = 24;

/// Refines the background in rounds: every triangle larger than the
/// graded spacing allows (see [`REFINE_SIZE_OVER_GRADED`]) gets its
/// centroid, with the spacing min(linear, the corners' cones), and the
/// gradation is applied again. Each round's points are chosen on the
/// round's table and inserted in the order of their coordinates.
fn refine(
    tri: &mut Triangulation,
    ties: &mut Ties,
    gradation: f64,
    max_new: usize,
) -> Result<(), MeshError> {
    let mut added = 0usize;
    for _ in 0..MAX_GRADINGS {
        refine_rounds(tri, ties, gradation, max_new, &mut added)?;
        if grade_spacing(tri, gradation) == 0 || added >= max_new {
            break;
        }
    }
    Ok(())
}

/// Rounds of [`refine`] on the spacings as they stand (each new point gets
/// min(linear, the corners' cones): the gradation within its triangle).
fn refine_rounds(
    tri: &mut Triangulation,
    ties: &mut Ties,
    gradation: f64,
    max_new: usize,
    added: &mut usize,
) -> Result<(), MeshError> {
    // The test of a triangle reads its corners alone (their positions and
    // spacings, which no round changes) and its sides' flags: a slot holding
    // the corners it held when last tested keeps that test's outcome.
    let mut tested: Vec<([u32; 3], Option<Refinement>)> = Vec::new();
    for _ in 0..MAX_ROUNDS {
        let mut candidates: Vec<(DVec2, f64, u32)> = Vec::new();
        let mut splits: Vec<(DVec2, f64, u32, u32)> = Vec::new();
        tested.resize(tri.triangle_slots(), ([NO_NEIGHBOR; 3], None));
        for t in tri.live_triangles() {
            if tri.domain(t) == 0 {
                continue;
            }
            let corners = tri.triangle(t).v;
            let entry = &mut tested[t as usize];
            if entry.0 != corners {
                *entry = (corners, refinement(tri, t, gradation));
            }
            match entry.1 {
                Some(Refinement::Centroid(m, cone)) => {
                    candidates.push((m, cone, walk_corner(tri, corners, m)));
                }
                Some(Refinement::Split(a, b)) => {
                    let (pa, pb) = (tri.point(a), tri.point(b));
                    let (ha, hb) = (tri.spacing(a), tri.spacing(b));
                    let h = (0.5 * (ha + hb)).min(ha.min(hb) + gradation * 0.5 * pa.distance(pb));
                    splits.push((0.5 * (pa + pb), h, a, b));
                }
                None => {}
            }
        }
        if (candidates.is_empty() && splits.is_empty()) || *added >= max_new {
            break;
        }
        let added_before = *added;
        // The sides first, in the order of their midpoints (each listed by
        // both its triangles at most, the same point and spacing).
        splits.sort_by(|p, q| p.0.x.total_cmp(&q.0.x).then(p.0.y.total_cmp(&q.0.y)));
        splits.dedup_by(|p, q| p.0 == q.0);
        splits.truncate(max_new - *added);
        for (m, h, a, b) in splits {
            let Some((t, i)) = tri.side_for_split(a, b, m) else {
                continue;
            };
            let v = tri.push_vertex(m, h, VertexKind::Interior);
            tri.split_side(v, t, i).map_err(|e| MeshError::Internal {
                stage: "spacing field",
                detail: format!(
                    "a background side split at ({}, {}) did not settle: {e:?}",
                    m.x, m.y
                ),
            })?;
            ties.note_insertion(tri);
            *added += 1;
        }
        insertion_order(tri, &mut candidates, |c| c.0);
        candidates.truncate(max_new.saturating_sub(*added));
        let mut last = None;
        for (m, h, corner) in candidates {
            let Some(v) = insert_background_point(tri, ties, m, h, (last, corner), "")? else {
                continue;
            };
            last = Some(v);
            *added += 1;
        }
        break_ties(tri, ties);
        if *added == added_before {
            // Nothing went in (every side refused its split, every point
            // fell on a node): the next round would find the same.
            break;
        }
    }
    Ok(())
}

/// What [`refine_rounds`] adds for a triangle that needs it.
#[derive(Debug, Clone, Copy)]
enum Refinement {
    /// Its centroid, with its spacing ([`refinement_point`]).
    Centroid(DVec2, f64),
    /// The midpoint of its constrained side (a, b), lower id first, with
    /// min(linear, the ends' cones) there: the centroid lies inside that
    /// side's diametral circle. A centroid so near the side would never
    /// shorten it: each round's triangle on the side is thinner than the
    /// last, its nodes pile up at the side, and the field along the side
    /// stays linear between its ends however much the limit bends it; the
    /// midpoint halves the side, as Ruppert's refinement splits an
    /// encroached segment.
    Split(u32, u32),
}

/// [`Refinement`] of live triangle `t`: its [`refinement_point`], or the
/// split of the longest constrained side whose diametral circle holds it
/// (ties to the first midpoint in the order of the coordinates).
fn refinement(tri: &Triangulation, t: u32, gradation: f64) -> Option<Refinement> {
    let corners = tri.triangle(t).v;
    let (m, cone) = refinement_point(tri, corners, gradation)?;
    let mut split: Option<(f64, DVec2, u32, u32)> = None;
    for i in 0..3 {
        if tri.edge_flags(t, i) & CONSTRAINED == 0 {
            continue;
        }
        let (a, b) = (corners[ccw(i)], corners[cw(i)]);
        let (pa, pb) = (tri.point(a), tri.point(b));
        if (m - pa).dot(m - pb) >= 0.0 {
            continue;
        }
        let (length, mid) = (pa.distance(pb), 0.5 * (pa + pb));
        let better = split.is_none_or(|(l, q, _, _)| {
            length
                .total_cmp(&l)
                .then(q.x.total_cmp(&mid.x))
                .then(q.y.total_cmp(&mid.y))
                .is_gt()
        });
        if better {
            split = Some((length, mid, a.min(b), a.max(b)));
        }
    }
    Some(match split {
        Some((_, _, a, b)) => Refinement::Split(a, b),
        None => Refinement::Centroid(m, cone),
    })
}

/// A point [`refine_rounds`] adds, with its spacing.
type RefinementPoint = (DVec2, f64);

/// A triangle's corners in the order of their coordinates (so that sums
/// over them have the same bits however the triangle is numbered), their
/// points and spacings, the smallest spacing and the longest side.
#[allow(clippy::type_complexity)]
fn sorted_triangle(
    tri: &Triangulation,
    mut v: [u32; 3],
) -> ([u32; 3], [DVec2; 3], [f64; 3], f64, f64) {
    v.sort_by(|&a, &b| {
        let (p, q) = (tri.point(a), tri.point(b));
        p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y))
    });
    let p = v.map(|u| tri.point(u));
    let h = v.map(|u| tri.spacing(u));
    let h_min = h[0].min(h[1]).min(h[2]);
    let longest = p[0]
        .distance(p[1])
        .max(p[1].distance(p[2]))
        .max(p[2].distance(p[0]));
    (v, p, h, h_min, longest)
}

/// The point [`refine_rounds`] adds in the triangle of corners `v`, with
/// its spacing: its centroid where it is larger than the graded spacing
/// allows and the corners' cones bend the field there, else `None`.
fn refinement_point(tri: &Triangulation, v: [u32; 3], gradation: f64) -> Option<RefinementPoint> {
    // Corners in the order of their coordinates: the centroid and the mean
    // have the same bits however the triangle is numbered.
    let (_, p, h, h_min, longest) = sorted_triangle(tri, v);
    let limit = (REFINE_SIZE_OVER_GRADED * h_min / gradation).max(REFINE_SIZE_OVER_SPACING * h_min);
    if longest <= limit {
        return None;
    }
    // Only where the limit bends the field: the corners' cones below the
    // linear interpolant at the centroid.
    let m = (p[0] + p[1] + p[2]) / 3.0;
    let linear = (h[0] + h[1] + h[2]) / 3.0;
    let cone = (0..3)
        .map(|k| h[k] + gradation * m.distance(p[k]))
        .fold(f64::INFINITY, f64::min);
    if cone >= BENDS * linear {
        return None;
    }
    Some((m, cone))
}

/// The compact, read-only form of a refined background, and the field's
/// node of every vertex of the table ([`NONE`]: a corner of no domain
/// triangle).
fn flatten(tri: &Triangulation) -> (SpacingField, Vec<u32>) {
    let mut local_of_vertex = vec![NONE; tri.vertex_count()];
    let mut local_of_triangle = vec![NONE; tri.triangle_slots()];
    let mut points = Vec::new();
    let mut values = Vec::new();
    let mut kept = Vec::new();
    for t in tri.live_triangles() {
        if tri.domain(t) == 0 {
            continue;
        }
        local_of_triangle[t as usize] = kept.len() as u32;
        kept.push(t);
        for &v in &tri.triangle(t).v {
            if local_of_vertex[v as usize] == NONE {
                local_of_vertex[v as usize] = points.len() as u32;
                points.push(tri.point(v));
                values.push(tri.spacing(v));
            }
        }
    }
    let triangles: Vec<[u32; 3]> = kept
        .iter()
        .map(|&t| tri.triangle(t).v.map(|v| local_of_vertex[v as usize]))
        .collect();
    let neighbors: Vec<[u32; 3]> = kept
        .iter()
        .map(|&t| {
            tri.triangle(t).n.map(|n| {
                if n == NO_NEIGHBOR {
                    NONE
                } else {
                    local_of_triangle[n as usize]
                }
            })
        })
        .collect();
    let domain: Vec<i32> = kept.iter().map(|&t| tri.domain(t)).collect();
    let constant = match values.first() {
        Some(&first) if values.iter().all(|v| v.to_bits() == first.to_bits()) => Some(first),
        _ => None,
    };
    let mut field = SpacingField {
        constant,
        points,
        values,
        triangles,
        neighbors,
        domain,
        walks: false,
        grid: StartGrid::default(),
        frame: None,
        exact: Vec::new(),
    };
    field.grid = start_grid(&field);
    (field, local_of_vertex)
}

/// `neighbors[t][i]` of counter-clockwise triangles: the triangle across
/// the side opposite corner i, [`NONE`] on the mesh's boundary (and where
/// more than two triangles share a side, for the later ones).
pub(super) fn neighbors_of(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    // Every side once per triangle, keyed by its ends (lower first).
    let mut sides: Vec<(u64, u32)> = Vec::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            sides.push((key, (t as u32) * 3 + i as u32));
        }
    }
    sides.sort_unstable();
    let mut neighbors = vec![[NONE; 3]; triangles.len()];
    for pair in sides.windows(2) {
        let ((k0, s0), (k1, s1)) = (pair[0], pair[1]);
        if k0 == k1 {
            let (t0, i0) = ((s0 / 3) as usize, (s0 % 3) as usize);
            let (t1, i1) = ((s1 / 3) as usize, (s1 % 3) as usize);
            if neighbors[t0][i0] == NONE && neighbors[t1][i1] == NONE {
                neighbors[t0][i0] = t1 as u32;
                neighbors[t1][i1] = t0 as u32;
            }
        }
    }
    neighbors
}

/// Most cells of the grid.
const MAX_GRID_CELLS: usize = 1 << 20;

/// The grid of `field`'s triangles: about one cell per two triangles, each
/// triangle listed in every cell its bounding box meets.
pub(super) fn start_grid(field: &SpacingField) -> StartGrid {
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    for &p in &field.points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let boxes: Vec<[DVec2; 2]> = field
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| field.points[v as usize]);
            [a.min(b).min(c), a.max(b).max(c)]
        })
        .collect();
    let magnitudes: Vec<f64> = boxes
        .iter()
        .map(|[lo, hi]| lo.abs().max(hi.abs()).max_element())
        .collect();
    let largest_magnitude = magnitudes.iter().copied().fold(0.0, f64::max);
    let mut boundary_sides = vec![0u8; field.points.len()];
    for (t, corners) in field.triangles.iter().enumerate() {
        for i in 0..3 {
            if field.neighbors[t][i] == NONE {
                for v in [corners[(i + 1) % 3], corners[(i + 2) % 3]] {
                    let count = &mut boundary_sides[v as usize];
                    *count = count.saturating_add(1);
                }
            }
        }
    }
    let pinched: Vec<bool> = boundary_sides.iter().map(|&c| c > 2).collect();
    if field.triangles.is_empty() || !(lo.is_finite() && hi.is_finite()) {
        return StartGrid {
            lo: DVec2::ZERO,
            cell: 1.0,
            nx: 1,
            ny: 1,
            start: vec![0, 0],
            items: Vec::new(),
            boxes,
            magnitudes,
            largest_magnitude,
            pinched,
        };
    }
    let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
    let cells = (field.triangles.len() / 2).clamp(1, MAX_GRID_CELLS) as f64;
    let cell = (size.x * size.y / cells)
        .sqrt()
        .max(size.max_element() / 1024.0);
    let nx = ((size.x / cell).ceil() as usize).clamp(1, 1024);
    let ny = ((size.y / cell).ceil() as usize).clamp(1, 1024);
    let mut grid = StartGrid {
        lo,
        cell,
        nx,
        ny,
        start: vec![0; nx * ny + 1],
        items: Vec::new(),
        boxes,
        magnitudes,
        largest_magnitude,
        pinched,
    };
    // The cells a triangle meets, row by row: its x extent within each
    // row's band (vertices inside the band, edges crossing its lines), so
    // that a long thin triangle is listed along itself, not over its box.
    let rows_of = |grid: &StartGrid, t: &[u32; 3], visit: &mut dyn FnMut(usize)| {
        let p = t.map(|v| field.points[v as usize]);
        let (_, j0) = grid.cell_coords(p[0].min(p[1]).min(p[2]));
        let (_, j1) = grid.cell_coords(p[0].max(p[1]).max(p[2]));
        for j in j0..=j1 {
            let y0 = grid.lo.y + j as f64 * grid.cell;
            let y1 = y0 + grid.cell;
            let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut take = |x: f64| {
                x_lo = x_lo.min(x);
                x_hi = x_hi.max(x);
            };
            for k in 0..3 {
                let (a, b) = (p[k], p[(k + 1) % 3]);
                if a.y >= y0 && a.y <= y1 {
                    take(a.x);
                }
                for y in [y0, y1] {
                    if (a.y - y) * (b.y - y) < 0.0 {
                        take(a.x + (b.x - a.x) * ((y - a.y) / (b.y - a.y)));
                    }
                }
            }
            if j == j0 || j == j1 {
                // The rows at the ends also take the vertices clamped into them.
                for q in p {
                    let (_, jq) = grid.cell_coords(q);
                    if jq == j {
                        take(q.x);
                    }
                }
            }
            if x_lo > x_hi {
                continue;
            }
            let (i0, _) = grid.cell_coords(DVec2::new(x_lo, y0));
            let (i1, _) = grid.cell_coords(DVec2::new(x_hi, y0));
            for i in i0.saturating_sub(1)..=(i1 + 1).min(grid.nx - 1) {
                visit(j * grid.nx + i);
            }
        }
    };
    let mut counts = vec![0u32; nx * ny + 1];
    for t in &field.triangles {
        rows_of(&grid, t, &mut |c| counts[c + 1] += 1);
    }
    for c in 0..nx * ny {
        counts[c + 1] += counts[c];
    }
    let mut fill: Vec<u32> = counts[..nx * ny].to_vec();
    let mut items = vec![0u32; counts[nx * ny] as usize];
    for (k, t) in field.triangles.iter().enumerate() {
        rows_of(&grid, t, &mut |c| {
            items[fill[c] as usize] = k as u32;
            fill[c] += 1;
        });
    }
    grid.start = counts;
    grid.items = items;
    grid
}

/// The corner of `v` nearest to `m` (the first in the order of the
/// coordinates among equals), where [`insert_background_point`]'s walk
/// starts: a choice of the geometry alone, not of the triangle's numbering.
fn walk_corner(tri: &Triangulation, v: [u32; 3], m: DVec2) -> u32 {
    let key = |u: u32| {
        let p = tri.point(u);
        (p.distance_squared(m), p.x, p.y)
    };
    v.into_iter()
        .min_by(|&a, &b| {
            let (a, b) = (key(a), key(b));
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.total_cmp(&b.2))
        })
        .unwrap_or(v[0])
}

/// Inserts the background point `m` with spacing `h`, found by a walk
/// along a segment (`Triangulation::locate_along`) from `near`, the
/// round's last point (the round's order keeps consecutive points close),
/// or, where that segment leaves the background (which is not convex:
/// holes, concave boundaries), from `corner`, the corner nearest to `m` of
/// the triangle it was chosen in ([`walk_corner`]). That second segment
/// lies in the triangle's region, which the round's earlier points only
/// divide, so the point is never lost. (From the corner alone, the walk
/// crossed the thin triangles that a fan's other points had made: 48 s of
/// a random star's field, 5.4 s from the last point.) `None` when `m` is
/// not finite, on a vertex, or outside every domain (a sliver's centroid
/// that rounding put beyond its long side). `what` completes the error's
/// message.
fn insert_background_point(
    tri: &mut Triangulation,
    ties: &mut Ties,
    m: DVec2,
    h: f64,
    (near, corner): (Option<u32>, u32),
    what: &str,
) -> Result<Option<u32>, MeshError> {
    if !m.is_finite() {
        return Ok(None);
    }
    let mut location = Location::Outside;
    if let Some(near) = near {
        location = tri.locate_along(near, m);
    }
    if location == Location::Outside {
        location = tri.locate_along(corner, m);
    }
    let found = match location {
        Location::Inside(u) | Location::OnEdge(u, _) => u,
        Location::OnVertex(_) | Location::Outside => return Ok(None),
    };
    if tri.domain(found) == 0 {
        return Ok(None);
    }
    let v = tri.push_vertex(m, h, VertexKind::Interior);
    tri.insert_vertex_in(v, found)
        .map_err(|_| MeshError::Internal {
            stage: "spacing field",
            detail: format!(
                "a background point at ({}, {}){what} could not be inserted",
                m.x, m.y
            ),
        })?;
    ties.note_insertion(tri);
    Ok(Some(v))
}
