//! The spacing field h(x): one definition, built once per run from the
//! boundary stage's table and queried by every later stage (boundary
//! re-discretisation, every interior method, the clean-up and the
//! guarantee refinement, the output), written by none of them.
//!
//! Its definition (ARCHITECTURE.md, "The spacing field"):
//!
//! 1. the boundary nodes carry the spacing eq. (6) gives along each edge
//!    (linear in the data points' spacings, equidistributed), the wells
//!    their own;
//! 2. a node's spacing is limited by the local feature size: the distance
//!    to the nearest boundary feature (a data point, or an edge) that is not
//!    incident to the node's own (`build::feature_size`);
//! 3. inside, h is the linear interpolation of the node spacings over the
//!    constrained Delaunay triangulation of the boundary nodes and the wells
//!    (the table after boundary recovery, frozen as the *background*);
//! 4. then limited by the gradation g: the node spacings are lowered to
//!    `min_j (h_j + g d(i, j))` along the background's edges, and the
//!    background is refined (centroids of the triangles larger than
//!    h / g) until that limit is carried by its nodes, so the linear
//!    interpolant grows by about g per unit length away from a fine
//!    feature and never jumps.
//!
//! The background depends on the geometry alone, not on any insertion
//! order: the same point gets the same spacing whatever the interior
//! method, the thread count or the domains a run meshes. Where every node
//! has the same spacing the field is that constant, exactly.
//!
//! Queries test the triangle of the last query ([`FieldCursor`]), then the
//! triangles a uniform grid lists for the point's cell; a point outside
//! the background (a curve bulging past its chord) gets the value at the
//! nearest point of the nearest triangle.

mod build;

pub use build::{build_field, CallerInput, CallerSpacing, Feature, FieldAtTable, NodesAlong};

use glam::DVec2;

use crate::predicates::{orient2d, power_of_two, LocalFrame, Orientation, GRID_BITS};

/// No triangle (a link on the background's boundary).
const NONE: u32 = u32::MAX;

/// A point this near the background, local units (16 rounding units of
/// the frame's largest coordinates, 0.5), lies on its boundary but for
/// rounding: see [`SpacingField::nearest_by_rounding`].
const HUG: f64 = 1.0 / (1u64 << 50) as f64;

/// Most triangles [`SpacingField::nearest_by_rounding`] looks at.
const MAX_NEAR_TRIANGLES: usize = 64;

/// Most steps of a walk from a hint (then the grid cell is searched).
const MAX_WALK_STEPS: usize = 256;

/// Most steps of the walk a query of the run's own field takes from its
/// hint, or from its cell, before it searches the cell.
const SHORT_WALK_STEPS: usize = 48;

/// The spacing field of one run, in the local frame (see
/// [`crate::predicates::LocalFrame`]), with the change to the user's frame
/// for queries in user coordinates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpacingField {
    /// The value everywhere, when every background node has the same one.
    constant: Option<f64>,
    /// Background node positions (local frame).
    points: Vec<DVec2>,
    /// Background node spacings (local units), after every limit.
    values: Vec<f64>,
    /// Background triangles, counter-clockwise.
    triangles: Vec<[u32; 3]>,
    /// `neighbors[t][i]`: the triangle across the side opposite corner i.
    neighbors: Vec<[u32; 3]>,
    /// Domain id of every background triangle.
    domain: Vec<i32>,
    /// Start triangles of the walks, one per grid cell.
    grid: StartGrid,
    /// True when a query walks from its hint across `neighbors` before it
    /// searches the grid cell (a caller's mesh, whose density the grid
    /// does not follow).
    walks: bool,
    /// The frame the field is made in (queries in user coordinates go
    /// through it).
    frame: Option<LocalFrame>,
    /// (local spacing bits, user spacing) of the input spacings, sorted: a
    /// value equal to an input's local spacing is that input's spacing in
    /// user units, exactly (the frame keeps 40 bits of a spacing).
    exact: Vec<(u64, f64)>,
}

/// A uniform grid over the background's box listing, per cell, the
/// triangles whose bounding box meets it (compressed rows:
/// `start[c]..start[c + 1]` into `items`): where a walk from a hint is
/// blocked by a hole or a concave boundary, the cell's list is searched.
#[derive(Debug, Clone, PartialEq, Default)]
struct StartGrid {
    lo: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
    /// The box (lowest and highest corner) of every triangle, by id.
    boxes: Vec<[DVec2; 2]>,
    /// The largest absolute coordinate of every triangle's box, by id.
    magnitudes: Vec<f64>,
    /// The largest of `magnitudes`.
    largest_magnitude: f64,
    /// Per background node: true where more than two sides of the
    /// background's boundary meet (its triangles are two fans or more, not
    /// linked across a side).
    pinched: Vec<bool>,
}

impl StartGrid {
    fn cell_coords(&self, p: DVec2) -> (usize, usize) {
        let fx = ((p.x - self.lo.x) / self.cell).floor();
        let fy = ((p.y - self.lo.y) / self.cell).floor();
        let i = if fx.is_finite() {
            fx.clamp(0.0, (self.nx - 1) as f64) as usize
        } else {
            0
        };
        let j = if fy.is_finite() {
            fy.clamp(0.0, (self.ny - 1) as f64) as usize
        } else {
            0
        };
        (i, j)
    }

    fn items(&self, i: usize, j: usize) -> &[u32] {
        let c = j * self.nx + i;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// The box of triangle `t`.
    #[inline]
    fn box_of(&self, t: u32) -> [DVec2; 2] {
        self.boxes[t as usize]
    }
}

/// Where a point was found.
enum Walk {
    /// `p` is in (or on the boundary of) this triangle.
    Inside(u32),
    /// `p` is outside the background; this is the last triangle reached.
    Outside(u32),
}

impl SpacingField {
    /// The value everywhere, local units, when the field is constant.
    pub fn constant_value(&self) -> Option<f64> {
        self.constant
    }

    /// The spacing at `p` (local frame and units), starting the walk at
    /// `hint` and leaving there the triangle found.
    pub fn at(&self, p: DVec2, hint: &mut u32) -> f64 {
        if let Some(c) = self.constant {
            return c;
        }
        if self.triangles.is_empty() || !p.is_finite() {
            return self.values.iter().copied().fold(f64::INFINITY, f64::min);
        }
        let (t, inside) = match self.locate(p, *hint) {
            Walk::Inside(t) => (t, true),
            Walk::Outside(t) => (t, false),
        };
        *hint = t;
        self.interpolate(t, p, inside)
    }

    /// The spacing at `(x, y)` in the user's coordinates, in user units:
    /// the value a node there is given (the VTU's `spacing` array).
    pub fn at_user(&self, x: f64, y: f64) -> f64 {
        let Some(frame) = self.frame else {
            return f64::NAN;
        };
        let mut hint = NONE;
        self.to_user_spacing(self.at(frame.to_local(x, y), &mut hint))
    }

    /// A local spacing of this field in user units: an input spacing's
    /// exact user value where it is one, else scaled by the frame.
    pub fn to_user_spacing(&self, local: f64) -> f64 {
        let bits = local.to_bits();
        match self.exact.binary_search_by_key(&bits, |&(b, _)| b) {
            Ok(k) => self.exact[k].1,
            Err(_) => self.frame.map_or(local, |f| f.length_to_user(local)),
        }
    }

    /// How far a node may move in the change to the user's frame, local
    /// units ([`LocalFrame::resolution`]; a cell of the local grid while no
    /// frame is set).
    pub fn resolution(&self) -> f64 {
        self.frame
            .map_or(power_of_two(-GRID_BITS), |f| f.resolution())
    }

    /// Sets the frame and the input spacings (user units) whose exact
    /// values the user-unit queries give back.
    pub fn set_frame(&mut self, frame: LocalFrame, input_spacings: impl Iterator<Item = f64>) {
        let mut exact: Vec<(u64, f64)> = input_spacings
            .filter(|s| s.is_finite() && *s > 0.0)
            .map(|s| (frame.length_to_local(s).to_bits(), s))
            .collect();
        // Two user values with one local value: the smaller, deterministically.
        exact.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        exact.dedup_by_key(|e| e.0);
        self.frame = Some(frame);
        self.exact = exact;
    }

    /// Smallest and largest node spacing of the background triangles of
    /// `domain` (local units); `None` when it has none.
    pub fn range_in_domain(&self, domain: i32) -> Option<(f64, f64)> {
        if let Some(c) = self.constant {
            return Some((c, c));
        }
        let mut range: Option<(f64, f64)> = None;
        for (t, tri) in self.triangles.iter().enumerate() {
            if self.domain[t] != domain {
                continue;
            }
            for &v in tri {
                let h = self.values[v as usize];
                range = Some(match range {
                    None => (h, h),
                    Some((lo, hi)) => (lo.min(h), hi.max(h)),
                });
            }
        }
        range
    }

    /// The number of triangles an ideal mesh of the field has in the
    /// domains `domains` (all when empty): the integral of
    /// 4 / (sqrt(3) h^2) over the background triangles, h linear in each
    /// (the same number in any frame). The background covers the domains
    /// as the boundary stage found them, curves by their chords.
    pub fn ideal_triangles(&self, domains: &[i32]) -> f64 {
        let mut total = 0.0;
        for (t, tri) in self.triangles.iter().enumerate() {
            if !domains.is_empty() && !domains.contains(&self.domain[t]) {
                continue;
            }
            let [a, b, c] = tri.map(|v| self.points[v as usize]);
            let area = 0.5 * (b - a).perp_dot(c - a);
            total += inverse_square_integral(area, tri.map(|v| self.values[v as usize]));
        }
        total * 4.0 / 3f64.sqrt()
    }

    /// A field given on a mesh (the caller's background mesh, in the local
    /// frame and units): `values[k]` at `points[k]`, linear inside every
    /// counter-clockwise triangle of `triangles`, queried by
    /// [`SpacingField::value_inside`] with the same grid and walk as the
    /// run's own field.
    pub fn from_mesh(points: Vec<DVec2>, values: Vec<f64>, triangles: Vec<[u32; 3]>) -> Self {
        let neighbors = build::neighbors_of(&triangles);
        let mut field = SpacingField {
            constant: None,
            domain: vec![1; triangles.len()],
            points,
            values,
            triangles,
            neighbors,
            walks: true,
            grid: StartGrid::default(),
            frame: None,
            exact: Vec::new(),
        };
        field.grid = build::start_grid(&field);
        field
    }

    /// The value at `p` (local frame) when `p` lies in a triangle of the
    /// field or within `slack` of one (a boundary point a rounding error
    /// outside), else `None`; the walk starts at `hint` and leaves there
    /// the triangle found.
    pub fn value_inside(&self, p: DVec2, hint: &mut u32, slack: f64) -> Option<f64> {
        if self.triangles.is_empty() || !p.is_finite() {
            return None;
        }
        let lo = self.grid.lo;
        let hi = lo + DVec2::new(self.grid.nx as f64, self.grid.ny as f64) * self.grid.cell;
        if p.x < lo.x - slack || p.y < lo.y - slack || p.x > hi.x + slack || p.y > hi.y + slack {
            return None;
        }
        let (t, inside) = match self.locate(p, *hint) {
            Walk::Inside(t) => (t, true),
            Walk::Outside(t) if self.distance_to(t, p) <= slack => (t, false),
            Walk::Outside(_) => return None,
        };
        *hint = t;
        Some(self.interpolate(t, p, inside))
    }

    /// The background's node positions (local frame).
    pub fn node_positions(&self) -> &[DVec2] {
        &self.points
    }

    /// Number of background nodes.
    pub fn background_nodes(&self) -> usize {
        self.points.len()
    }

    /// Number of background triangles.
    pub fn background_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Linear interpolation in triangle `t`, the corners taken in the
    /// order of their coordinates so that the arithmetic does not depend on
    /// how the triangle is numbered. A point outside `t` (a boundary point a
    /// rounding error outside, a curve bulging past its chord) or in a
    /// triangle too flat for its barycentric weights takes the value at the
    /// nearest point of `t`'s sides, linear along that side. `inside`:
    /// `p` is known to lie in the closed triangle `t` ([`Walk::Inside`]),
    /// so the test need not be made again.
    fn interpolate(&self, t: u32, p: DVec2, inside: bool) -> f64 {
        let mut corners = self.triangles[t as usize];
        // Sorted by (x, y), stably: a bubble sort of three, which swaps only
        // a pair out of order, is the order `sort_by` gives, with no call.
        let after = |u: u32, v: u32| {
            let (a, b) = (self.points[u as usize], self.points[v as usize]);
            a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)) == std::cmp::Ordering::Greater
        };
        for k in [0, 1, 0] {
            if after(corners[k], corners[k + 1]) {
                corners.swap(k, k + 1);
            }
        }
        let q = corners.map(|v| self.points[v as usize]);
        let h = corners.map(|v| self.values[v as usize]);
        if h[0].to_bits() == h[1].to_bits() && h[1].to_bits() == h[2].to_bits() {
            return h[0]; // constant over the triangle: exactly that value
        }
        if let Some(k) = q.iter().position(|&c| c == p) {
            return h[k]; // at a node: its value exactly
        }
        let [a, b, c] = q;
        let total = (b - a).perp_dot(c - a);
        let longest = a
            .distance_squared(b)
            .max(b.distance_squared(c))
            .max(c.distance_squared(a));
        if total.abs() > 1e-9 * longest && (inside || self.contains(t, p)) {
            let w = [
                (b - p).perp_dot(c - p) / total,
                (c - p).perp_dot(a - p) / total,
                (a - p).perp_dot(b - p) / total,
            ];
            // A point on a side takes the value along that side alone, the
            // same from both of its triangles (each one's weights round
            // differently).
            for (k, (i, j)) in [(1, 2), (0, 2), (0, 1)].into_iter().enumerate() {
                if w[k].abs() <= ON_SIDE_WEIGHT && orient2d(q[i], q[j], p) == Orientation::Collinear
                {
                    return along_side(q[i], h[i], q[j], h[j], p).1;
                }
            }
            let value = w[0] * h[0] + w[1] * h[1] + w[2] * h[2];
            let lo = h[0].min(h[1]).min(h[2]);
            let hi = h[0].max(h[1]).max(h[2]);
            return value.clamp(lo, hi);
        }
        // The nearest point of the sides (ties to the first side).
        let mut best = (f64::INFINITY, h[0]);
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            let (d, value) = along_side(q[i], h[i], q[j], h[j], p);
            if d < best.0 {
                best = (d, value);
            }
        }
        best.1
    }

    /// The triangle holding `p`: the hint when it holds it, else the one of
    /// the grid cell of `p` that does; a point in no triangle gets the
    /// nearest one of the nearest cells that list any.
    fn locate(&self, p: DVec2, hint: u32) -> Walk {
        if (hint as usize) < self.triangles.len() && self.contains(hint, p) {
            return Walk::Inside(hint);
        }
        if self.walks && (hint as usize) < self.triangles.len() {
            if let Some(t) = self.walk(p, hint) {
                return Walk::Inside(t);
            }
        }
        let (ci, cj) = self.grid.cell_coords(p);
        let items = self.grid.items(ci, cj);
        // Where the short walk left the background, if it did.
        let mut exit = None;
        if !self.walks {
            // A short walk from the hint (queries come in runs near each
            // other), or, without one or when it runs out of steps, from
            // the first triangle the cell lists, to a triangle holding p:
            // p is then in that one alone, or on a side and in the one
            // across too (not on a corner, where more meet); the first of
            // those the cell lists is the one the search below would find.
            let mut holders = None;
            if (hint as usize) < self.triangles.len() {
                (holders, exit) = self.short_walk(p, hint);
            }
            if holders.is_none() && exit.is_none() {
                if let Some(&first) = items.first() {
                    (holders, exit) = self.short_walk(p, first);
                }
            }
            // A cell lists its triangles by increasing id (the grid is
            // filled triangle by triangle), so the first listed is the
            // lower id listed, found by halving.
            if let Some([a, b]) = holders {
                for t in [a.min(b), a.max(b)] {
                    if t != NONE && items.binary_search(&t).is_ok() {
                        return Walk::Inside(t);
                    }
                }
            }
            // A point of the background's boundary that rounding put just
            // outside it (a point along a boundary edge, as the boundary
            // stage queries): the triangle the walk left by, without the
            // search of the cell.
            if let Some(t) = exit.and_then(|t| self.nearest_by_rounding(p, t)) {
                return Walk::Outside(t);
            }
        }
        for &t in items {
            // A triangle holds p only when its box does (compared exactly).
            let [lo, hi] = self.grid.box_of(t);
            if p.x < lo.x || p.x > hi.x || p.y < lo.y || p.y > hi.y {
                continue;
            }
            if self.contains(t, p) {
                return Walk::Inside(t);
            }
        }
        self.nearest_in_cells(p, (ci, cj), exit)
    }

    /// The nearest triangle to `p`, outside every triangle of its cell
    /// `(ci, cj)` (ties by the corners), from the nearest ring of cells
    /// that lists any; `exit`, the triangle a walk left the background
    /// by, starts the search of the cell when the cell lists it.
    fn nearest_in_cells(&self, p: DVec2, (ci, cj): (usize, usize), exit: Option<u32>) -> Walk {
        let items = self.grid.items(ci, cj);
        // Outside the background: the nearest triangle of the nearest ring
        // of cells that lists one.
        let rings = self.grid.nx.max(self.grid.ny);
        let p_magnitude = p.abs().max_element();
        let largest = p_magnitude.max(self.grid.largest_magnitude);
        // `distance_to` of a triangle known not to hold p.
        let sides = |t: u32| self.distance_to_sides(t, p);
        for r in 0..=rings {
            // The nearest (ties by the corners) is the same whatever the
            // order: ring 0 starts from the triangle the walk left by,
            // when the cell lists it, so that the boxes prune from the
            // start.
            let mut best: Option<(f64, u32)> = match exit {
                Some(t) if r == 0 && items.binary_search(&t).is_ok() => Some((sides(t), t)),
                _ => None,
            };
            let (lo_i, hi_i) = (ci.saturating_sub(r), (ci + r).min(self.grid.nx - 1));
            let (lo_j, hi_j) = (cj.saturating_sub(r), (cj + r).min(self.grid.ny - 1));
            for j in lo_j..=hi_j {
                for i in lo_i..=hi_i {
                    if i.abs_diff(ci) != r && j.abs_diff(cj) != r {
                        continue; // inside the ring: searched already
                    }
                    for &t in self.grid.items(i, j) {
                        // A triangle whose box is farther than the best
                        // distance by more than any rounding of the two
                        // cannot win: it is passed over.
                        let [lo, hi] = self.grid.box_of(t);
                        if let Some((bd, _)) = best {
                            let gap = (lo - p).max(p - hi).max(DVec2::ZERO);
                            // First without the root and with the largest
                            // rounding of any box: a box that fails this
                            // fails the exact test below.
                            let loose = bd + 64.0 * f64::EPSILON * (largest + bd);
                            if gap.x > loose || gap.y > loose {
                                continue;
                            }
                            let gap = gap.length();
                            let size = p_magnitude.max(self.grid.magnitudes[t as usize]);
                            if gap > bd + 64.0 * f64::EPSILON * (size + bd) {
                                continue;
                            }
                        }
                        // Ring 0 is the cell searched above: no triangle of
                        // it holds p.
                        let d = if r == 0 {
                            sides(t)
                        } else {
                            self.distance_to(t, p)
                        };
                        let nearer = best.is_none_or(|(bd, bt)| {
                            d < bd || (d == bd && self.sorted_corners(t) < self.sorted_corners(bt))
                        });
                        if nearer {
                            best = Some((d, t));
                        }
                    }
                }
            }
            if let Some((_, t)) = best {
                return Walk::Outside(t);
            }
        }
        Walk::Outside(0)
    }

    /// A walk of at most [`SHORT_WALK_STEPS`] from `start` towards `p`:
    /// the triangles holding `p` when it reaches one (that one, and the one
    /// across the side `p` lies on, if it does; not on a corner), or the
    /// triangle it left the background from; neither when it runs out of
    /// steps or reaches a corner.
    fn short_walk(&self, p: DVec2, start: u32) -> (Option<[u32; 2]>, Option<u32>) {
        let mut t = start;
        'walk: for _ in 0..SHORT_WALK_STEPS {
            let v = self.triangles[t as usize].map(|v| self.points[v as usize]);
            let mut on_side = None;
            for i in 0..3 {
                match orient2d(v[(i + 1) % 3], v[(i + 2) % 3], p) {
                    Orientation::Clockwise => match self.neighbors[t as usize][i] {
                        NONE => return (None, Some(t)),
                        n => {
                            t = n;
                            continue 'walk;
                        }
                    },
                    Orientation::Collinear if on_side.is_some() => break 'walk,
                    Orientation::Collinear => on_side = Some(i),
                    Orientation::CounterClockwise => {}
                }
            }
            return match on_side {
                Some(i) => (Some([t, self.neighbors[t as usize][i]]), None),
                None => (Some([t, NONE]), None),
            };
        }
        (None, None)
    }

    /// The triangle holding `p`, walking from `start` across the side that
    /// has `p` on its outer side (at most [`MAX_WALK_STEPS`] steps); `None`
    /// when the walk leaves the mesh or runs out of steps.
    fn walk(&self, p: DVec2, start: u32) -> Option<u32> {
        let mut t = start;
        for _ in 0..MAX_WALK_STEPS {
            let v = self.triangles[t as usize].map(|v| self.points[v as usize]);
            let mut next = None;
            for i in 0..3 {
                let (a, b) = (v[(i + 1) % 3], v[(i + 2) % 3]);
                if orient2d(a, b, p) == Orientation::Clockwise {
                    next = Some(self.neighbors[t as usize][i]);
                    break;
                }
            }
            match next {
                None => return Some(t),
                Some(NONE) => return None,
                Some(n) => t = n,
            }
        }
        None
    }

    /// The triangle the search of the cell below finds for `p` (the
    /// nearest, ties by the corners), found among the triangles around
    /// `exit`, the one a walk left the background by, when `p` lies within
    /// [`HUG`] of it: a point of the background's boundary that rounding
    /// put just outside it (a point along a boundary edge, or a boundary
    /// node of an earlier placement, as the boundary stage queries). The
    /// triangles that near `p` are those of a side or of the fan of a node
    /// within that distance, linked across their sides; `None` (the search
    /// decides) when they are more than [`MAX_NEAR_TRIANGLES`], or one has
    /// a corner where the background is pinched (two fans meet at one
    /// node, not linked). Another part of the background within [`HUG`]
    /// would be a feature far below the local grid's cell, 2^-48, under
    /// which validation refuses a geometry.
    fn nearest_by_rounding(&self, p: DVec2, exit: u32) -> Option<u32> {
        let first = self.distance_to_sides(exit, p);
        if first.is_nan() || first > HUG {
            return None;
        }
        let largest = p.abs().max_element().max(self.grid.largest_magnitude);
        let reach = first + 64.0 * f64::EPSILON * (largest + first);
        let pinched = |t: u32| {
            self.triangles[t as usize]
                .iter()
                .any(|&v| self.grid.pinched.get(v as usize).copied().unwrap_or(true))
        };
        if pinched(exit) {
            return None;
        }
        let mut near = [NONE; MAX_NEAR_TRIANGLES];
        near[0] = exit;
        let (mut count, mut next) = (1usize, 0usize);
        let mut best = (first, exit);
        while next < count {
            let t = near[next];
            next += 1;
            for n in self.neighbors[t as usize] {
                if n == NONE || near[..count].contains(&n) {
                    continue;
                }
                let d = self.distance_to(n, p);
                if d.is_nan() || d > reach {
                    continue;
                }
                if d == 0.0 || count == MAX_NEAR_TRIANGLES || pinched(n) {
                    return None;
                }
                near[count] = n;
                count += 1;
                let (bd, bt) = best;
                if d < bd || (d == bd && self.sorted_corners(n) < self.sorted_corners(bt)) {
                    best = (d, n);
                }
            }
        }
        Some(best.1)
    }

    /// True when `p` lies in the closed triangle `t`.
    fn contains(&self, t: u32, p: DVec2) -> bool {
        let [a, b, c] = self.triangles[t as usize].map(|v| self.points[v as usize]);
        orient2d(a, b, p) != Orientation::Clockwise
            && orient2d(b, c, p) != Orientation::Clockwise
            && orient2d(c, a, p) != Orientation::Clockwise
    }

    /// Distance from `p` to the closed triangle `t` (0 inside), its sides
    /// taken from their ends in the order of the coordinates (the same
    /// bits however the triangle is numbered: where `p` lies outside the
    /// background, the nearest triangle must not depend on the numbering).
    fn distance_to(&self, t: u32, p: DVec2) -> f64 {
        if self.contains(t, p) {
            return 0.0;
        }
        self.distance_to_sides(t, p)
    }

    /// Distance from `p` to the sides of triangle `t`, each taken from its
    /// end that comes first in the order of the coordinates.
    fn distance_to_sides(&self, t: u32, p: DVec2) -> f64 {
        let [a, b, c] = self
            .sorted_corners(t)
            .map(|(x, y)| DVec2::new(f64::from_bits(x), f64::from_bits(y)));
        segment_distance(p, a, b)
            .min(segment_distance(p, b, c))
            .min(segment_distance(p, a, c))
    }

    /// The corners of triangle `t` in the order of their coordinates, as
    /// bits (a key that orders triangles whatever their numbering).
    fn sorted_corners(&self, t: u32) -> [(u64, u64); 3] {
        let mut corners = self.triangles[t as usize].map(|v| self.points[v as usize]);
        corners.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        corners.map(|p| (p.x.to_bits(), p.y.to_bits()))
    }
}

/// A query point's walk state: the triangle the last query ended in. One
/// per thread and domain; queries near each other then walk a few steps.
#[derive(Debug, Clone, Copy)]
pub struct FieldCursor<'a> {
    field: &'a SpacingField,
    hint: u32,
}

impl<'a> FieldCursor<'a> {
    /// A cursor with no hint yet.
    pub fn new(field: &'a SpacingField) -> Self {
        Self { field, hint: NONE }
    }

    /// The spacing at `p` (local frame and units).
    pub fn at(&mut self, p: DVec2) -> f64 {
        self.field.at(p, &mut self.hint)
    }

    /// Where the last query ended (a start for a later query near it).
    pub fn hint(&self) -> u32 {
        self.hint
    }

    /// The next query starts where the query that gave `hint` (from
    /// [`FieldCursor::hint`] of a cursor on the same field) ended.
    pub fn set_hint(&mut self, hint: u32) {
        self.hint = hint;
    }

    /// The field this cursor reads.
    pub fn field(&self) -> &'a SpacingField {
        self.field
    }
}

/// A barycentric weight at most this (in absolute value) may be a point
/// exactly on the opposite side, which the exact test then decides.
const ON_SIDE_WEIGHT: f64 = 1e-9;

/// The nearest point of the side from `u` (value `hu`) to `w` (value `hw`)
/// to `p`: its squared distance from `p`, and the value there, linear along
/// the side (exactly `hu` where both ends have it).
fn along_side(u: DVec2, hu: f64, w: DVec2, hw: f64, p: DVec2) -> (f64, f64) {
    let uw = w - u;
    let l2 = uw.length_squared();
    let s = if l2 > 0.0 {
        ((p - u).dot(uw) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = p.distance_squared(u + s * uw);
    let value = if hu.to_bits() == hw.to_bits() {
        hu
    } else {
        hu + s * (hw - hu)
    };
    (d, value)
}

/// Distance from `p` to the segment `ab`.
fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let s = if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + s * ab)
}

/// The integral of 1/h^2 over a triangle of area `area` on which h is
/// linear between the corner values `h`: by the Hermite-Genocchi formula it
/// is 2 `area` times the second divided difference of -ln at the corner
/// values (finite and only logarithmic when a corner value goes to 0, as
/// for a spacing graded to a point). Infinite when a spacing is not positive.
pub fn inverse_square_integral(area: f64, h: [f64; 3]) -> f64 {
    let mut h = h;
    if !h.iter().all(|&x| x > 0.0) {
        return f64::INFINITY;
    }
    h.sort_by(f64::total_cmp);
    let [a, b, c] = h;
    // First divided difference of -ln: -ln(y / x) / (y - x), computed with
    // ln_1p so that close values do not cancel.
    let first = |x: f64, y: f64| {
        let d = y - x;
        if d <= 0.0 {
            -1.0 / x
        } else {
            -(d / x).ln_1p() / d
        }
    };
    let second = if c - a <= 1e-6 * a {
        // Nearly constant: -ln'' = 1 / h^2, halved by the divided difference.
        0.5 / (a * c)
    } else {
        (first(b, c) - first(a, b)) / (c - a)
    };
    (2.0 * area.abs() * second).max(0.0)
}

#[cfg(test)]
mod tests;
