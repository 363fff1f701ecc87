//! Interpolating B-splines for curved boundary segments (II.B, eq. (2),
//! eq. (3), eq. (4)).
//!
//! The paper writes a curved boundary as `P(u) = sum_i B_i N_{i,k}(u)`
//! (eq. (2)), with the blending functions `N_{i,k}` given by the Cox-de Boor
//! recursion (eq. (3), eq. (4)) and "control points equal in number to the
//! data points". psmesh reads this as *interpolation*: the control points
//! `B_i` are solved for so that the curve passes through every data point,
//! one control point per data point (per distinct data point for a closed
//! curve). The paper's `k` is the *order* (degree + 1); this module speaks of
//! the *degree* throughout (3 = cubic).
//!
//! The curve is the one the geometry format defines for a curved segment:
//! chord-length parameters `t_0 = 0`, `t_i = t_{i-1} + |P_i - P_{i-1}|`
//! (not normalised), and
//!
//! - an open segment: not-a-knot end conditions, the degree lowered to
//!   `n - 1` for `n` points (a line through 2 points, a quadratic through 3);
//! - a closed curve: a periodic spline (`C^{k-1}` at the seam), the closing
//!   chord from the last point back to the first included in the parameters.
//!   The points are given once (the first is not repeated at the end). At
//!   least 3 points are needed, and the degree is never lowered: a periodic
//!   spline has one unknown per point whatever its degree, so 3 points give
//!   a smooth closed cubic, as in SciPy.
//!
//! A curve that was built passes through every data point to within
//! [`RESIDUAL_TOLERANCE`] of the data's extent (checked at construction);
//! otherwise the constructor reports [`SplineError::Singular`].
//!
//! The same curves in SciPy (`tests/data/bspline/make_reference.py` builds
//! the reference data this way):
//!
//! ```text
//! t = [0, cumsum(|P[i] - P[i-1]|)]
//! open:   make_interp_spline(t, P, k=min(3, len(P) - 1))
//! closed: make_interp_spline(t, P + [P[0]], k=3, bc_type="periodic")
//! ```
//!
//! Knots. Open, odd degree `k`: `[t_0]*(k+1) + t[(k+1)/2 .. n-(k+1)/2] +
//! [t_last]*(k+1)`; even degree: the same with the midpoints
//! `(t_i + t_{i+1}) / 2` in place of `t`. Closed: the parameters (for an even
//! degree the inner ones moved back by half a chord, as SciPy does) extended
//! periodically by `k` knots on each side.
//!
//! Cost. Building an open curve solves a banded system (partial pivoting,
//! `O(n k^2)`); a closed curve solves a cyclic banded system by a bordered
//! (Schur complement) elimination, `O(n k^2)` too, or directly by dense LU
//! when it has at most [`DENSE_LIMIT`] unknowns. The arc length of every knot
//! span is integrated once at construction (`O(n)` evaluations), so
//! [`BSpline::arc_length`] costs one span and
//! [`BSpline::parameter_at_arc_length`] a binary search plus a few
//! quadratures in one span. Every loop has a fixed bound.

use glam::DVec2;

/// Highest degree the constructors accept.
pub const MAX_DEGREE: usize = 7;

/// Closed curves with at most this many distinct points are solved by dense LU.
pub const DENSE_LIMIT: usize = 32;

/// Basis functions that are non-zero on one knot span (degree + 1).
const ORD: usize = MAX_DEGREE + 1;

/// Deepest subdivision of the adaptive arc-length quadrature.
const MAX_QUADRATURE_DEPTH: usize = 40;

/// Most sub-intervals one quadrature of one span may evaluate.
const MAX_QUADRATURE_INTERVALS: usize = 4096;

/// Relative accuracy asked of the arc-length quadrature.
const QUADRATURE_TOLERANCE: f64 = 1e-13;

/// Largest miss of a data point, relative to the data's extent, that a
/// built curve may have; a larger one is reported as [`SplineError::Singular`].
pub const RESIDUAL_TOLERANCE: f64 = 1e-9;

/// Most Newton/bisection steps of one arc-length inversion.
const MAX_INVERSION_STEPS: usize = 100;

/// A piece of a knot span on which one Gauss-Legendre rule measures arc
/// length: it runs from `start` to the next panel's start.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Panel {
    /// Parameter where the panel starts.
    start: f64,
    /// Arc length from the domain start to `start`.
    before: f64,
    /// The knot span the panel lies in.
    span: u32,
}

/// Why a B-spline could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SplineError {
    /// Too few data points for the kind of curve asked for.
    #[error("a B-spline through {got} point(s) is not possible: need at least {needed}")]
    TooFewPoints {
        /// Points needed (2 for an open curve, 3 for a closed one).
        needed: usize,
        /// Points given.
        got: usize,
    },
    /// Two consecutive data points coincide, so their chord (and the
    /// parameter step between them) is zero. For a closed curve this includes
    /// the closing chord from the last point back to the first: the first
    /// point must not be repeated at the end.
    #[error("points {first} and {second} coincide (zero chord between consecutive points)")]
    CoincidentPoints {
        /// Index of the first point of the zero chord.
        first: usize,
        /// Index of the second point (0 for the closing chord of a closed curve).
        second: usize,
    },
    /// A coordinate is NaN or infinite, or the chord-length parameters
    /// overflow.
    #[error("point {index} is not finite (or its chord-length parameter overflows)")]
    NonFinite {
        /// Index of the offending point.
        index: usize,
    },
    /// The degree asked for is 0 or above [`MAX_DEGREE`].
    #[error("degree {degree} is not supported (1 to {max})", max = MAX_DEGREE)]
    UnsupportedDegree {
        /// The degree asked for.
        degree: usize,
    },
    /// The interpolation system is singular, or so ill-conditioned (e.g. for
    /// extremely uneven chord lengths) that the solved curve would miss a
    /// data point by more than [`RESIDUAL_TOLERANCE`] times the data's extent.
    #[error("the B-spline interpolation system is singular")]
    Singular,
}

/// An interpolating B-spline curve in the plane.
///
/// Built by [`BSpline::interpolate_open`] or [`BSpline::interpolate_closed`];
/// evaluated by de Boor's algorithm and the Cox-de Boor recursion
/// (eq. (3), eq. (4)). Parameters `u` outside [`BSpline::domain`] are clamped
/// (open curve) or wrapped by the period (closed curve).
#[derive(Debug, Clone, PartialEq)]
pub struct BSpline {
    /// Polynomial degree (the paper's order `k` minus one).
    degree: usize,
    /// Knot vector, `control.len() + degree + 1` non-decreasing values.
    knots: Vec<f64>,
    /// Control points `B_i` of eq. (2); for a closed curve the periodic
    /// extension, `control[j + n] == control[j]` for `j < degree`.
    control: Vec<DVec2>,
    /// Whether the curve is closed and periodic.
    periodic: bool,
    /// Parameter of every data point (closed: plus the period end).
    params: Vec<f64>,
    /// Arc length from the domain start to the start of span `degree + i`,
    /// for `i` in `0..=control.len() - degree`.
    cumulative: Vec<f64>,
    /// The arc-length panels of the non-empty spans, in order, then one
    /// that starts at the domain end: on each, one 5-point Gauss-Legendre
    /// rule gives the length from its start to any parameter in it to the
    /// quadrature's accuracy (the halves of the adaptive quadrature's
    /// accepted intervals).
    panels: Vec<Panel>,
    /// `panels[first_panel[i]..first_panel[i + 1]]` are the panels of span
    /// `degree + i`.
    first_panel: Vec<u32>,
    /// Last non-empty knot span in the domain.
    last_span: usize,
}

impl BSpline {
    /// The open interpolating B-spline through `points` with chord-length
    /// parameters and SciPy's not-a-knot knots (`make_interp_spline(t, P, k)`).
    ///
    /// The degree is lowered to `points.len() - 1` when there are too few
    /// points: 2 points give a line, 3 points a quadratic.
    pub fn interpolate_open(points: &[DVec2], degree: usize) -> Result<BSpline, SplineError> {
        check_degree(degree)?;
        let n = points.len();
        if n < 2 {
            return Err(SplineError::TooFewPoints { needed: 2, got: n });
        }
        let params = chord_parameters(points, false)?;
        let k = degree.min(n - 1);
        let knots = not_a_knot_knots(&params, k);
        let last_span = last_nonempty_span(&knots, k, n);

        // Collocation matrix: row i holds N_{j,k}(t_i), eq. (3)-(4).
        let mut entries = Vec::with_capacity(n * (k + 1));
        for (i, &t) in params.iter().enumerate() {
            let span = find_span(&knots, k, n, last_span, t);
            let values = basis_functions(&knots, k, span, t);
            for (r, &v) in values.iter().enumerate().take(k + 1) {
                if v != 0.0 {
                    entries.push((i, span - k + r, v));
                }
            }
        }
        let (kl, ku) = bandwidths(&entries);
        let mut band = Banded::new(n, kl, ku);
        for &(i, j, v) in &entries {
            band.add(i, j, v);
        }
        let lu = band.factor()?;
        let mut xs: Vec<f64> = points.iter().map(|p| p.x).collect();
        let mut ys: Vec<f64> = points.iter().map(|p| p.y).collect();
        lu.solve(&mut xs);
        lu.solve(&mut ys);
        let control = to_points(&xs, &ys)?;
        Self::finish(points, k, knots, control, false, params, last_span)
    }

    /// The closed periodic interpolating B-spline through `points`, given
    /// once (the first point is *not* repeated at the end; the closing chord
    /// from the last point back to the first is part of the curve).
    ///
    /// This is SciPy's `make_interp_spline(t, P_closed, k, bc_type="periodic")`
    /// with `P_closed` the points followed by the first one and `t` the
    /// chord-length parameters including the closing chord: `C^{k-1}` at the
    /// seam (`C^2` for a cubic). A closed curve needs 3 points. The degree is
    /// never lowered: the periodic spline has one unknown per distinct point
    /// for any degree, so 3 points give a smooth closed cubic (as in SciPy);
    /// should the system still be singular, [`SplineError::Singular`] is
    /// returned.
    pub fn interpolate_closed(points: &[DVec2], degree: usize) -> Result<BSpline, SplineError> {
        check_degree(degree)?;
        let n = points.len();
        if n < 3 {
            return Err(SplineError::TooFewPoints { needed: 3, got: n });
        }
        let params = chord_parameters(points, true)?;
        let k = degree;
        let knots = periodic_knots(&params, k);
        let count = n + k;
        let last_span = last_nonempty_span(&knots, k, count);

        // Unknown z[c] is the control point B_j with c = (j - shift) mod n,
        // which puts the largest basis function of row i on the diagonal.
        let shift = (k / 2) % n;
        let column = |j: usize| (j % n + n - shift) % n;
        let mut entries = Vec::with_capacity(n * (k + 1));
        for (i, &t) in params.iter().enumerate().take(n) {
            let span = find_span(&knots, k, count, last_span, t);
            let values = basis_functions(&knots, k, span, t);
            for (r, &v) in values.iter().enumerate().take(k + 1) {
                if v != 0.0 {
                    entries.push((i, column(span - k + r), v));
                }
            }
        }
        let mut xs: Vec<f64> = points.iter().map(|p| p.x).collect();
        let mut ys: Vec<f64> = points.iter().map(|p| p.y).collect();
        solve_cyclic(n, &entries, &mut xs, &mut ys)?;
        let z = to_points(&xs, &ys)?;
        let control: Vec<DVec2> = (0..count).map(|j| z[column(j)]).collect();
        Self::finish(points, k, knots, control, true, params, last_span)
    }

    /// Common tail of the constructors: checks that the curve passes through
    /// every data point (an ill-conditioned system that slipped past the
    /// pivot test is reported as singular), then integrates the arc length
    /// of every knot span.
    fn finish(
        points: &[DVec2],
        degree: usize,
        knots: Vec<f64>,
        control: Vec<DVec2>,
        periodic: bool,
        params: Vec<f64>,
        last_span: usize,
    ) -> Result<BSpline, SplineError> {
        let mut spline = BSpline {
            degree,
            knots,
            control,
            periodic,
            params,
            cumulative: Vec::new(),
            panels: Vec::new(),
            first_panel: Vec::new(),
            last_span,
        };
        let (low, high) = points.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let extent = high - low;
        let magnitude = low.abs().max(high.abs()).max_element();
        let tolerance =
            RESIDUAL_TOLERANCE * extent.x.hypot(extent.y) + 256.0 * f64::EPSILON * magnitude;
        for (p, &t) in points.iter().zip(&spline.params) {
            let miss = spline.point(t) - *p;
            let miss = miss.x.hypot(miss.y);
            if miss.is_nan() || miss > tolerance {
                return Err(SplineError::Singular);
            }
        }
        let spans = spline.control.len() - degree;
        let mut cumulative = Vec::with_capacity(spans + 1);
        let mut first_panel = Vec::with_capacity(spans + 1);
        let mut panels = Vec::new();
        let mut total = 0.0;
        for span in degree..spline.control.len() {
            cumulative.push(total);
            first_panel.push(panels.len() as u32);
            let (a, b) = (spline.knots[span], spline.knots[span + 1]);
            if a < b {
                for (start, length) in spline.span_panels(span, a, b) {
                    panels.push(Panel {
                        start,
                        before: total,
                        span: span as u32,
                    });
                    total += length;
                }
            }
        }
        cumulative.push(total);
        first_panel.push(panels.len() as u32);
        panels.push(Panel {
            start: spline.knots[spline.last_span + 1],
            before: total,
            span: spline.last_span as u32,
        });
        spline.cumulative = cumulative;
        spline.panels = panels;
        spline.first_panel = first_panel;
        Ok(spline)
    }

    /// Polynomial degree of the curve (after any lowering).
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knot vector (`control_points().len() + degree() + 1` values).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The control points `B_i` of eq. (2). For a closed curve of `n` points
    /// these are `n + degree` points, the last `degree` repeating the first.
    pub fn control_points(&self) -> &[DVec2] {
        &self.control
    }

    /// Whether the curve is closed (periodic).
    pub fn is_periodic(&self) -> bool {
        self.periodic
    }

    /// The parameter of every data point, starting at 0. For a closed curve
    /// of `n` points there are `n + 1` values; the last is the end of the
    /// period, which maps back to point 0.
    pub fn parameters(&self) -> &[f64] {
        &self.params
    }

    /// The parameter range `(u_start, u_end)`: `(0, total chord length)`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.control.len()])
    }

    /// Total arc length of the curve over its domain.
    pub fn length(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// The point `P(u)` of eq. (2), by de Boor's algorithm.
    pub fn point(&self, u: f64) -> DVec2 {
        let u = self.map_parameter(u);
        let span = self.span(u);
        let k = self.degree;
        let mut d = [DVec2::ZERO; ORD];
        d[..=k].copy_from_slice(&self.control[span - k..=span]);
        for r in 1..=k {
            for j in (r..=k).rev() {
                let i = span - k + j;
                let denom = self.knots[i + k + 1 - r] - self.knots[i];
                let alpha = if denom > 0.0 {
                    (u - self.knots[i]) / denom
                } else {
                    0.0
                };
                d[j] = d[j - 1] * (1.0 - alpha) + d[j] * alpha;
            }
        }
        d[k]
    }

    /// First derivative `dP/du`.
    pub fn derivative(&self, u: f64) -> DVec2 {
        self.derivatives(u)[1]
    }

    /// Second derivative `d^2P/du^2` (zero for a line).
    pub fn second_derivative(&self, u: f64) -> DVec2 {
        self.derivatives(u)[2]
    }

    /// `[P(u), P'(u), P''(u)]` at once.
    pub fn derivatives(&self, u: f64) -> [DVec2; 3] {
        let u = self.map_parameter(u);
        self.derivatives_in_span(self.span(u), u)
    }

    /// Signed curvature `1/R = (x' y'' - y' x'') / |P'|^3`: positive where
    /// the curve turns left (counter-clockwise). Returns 0 where `P'(u)`
    /// vanishes (no tangent) and for a line.
    pub fn curvature(&self, u: f64) -> f64 {
        let [_, d1, d2] = self.derivatives(u);
        let speed = d1.x.hypot(d1.y);
        if !is_positive(speed) {
            return 0.0;
        }
        let value = d1.perp_dot(d2) / (speed * speed * speed);
        if value.is_finite() {
            value
        } else {
            0.0
        }
    }

    /// Arc length along the curve from `u0` to `u1`, negative when
    /// `u1 < u0`. Open curve: both parameters are clamped to the domain.
    /// Closed curve: the parameters are taken on the periodic extension, so
    /// the length may cross the seam and exceed one turn.
    ///
    /// Each knot span is integrated by adaptive 5-point Gauss-Legendre
    /// quadrature (relative accuracy about 1e-13). NaN for a non-finite
    /// parameter.
    pub fn arc_length(&self, u0: f64, u1: f64) -> f64 {
        if !u0.is_finite() || !u1.is_finite() {
            return f64::NAN;
        }
        self.extended_length(u1) - self.extended_length(u0)
    }

    /// The parameter `u` with `arc_length(u0, u) == s` (safeguarded Newton
    /// iteration with bisection, bounded). Open curve: the result is clamped
    /// to the domain when `s` runs past an end. Closed curve: `s` may be
    /// negative or exceed the length; the result is not wrapped (it lies on
    /// the periodic extension, which every evaluation accepts). NaN for a
    /// non-finite argument.
    pub fn parameter_at_arc_length(&self, u0: f64, s: f64) -> f64 {
        if !u0.is_finite() || !s.is_finite() {
            return f64::NAN;
        }
        self.parameter_at_arc_length_from(u0, self.extended_length(u0), s)
    }

    /// The arc length from the domain start to `u` (closed curve: on the
    /// periodic extension, so it may be negative or exceed one turn), for
    /// [`BSpline::parameter_at_arc_length_from`]. NaN for a non-finite
    /// parameter.
    pub fn arc_position(&self, u: f64) -> f64 {
        if !u.is_finite() {
            return f64::NAN;
        }
        self.extended_length(u)
    }

    /// [`BSpline::parameter_at_arc_length`]`(u0, s)`, the same value, for
    /// a caller that asks for many `s` from one `u0` and has measured
    /// `position = arc_position(u0)` once.
    pub fn parameter_at_arc_length_from(&self, u0: f64, position: f64, s: f64) -> f64 {
        if !u0.is_finite() || !s.is_finite() {
            return f64::NAN;
        }
        let target = position + s;
        let (a, b) = self.domain();
        let total = self.length();
        if !self.periodic {
            if !is_positive(target) {
                return a;
            }
            if target >= total {
                return b;
            }
            return self.invert_length(target);
        }
        if !is_positive(total) {
            return u0;
        }
        let turns = (target / total).floor();
        let mut rest = target - turns * total;
        if rest.is_nan() || rest < 0.0 {
            rest = 0.0;
        }
        if rest >= total {
            rest = total;
        }
        self.invert_length(rest) + turns * (b - a)
    }

    /// Clamp (open) or wrap (closed) a parameter into the domain.
    fn map_parameter(&self, u: f64) -> f64 {
        let (a, b) = self.domain();
        if !self.periodic {
            return if u < a {
                a
            } else if u > b {
                b
            } else {
                u
            };
        }
        self.wrap(u).1
    }

    /// Closed curve: `(m, w)` with `u = w + m * period` and `w` in `[a, b)`.
    fn wrap(&self, u: f64) -> (f64, f64) {
        let (a, b) = self.domain();
        let period = b - a;
        if !u.is_finite() || !is_positive(period) {
            return (0.0, u);
        }
        let m = ((u - a) / period).floor();
        let mut w = u - m * period;
        if w < a {
            w = a;
        }
        if w >= b {
            w = a;
            return (m + 1.0, w);
        }
        (m, w)
    }

    /// Arc length from the domain start to `u` (closed: on the extension).
    fn extended_length(&self, u: f64) -> f64 {
        if self.periodic {
            let (m, w) = self.wrap(u);
            m * self.length() + self.length_to(w)
        } else {
            self.length_to(self.map_parameter(u))
        }
    }

    /// Arc length from the domain start to `u` in the domain: the length
    /// to the start of its panel and one Gauss-Legendre rule from there.
    fn length_to(&self, u: f64) -> f64 {
        let span = self.span(u);
        let i = span - self.degree;
        let panels = &self.panels[self.first_panel[i] as usize..self.first_panel[i + 1] as usize];
        // The last panel of the span starting at or before u.
        let k = panels.partition_point(|p| p.start <= u);
        let Some(panel) = panels.get(k.wrapping_sub(1)) else {
            return self.cumulative[i];
        };
        if u > panel.start {
            panel.before + self.panel_integral(span, panel.start, u)
        } else {
            panel.before
        }
    }

    /// The parameter in the domain at arc length `target` (in `[0, length]`)
    /// from the domain start: Newton's iteration, safeguarded by bisection,
    /// in the panel that holds it.
    fn invert_length(&self, target: f64) -> f64 {
        // The last panel (the domain end's excluded) starting at or before
        // target.
        let last = self.panels.len().saturating_sub(1);
        if last == 0 {
            return self.domain().0; // no non-empty span
        }
        let k = self.panels[..last]
            .partition_point(|p| p.before <= target)
            .max(1)
            - 1;
        let (panel, next) = (self.panels[k], self.panels[k + 1]);
        let span = panel.span as usize;
        let (ta, tb) = (panel.start, next.start);
        let goal = target - panel.before;
        let panel_length = next.before - panel.before;
        if !is_positive(panel_length) || !is_positive(goal) {
            return ta;
        }
        if goal >= panel_length {
            return tb;
        }
        let tolerance = 4.0 * f64::EPSILON * self.length().max(f64::MIN_POSITIVE);
        let (mut low, mut high) = (ta, tb);
        let mut u = ta + (tb - ta) * (goal / panel_length);
        // f(u) = length from ta to u minus the goal, updated by the length of
        // each step.
        let mut f = self.panel_integral(span, ta, u) - goal;
        for _ in 0..MAX_INVERSION_STEPS {
            if f.abs() <= tolerance {
                break;
            }
            if f < 0.0 {
                low = u;
            } else {
                high = u;
            }
            if high - low <= 2.0 * f64::EPSILON * high.abs().max(low.abs()) {
                break;
            }
            let speed = self.speed_in_span(span, u);
            let newton = u - f / speed;
            let next = if speed > 0.0 && newton > low && newton < high {
                newton
            } else {
                0.5 * (low + high)
            };
            f += if next >= u {
                self.panel_integral(span, u, next)
            } else {
                -self.panel_integral(span, next, u)
            };
            u = next;
        }
        u
    }

    /// Knot span containing `u` (already in the domain).
    fn span(&self, u: f64) -> usize {
        find_span(
            &self.knots,
            self.degree,
            self.control.len(),
            self.last_span,
            u,
        )
    }

    /// `[P, P', P'']` at `u` from the polynomial piece of knot span `span`.
    fn derivatives_in_span(&self, span: usize, u: f64) -> [DVec2; 3] {
        let k = self.degree;
        let ders = basis_derivatives(&self.knots, k, span, u);
        let mut out = [DVec2::ZERO; 3];
        for (order, row) in ders.iter().enumerate() {
            let mut sum = DVec2::ZERO;
            for (r, &v) in row.iter().enumerate().take(k + 1) {
                sum += self.control[span - k + r] * v;
            }
            out[order] = sum;
        }
        out
    }

    /// `P'(u)` from the polynomial piece of knot span `span`: the same
    /// value, bit for bit, as [`BSpline::derivatives_in_span`]'s, without
    /// the values and second derivatives (the arc-length quadrature asks
    /// for nothing else).
    fn first_derivative_in_span(&self, span: usize, u: f64) -> DVec2 {
        // The common degrees get a copy of the loops with a fixed bound.
        match self.degree {
            1 => first_derivative(&self.knots, &self.control, 1, span, u),
            2 => first_derivative(&self.knots, &self.control, 2, span, u),
            3 => first_derivative(&self.knots, &self.control, 3, span, u),
            k => first_derivative(&self.knots, &self.control, k, span, u),
        }
    }

    /// Speed `|P'(u)|` on knot span `span` (the square root of the squared
    /// length: within an ulp of `hypot`, far below the quadrature's
    /// accuracy, and the local frame's derivatives neither overflow nor
    /// underflow when squared).
    fn speed_in_span(&self, span: usize, u: f64) -> f64 {
        self.first_derivative_in_span(span, u).length()
    }

    /// The arc length over `[a, b]` inside one panel of span `span`: one
    /// 5-point Gauss-Legendre rule.
    fn panel_integral(&self, span: usize, a: f64, b: f64) -> f64 {
        gauss_legendre_5(|u| self.speed_in_span(span, u), a, b)
    }

    /// The panels of `[a, b]` inside knot span `span`, in order, each as
    /// its start and its length: adaptive 5-point Gauss-Legendre quadrature
    /// with bounded subdivision, each accepted interval giving its two
    /// halves (whose rules its own checked).
    fn span_panels(&self, span: usize, a: f64, b: f64) -> Vec<(f64, f64)> {
        let whole = self.panel_integral(span, a, b);
        let width = b - a;
        if !whole.is_finite() || !is_positive(width) {
            return vec![(a, whole)];
        }
        let scale = whole.abs().max(f64::MIN_POSITIVE);
        let mut stack = [(0.0, 0.0, 0.0, 0usize); MAX_QUADRATURE_DEPTH + 1];
        let mut top = 1;
        stack[0] = (a, b, whole, 0);
        let mut panels = Vec::new();
        let mut intervals = 0;
        while top > 0 {
            top -= 1;
            let (lo, hi, estimate, depth) = stack[top];
            let mid = 0.5 * (lo + hi);
            let left = self.panel_integral(span, lo, mid);
            let right = self.panel_integral(span, mid, hi);
            intervals += 1;
            let refined = left + right;
            let allowed = QUADRATURE_TOLERANCE * scale * ((hi - lo) / width).max(1e-3);
            let done = (refined - estimate).abs() <= allowed
                || depth >= MAX_QUADRATURE_DEPTH
                || intervals >= MAX_QUADRATURE_INTERVALS
                || top + 2 > stack.len()
                || !(mid > lo && mid < hi);
            if done {
                if mid > lo && mid < hi {
                    panels.extend([(lo, left), (mid, right)]);
                } else {
                    panels.push((lo, refined));
                }
            } else {
                stack[top] = (mid, hi, right, depth + 1);
                stack[top + 1] = (lo, mid, left, depth + 1);
                top += 2;
            }
        }
        panels
    }
}

/// 5-point Gauss-Legendre rule on `[a, b]`.
fn gauss_legendre_5(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const NODES: [f64; 5] = [
        0.0,
        0.538_469_310_105_683_1,
        -0.538_469_310_105_683_1,
        0.906_179_845_938_664,
        -0.906_179_845_938_664,
    ];
    const WEIGHTS: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_47,
        0.478_628_670_499_366_47,
        0.236_926_885_056_189_08,
        0.236_926_885_056_189_08,
    ];
    let half = 0.5 * (b - a);
    let centre = 0.5 * (a + b);
    let mut sum = 0.0;
    for (x, w) in NODES.iter().zip(WEIGHTS) {
        sum += w * f(centre + half * x);
    }
    sum * half
}

/// `x > 0`, false for NaN.
fn is_positive(x: f64) -> bool {
    x > 0.0
}

fn check_degree(degree: usize) -> Result<(), SplineError> {
    if degree == 0 || degree > MAX_DEGREE {
        Err(SplineError::UnsupportedDegree { degree })
    } else {
        Ok(())
    }
}

/// Chord-length parameters `t_0 = 0`, `t_i = t_{i-1} + |P_i - P_{i-1}|`;
/// closed: one more value, after the closing chord back to point 0.
fn chord_parameters(points: &[DVec2], closed: bool) -> Result<Vec<f64>, SplineError> {
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(SplineError::NonFinite { index });
    }
    let n = points.len();
    let steps = if closed { n } else { n - 1 };
    let mut params = Vec::with_capacity(steps + 1);
    let mut t = 0.0_f64;
    params.push(t);
    for step in 0..steps {
        let (first, second) = (step, (step + 1) % n);
        let d = points[second] - points[first];
        let chord = d.x.hypot(d.y);
        let next = t + chord;
        if !next.is_finite() {
            return Err(SplineError::NonFinite { index: second });
        }
        if next <= t {
            return Err(SplineError::CoincidentPoints { first, second });
        }
        t = next;
        params.push(t);
    }
    Ok(params)
}

/// Not-a-knot knots as SciPy's `make_interp_spline` builds them (see the
/// module doc); `k <= t.len() - 1`.
fn not_a_knot_knots(t: &[f64], k: usize) -> Vec<f64> {
    let n = t.len();
    let (first, last) = (t[0], t[n - 1]);
    let mut knots = Vec::with_capacity(n + k + 1);
    knots.extend(std::iter::repeat_n(first, k + 1));
    if k % 2 == 1 {
        let half = k.div_ceil(2);
        knots.extend_from_slice(&t[half..n - half]);
    } else {
        let half = k / 2;
        // Midpoints m_i = (t_i + t_{i+1}) / 2, i in half..n-1-half.
        knots.extend((half..n - 1 - half).map(|i| 0.5 * (t[i] + t[i + 1])));
    }
    knots.extend(std::iter::repeat_n(last, k + 1));
    knots
}

/// Periodic knots as SciPy's `_periodic_knots` builds them: `t` (with the
/// period end) extended by `k` knots on each side with the same steps.
fn periodic_knots(t: &[f64], k: usize) -> Vec<f64> {
    let count = t.len(); // n + 1
    let mut xc = t.to_vec();
    if k % 2 == 0 {
        for i in (1..count - 1).rev() {
            xc[i] -= 0.5 * (t[i] - t[i - 1]);
        }
    }
    let steps: Vec<f64> = xc.windows(2).map(|w| w[1] - w[0]).collect();
    let cycle = steps.len(); // n
    let mut knots = vec![0.0; count + 2 * k];
    knots[k..k + count].copy_from_slice(&xc);
    for i in 0..k {
        knots[k - i - 1] = knots[k - i] - steps[cycle - 1 - (i % cycle)];
        let right = k + count + i;
        knots[right] = knots[right - 1] + steps[i % cycle];
    }
    knots
}

/// The last span `l` in `[k, count)` with `knots[l] < knots[l + 1]` (`k` if none).
fn last_nonempty_span(knots: &[f64], k: usize, count: usize) -> usize {
    (k..count)
        .rev()
        .find(|&l| knots[l] < knots[l + 1])
        .unwrap_or(k)
}

/// Knot span `l` in `[k, count)` with `knots[l] <= u < knots[l + 1]`; the last
/// non-empty span for `u` at (or past) the domain end, or NaN.
fn find_span(knots: &[f64], k: usize, count: usize, last_span: usize, u: f64) -> usize {
    if u.is_nan() || u >= knots[count] {
        return last_span;
    }
    let (mut lo, mut hi) = (k, count - 1);
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        if knots[mid] <= u {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    lo
}

/// The `k + 1` basis functions `N_{span-k..=span}(u)` that are non-zero on
/// knot span `span`: the Cox-de Boor recursion eq. (3), eq. (4), evaluated
/// in triangular form (every denominator is a positive knot difference on a
/// non-empty span).
fn basis_functions(knots: &[f64], k: usize, span: usize, u: f64) -> [f64; ORD] {
    let mut n = [0.0; ORD];
    let mut left = [0.0; ORD];
    let mut right = [0.0; ORD];
    n[0] = 1.0; // eq. (3): degree 0 is 1 on its own span
    for j in 1..=k {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            // eq. (4): each N_{r,j-1} feeds N_{r,j} and N_{r+1,j}.
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    n
}

/// The first derivative on knot span `span` of the curve with control
/// points `control`: the sum of the control points weighted by the first
/// derivatives of the `k + 1` basis functions non-zero there, computed with
/// the same operations, in the same order, as [`basis_derivatives`] (the
/// basis of degree k - 1 by eq. (3), eq. (4), the knot differences of
/// degree k, and N'_{i,k} = k (N_{i,k-1} / d_{i-1} - N_{i+1,k-1} / d_i)),
/// so that the value is the same to the last bit.
#[inline(always)]
fn first_derivative(knots: &[f64], control: &[DVec2], k: usize, span: usize, u: f64) -> DVec2 {
    let mut left = [0.0; ORD];
    let mut right = [0.0; ORD];
    for j in 1..=k {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
    }
    // The basis of degree k - 1, in place (the upper part of
    // `basis_derivatives`' table, column k - 1).
    let mut n = [0.0; ORD];
    n[0] = 1.0;
    for j in 1..k {
        let mut saved = 0.0;
        for r in 0..j {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    let factor = k as f64;
    let mut sum = DVec2::ZERO;
    for r in 0..=k {
        let mut d = 0.0;
        if r >= 1 {
            d = (1.0 / (right[r] + left[k - r + 1])) * n[r - 1];
        }
        if r < k {
            d += (-1.0 / (right[r + 1] + left[k - r])) * n[r];
        }
        sum += control[span - k + r] * (d * factor);
    }
    sum
}

/// The non-zero basis functions of span `span` and their first and second
/// derivatives (`[order][r]` for `N_{span-k+r}`), from the Cox-de Boor table
/// of eq. (3), eq. (4).
fn basis_derivatives(knots: &[f64], k: usize, span: usize, u: f64) -> [[f64; ORD]; 3] {
    // ndu[j][r] (r <= j, upper part): basis values; ndu[j][r] (r < j, lower
    // part): knot differences.
    let mut ndu = [[0.0; ORD]; ORD];
    let mut left = [0.0; ORD];
    let mut right = [0.0; ORD];
    ndu[0][0] = 1.0;
    for j in 1..=k {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = [[0.0; ORD]; 3];
    for (j, value) in ders[0].iter_mut().enumerate().take(k + 1) {
        *value = ndu[j][k];
    }
    let orders = k.min(2);
    let p = k as isize;
    for r in 0..=k {
        let mut a = [[0.0; ORD]; 2];
        let (mut s1, mut s2) = (0, 1);
        a[0][0] = 1.0;
        for order in 1..=orders {
            let q = order as isize;
            let ri = r as isize;
            let rk = ri - q;
            let pk = p - q;
            let mut d = 0.0;
            if ri >= q {
                a[s2][0] = a[s1][0] / ndu[(pk + 1) as usize][rk as usize];
                d = a[s2][0] * ndu[rk as usize][pk as usize];
            }
            let j1: isize = if rk >= -1 { 1 } else { -rk };
            let j2: isize = if ri - 1 <= pk { q - 1 } else { p - ri };
            let mut j = j1;
            while j <= j2 {
                let ju = j as usize;
                a[s2][ju] = (a[s1][ju] - a[s1][ju - 1]) / ndu[(pk + 1) as usize][(rk + j) as usize];
                d += a[s2][ju] * ndu[(rk + j) as usize][pk as usize];
                j += 1;
            }
            if ri <= pk {
                a[s2][order] = -a[s1][order - 1] / ndu[(pk + 1) as usize][r];
                d += a[s2][order] * ndu[r][pk as usize];
            }
            ders[order][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut factor = k as f64;
    for (order, row) in ders.iter_mut().enumerate().take(orders + 1).skip(1) {
        for value in row.iter_mut().take(k + 1) {
            *value *= factor;
        }
        factor *= (k - order) as f64;
    }
    ders
}

/// Lower and upper bandwidths of a list of `(row, column, value)` entries.
fn bandwidths(entries: &[(usize, usize, f64)]) -> (usize, usize) {
    entries.iter().fold((0, 0), |(kl, ku), &(i, j, _)| {
        (kl.max(i.saturating_sub(j)), ku.max(j.saturating_sub(i)))
    })
}

/// Control points from solved coordinates; a non-finite value means the
/// system was numerically singular.
fn to_points(xs: &[f64], ys: &[f64]) -> Result<Vec<DVec2>, SplineError> {
    let points: Vec<DVec2> = xs.iter().zip(ys).map(|(&x, &y)| DVec2::new(x, y)).collect();
    if points.iter().all(|p| p.is_finite()) {
        Ok(points)
    } else {
        Err(SplineError::Singular)
    }
}

/// Pivots at or below this fraction of the largest entry count as zero.
const PIVOT_TOLERANCE: f64 = 64.0 * f64::EPSILON;

/// A square band matrix with room for the fill of partial pivoting: row `i`
/// stores columns `i - kl ..= i + kl + ku`.
#[derive(Debug, Clone)]
struct Banded {
    n: usize,
    kl: usize,
    ku: usize,
    width: usize,
    data: Vec<f64>,
}

/// LU factors of a [`Banded`] matrix (LAPACK `gbtrf` layout: multipliers
/// below the diagonal, row interchanges applied step by step).
#[derive(Debug, Clone)]
struct BandedLu {
    band: Banded,
    pivots: Vec<usize>,
}

impl Banded {
    fn new(n: usize, kl: usize, ku: usize) -> Banded {
        let width = 2 * kl + ku + 1;
        Banded {
            n,
            kl,
            ku,
            width,
            data: vec![0.0; n * width],
        }
    }

    /// Storage index of `(i, j)`, if inside the stored band.
    fn index(&self, i: usize, j: usize) -> Option<usize> {
        let offset = (j + self.kl).checked_sub(i)?;
        (i < self.n && j < self.n && offset < self.width).then_some(i * self.width + offset)
    }

    fn get(&self, i: usize, j: usize) -> f64 {
        self.index(i, j).map_or(0.0, |at| self.data[at])
    }

    /// Adds `v` at `(i, j)`; false if outside the band.
    fn add(&mut self, i: usize, j: usize, v: f64) -> bool {
        match self.index(i, j) {
            Some(at) => {
                self.data[at] += v;
                true
            }
            None => false,
        }
    }

    /// Gaussian elimination with partial pivoting, `O(n kl (kl + ku))`.
    fn factor(mut self) -> Result<BandedLu, SplineError> {
        let n = self.n;
        let scale = self.data.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if !is_positive(scale) || !scale.is_finite() {
            return Err(SplineError::Singular);
        }
        let reach = self.kl + self.ku;
        let mut pivots = Vec::with_capacity(n);
        for c in 0..n {
            let last_row = (c + self.kl).min(n - 1);
            let last_col = (c + reach).min(n - 1);
            let mut p = c;
            let mut best = self.get(c, c).abs();
            for r in c + 1..=last_row {
                let v = self.get(r, c).abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if best.is_nan() || best <= PIVOT_TOLERANCE * scale {
                return Err(SplineError::Singular);
            }
            pivots.push(p);
            if p != c {
                for j in c..=last_col {
                    if let (Some(x), Some(y)) = (self.index(c, j), self.index(p, j)) {
                        self.data.swap(x, y);
                    }
                }
            }
            let pivot = self.get(c, c);
            for r in c + 1..=last_row {
                let Some(at) = self.index(r, c) else { continue };
                let m = self.data[at] / pivot;
                self.data[at] = m;
                if m == 0.0 {
                    continue;
                }
                for j in c + 1..=last_col {
                    let upper = self.get(c, j);
                    if let Some(at) = self.index(r, j) {
                        self.data[at] -= m * upper;
                    }
                }
            }
        }
        Ok(BandedLu { band: self, pivots })
    }
}

impl BandedLu {
    /// Solves `A x = b` in place, `O(n (kl + ku))`.
    fn solve(&self, b: &mut [f64]) {
        let a = &self.band;
        let n = a.n;
        for (c, &p) in self.pivots.iter().enumerate() {
            b.swap(c, p);
            let bc = b[c];
            let end = (c + a.kl + 1).min(n);
            for (r, value) in b.iter_mut().enumerate().take(end).skip(c + 1) {
                *value -= a.get(r, c) * bc;
            }
        }
        for c in (0..n).rev() {
            let end = (c + a.kl + a.ku + 1).min(n);
            let mut s = b[c];
            for (j, &x) in b.iter().enumerate().take(end).skip(c + 1) {
                s -= a.get(c, j) * x;
            }
            b[c] = s / a.get(c, c);
        }
    }
}

/// Dense LU factors (row-major), partial pivoting; like [`BandedLu`], the
/// row interchanges are applied step by step, not to earlier multipliers.
#[derive(Debug, Clone)]
struct DenseLu {
    n: usize,
    a: Vec<f64>,
    pivots: Vec<usize>,
}

impl DenseLu {
    /// Factors the `n x n` row-major matrix `a`, `O(n^3)`.
    fn factor(n: usize, mut a: Vec<f64>) -> Result<DenseLu, SplineError> {
        let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if !is_positive(scale) || !scale.is_finite() {
            return Err(SplineError::Singular);
        }
        let mut pivots = Vec::with_capacity(n);
        for c in 0..n {
            let mut p = c;
            for r in c + 1..n {
                if a[r * n + c].abs() > a[p * n + c].abs() {
                    p = r;
                }
            }
            let best = a[p * n + c].abs();
            if best.is_nan() || best <= PIVOT_TOLERANCE * scale {
                return Err(SplineError::Singular);
            }
            pivots.push(p);
            if p != c {
                // Only the trailing columns: the multipliers of earlier steps
                // stay in place, as the step-by-step solve expects.
                for j in c..n {
                    a.swap(c * n + j, p * n + j);
                }
            }
            let pivot = a[c * n + c];
            for r in c + 1..n {
                let m = a[r * n + c] / pivot;
                a[r * n + c] = m;
                if m != 0.0 {
                    for j in c + 1..n {
                        a[r * n + j] -= m * a[c * n + j];
                    }
                }
            }
        }
        Ok(DenseLu { n, a, pivots })
    }

    /// Solves `A x = b` in place, `O(n^2)`.
    fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        for (c, &p) in self.pivots.iter().enumerate() {
            b.swap(c, p);
            let bc = b[c];
            for (r, value) in b.iter_mut().enumerate().skip(c + 1) {
                *value -= self.a[r * n + c] * bc;
            }
        }
        for c in (0..n).rev() {
            let mut s = b[c];
            for (j, &x) in b.iter().enumerate().skip(c + 1) {
                s -= self.a[c * n + j] * x;
            }
            b[c] = s / self.a[c * n + c];
        }
    }
}

/// Solves the `n x n` cyclic banded system given by `entries` (duplicates
/// add up) for the two right-hand sides `xs`, `ys`, in place.
///
/// Small systems (`n <= DENSE_LIMIT`) use dense LU. Larger ones are split as
/// `[[B, C], [D, E]]` with `B` the leading `(n - w) x (n - w)` band block and
/// `w` the cyclic bandwidth, so that every wrapped-around entry falls in the
/// border `C`, `D`, `E`; then `S = E - D B^{-1} C` (`w x w`) is factored
/// densely. Cost `O(n w^2)`.
fn solve_cyclic(
    n: usize,
    entries: &[(usize, usize, f64)],
    xs: &mut [f64],
    ys: &mut [f64],
) -> Result<(), SplineError> {
    if n <= DENSE_LIMIT {
        let mut a = vec![0.0; n * n];
        for &(i, j, v) in entries {
            a[i * n + j] += v;
        }
        let lu = DenseLu::factor(n, a)?;
        lu.solve(xs);
        lu.solve(ys);
        return Ok(());
    }
    // Cyclic offsets d = j - i taken in (-n/2, n/2].
    let half = (n / 2) as isize;
    let (mut kl, mut ku) = (0usize, 0usize);
    for &(i, j, _) in entries {
        let mut d = j as isize - i as isize;
        if d > half {
            d -= n as isize;
        } else if d <= -half {
            d += n as isize;
        }
        if d < 0 {
            kl = kl.max(d.unsigned_abs());
        } else {
            ku = ku.max(d as usize);
        }
    }
    let w = kl.max(ku).max(1);
    if 4 * w + 4 > n {
        return Err(SplineError::Singular);
    }
    let m = n - w;
    let mut band = Banded::new(m, kl, ku);
    let mut c_block = vec![0.0; m * w]; // row-major m x w
    let mut d_block = vec![0.0; w * m]; // row-major w x m
    let mut e_block = vec![0.0; w * w];
    for &(i, j, v) in entries {
        match (i < m, j < m) {
            (true, true) => {
                if !band.add(i, j, v) {
                    return Err(SplineError::Singular);
                }
            }
            (true, false) => c_block[i * w + (j - m)] += v,
            (false, true) => d_block[(i - m) * m + j] += v,
            (false, false) => e_block[(i - m) * w + (j - m)] += v,
        }
    }
    let lu = band.factor()?;
    // Y = B^{-1} C, stored column by column.
    let mut y_cols = vec![0.0; w * m];
    for col in 0..w {
        let column = &mut y_cols[col * m..(col + 1) * m];
        for (row, value) in column.iter_mut().enumerate() {
            *value = c_block[row * w + col];
        }
        lu.solve(column);
    }
    // S = E - D Y.
    let mut schur = e_block;
    for r in 0..w {
        let d_row = &d_block[r * m..(r + 1) * m];
        for col in 0..w {
            let y_col = &y_cols[col * m..(col + 1) * m];
            let dot: f64 = d_row.iter().zip(y_col).map(|(a, b)| a * b).sum();
            schur[r * w + col] -= dot;
        }
    }
    let schur_lu = DenseLu::factor(w, schur)?;
    for rhs in [xs, ys] {
        let (top, bottom) = rhs.split_at_mut(m);
        lu.solve(top); // z = B^{-1} f1
        for (r, value) in bottom.iter_mut().enumerate() {
            let d_row = &d_block[r * m..(r + 1) * m];
            *value -= d_row
                .iter()
                .zip(top.iter())
                .map(|(a, b)| a * b)
                .sum::<f64>();
        }
        schur_lu.solve(bottom); // x2 = S^{-1} (f2 - D z)
        for (row, value) in top.iter_mut().enumerate() {
            let mut s = 0.0;
            for (col, &x2) in bottom.iter().enumerate() {
                s += y_cols[col * m + row] * x2;
            }
            *value -= s; // x1 = z - Y x2
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Seven irregular points of an open curve.
    fn irregular_open() -> Vec<DVec2> {
        [
            (0.0, 0.0),
            (1.3, 0.4),
            (1.9, 1.7),
            (3.4, 1.5),
            (3.6, 0.2),
            (5.9, -0.8),
            (6.2, 2.4),
        ]
        .iter()
        .map(|&(x, y)| DVec2::new(x, y))
        .collect()
    }

    /// Nine irregular points of a closed, counter-clockwise curve.
    fn irregular_closed() -> Vec<DVec2> {
        [
            (2.0, 0.1),
            (1.6, 1.2),
            (0.3, 1.9),
            (-0.9, 1.4),
            (-2.2, 0.8),
            (-1.7, -0.6),
            (-0.4, -1.1),
            (0.7, -1.9),
            (1.8, -1.0),
        ]
        .iter()
        .map(|&(x, y)| DVec2::new(x, y))
        .collect()
    }

    /// `n` points on a circle of radius `r` about `centre`, counter-clockwise.
    fn circle(n: usize, r: f64, centre: DVec2) -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let a = 2.0 * PI * i as f64 / n as f64;
                centre + r * DVec2::new(a.cos(), a.sin())
            })
            .collect()
    }

    fn scale_of(points: &[DVec2]) -> f64 {
        points
            .iter()
            .fold(0.0_f64, |m, p| m.max(p.abs().max_element()))
    }

    /// Every data point is reproduced at its parameter, to 1e-12 relative.
    fn assert_interpolates(spline: &BSpline, points: &[DVec2]) {
        let scale = scale_of(points).max(1.0);
        let params = spline.parameters();
        for (i, p) in points.iter().enumerate() {
            let q = spline.point(params[i]);
            assert!(
                (q - *p).length() <= 1e-12 * scale,
                "point {i}: {q} vs {p} (error {})",
                (q - *p).length()
            );
        }
        if spline.is_periodic() {
            assert_eq!(params.len(), points.len() + 1);
            let end = spline.point(params[points.len()]);
            assert!((end - points[0]).length() <= 1e-12 * scale);
        } else {
            assert_eq!(params.len(), points.len());
        }
    }

    #[test]
    fn interpolates_open_cubic() {
        let points = irregular_open();
        let spline = BSpline::interpolate_open(&points, 3).unwrap();
        assert_eq!(spline.degree(), 3);
        assert!(!spline.is_periodic());
        assert_eq!(spline.control_points().len(), points.len());
        assert_eq!(
            spline.knots().len(),
            spline.control_points().len() + spline.degree() + 1
        );
        assert_interpolates(&spline, &points);
        // Chord-length parameters, not normalised.
        let mut t = 0.0;
        for (i, w) in points.windows(2).enumerate() {
            t += (w[1] - w[0]).length();
            assert!((spline.parameters()[i + 1] - t).abs() <= 1e-14 * t);
        }
        assert_eq!(
            spline.domain(),
            (0.0, spline.parameters()[points.len() - 1])
        );
        // Not-a-knot: no knot at t_1 or t_{n-2}, so the third derivative
        // is continuous there; the interior knots are t_2 .. t_{n-3}.
        let interior = &spline.knots()[4..spline.knots().len() - 4];
        assert_eq!(interior, &spline.parameters()[2..points.len() - 2]);
    }

    #[test]
    fn interpolates_open_every_degree() {
        let points = irregular_open();
        for degree in 1..=MAX_DEGREE {
            let spline = BSpline::interpolate_open(&points, degree).unwrap();
            assert_eq!(spline.degree(), degree.min(points.len() - 1));
            assert_interpolates(&spline, &points);
        }
    }

    #[test]
    fn interpolates_open_quadratic_through_three_points() {
        let points = [
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 1.5),
            DVec2::new(3.0, -0.5),
        ];
        for degree in [2, 3, 7] {
            let spline = BSpline::interpolate_open(&points, degree).unwrap();
            assert_eq!(spline.degree(), 2, "degree {degree} lowered to 2");
            assert_interpolates(&spline, &points);
            // One Bezier piece: the second derivative is constant.
            let (a, b) = spline.domain();
            let d0 = spline.second_derivative(a);
            let d1 = spline.second_derivative(0.3 * a + 0.7 * b);
            assert!((d0 - d1).length() <= 1e-12 * d0.length());
        }
    }

    #[test]
    fn interpolates_line_through_two_points() {
        let (p, q) = (DVec2::new(1.0, -2.0), DVec2::new(4.0, 2.0));
        let spline = BSpline::interpolate_open(&[p, q], 3).unwrap();
        assert_eq!(spline.degree(), 1);
        assert_interpolates(&spline, &[p, q]);
        assert_eq!(spline.domain(), (0.0, 5.0));
        let mid = spline.point(2.5);
        assert!((mid - 0.5 * (p + q)).length() <= 1e-14);
        assert!((spline.derivative(1.0) - (q - p) / 5.0).length() <= 1e-14);
        assert_eq!(spline.second_derivative(1.0), DVec2::ZERO);
        assert_eq!(spline.curvature(1.0), 0.0);
        assert!((spline.length() - 5.0).abs() <= 1e-13);
    }

    #[test]
    fn interpolates_closed_periodic() {
        let cases = [
            irregular_closed(),
            circle(16, 1.0, DVec2::ZERO),
            circle(40, 3.0, DVec2::new(1e3, -2e3)),
            circle(200, 0.5, DVec2::new(2.0, 1.0)),
            vec![
                DVec2::new(0.0, 0.0),
                DVec2::new(3.0, 0.5),
                DVec2::new(1.0, 2.0),
            ],
        ];
        for points in &cases {
            for degree in 1..=MAX_DEGREE {
                let spline = BSpline::interpolate_closed(points, degree)
                    .unwrap_or_else(|e| panic!("{} points, degree {degree}: {e}", points.len()));
                assert!(spline.is_periodic());
                assert_eq!(spline.degree(), degree);
                assert_eq!(spline.control_points().len(), points.len() + degree);
                assert_interpolates(&spline, points);
                // Control points repeat with the period.
                let c = spline.control_points();
                for j in 0..degree {
                    assert_eq!(c[j], c[j + points.len()]);
                }
            }
        }
    }

    /// Literal Cox-de Boor recursion, eq. (3) and eq. (4), with order
    /// `order` (degree + 1) and the convention 0/0 = 0.
    fn cox_de_boor(knots: &[f64], i: usize, order: usize, u: f64, last: f64) -> f64 {
        if order == 1 {
            // eq. (3); the right end of the domain belongs to the last span.
            let inside = knots[i] <= u && u < knots[i + 1];
            let at_end = u == last && knots[i] < knots[i + 1] && knots[i + 1] == last;
            return if inside || at_end { 1.0 } else { 0.0 };
        }
        let mut value = 0.0;
        let d1 = knots[i + order - 1] - knots[i];
        if d1 > 0.0 {
            value += (u - knots[i]) / d1 * cox_de_boor(knots, i, order - 1, u, last);
        }
        let d2 = knots[i + order] - knots[i + 1];
        if d2 > 0.0 {
            value += (knots[i + order] - u) / d2 * cox_de_boor(knots, i + 1, order - 1, u, last);
        }
        value
    }

    fn sample(spline: &BSpline, count: usize) -> Vec<f64> {
        let (a, b) = spline.domain();
        (0..=count)
            .map(|i| a + (b - a) * i as f64 / count as f64)
            .collect()
    }

    #[test]
    fn basis_is_a_partition_of_unity_and_matches_eq_3_4() {
        let mut splines = Vec::new();
        for degree in 1..=5 {
            splines.push(BSpline::interpolate_open(&irregular_open(), degree).unwrap());
            splines.push(BSpline::interpolate_closed(&irregular_closed(), degree).unwrap());
        }
        for spline in &splines {
            let k = spline.degree();
            let knots = spline.knots();
            let count = spline.control_points().len();
            // The right end closes the last span of an open curve only; a
            // periodic knot vector goes on past it.
            let last = if spline.is_periodic() {
                f64::NAN
            } else {
                spline.domain().1
            };
            for u in sample(spline, 97) {
                let span = spline.span(u);
                let values = basis_functions(knots, k, span, u);
                let ders = basis_derivatives(knots, k, span, u);
                let sum: f64 = values[..=k].iter().sum();
                assert!((sum - 1.0).abs() <= 1e-14, "sum {sum} at {u}");
                assert!(values[..=k].iter().all(|&v| v >= -1e-15));
                // Derivatives of a partition of unity sum to zero.
                for row in &ders[1..] {
                    let s: f64 = row[..=k].iter().sum();
                    let size: f64 = row[..=k].iter().map(|v| v.abs()).sum();
                    assert!(s.abs() <= 1e-12 * size.max(1.0));
                }
                // Against the literal recursion, every basis function.
                let mut total = 0.0;
                for i in 0..count {
                    let literal = cox_de_boor(knots, i, k + 1, u, last);
                    total += literal;
                    let fast = if i + k >= span && i <= span {
                        values[i + k - span]
                    } else {
                        0.0
                    };
                    assert!((literal - fast).abs() <= 1e-13, "N_{i} at {u}");
                    let fast0 = if i + k >= span && i <= span {
                        ders[0][i + k - span]
                    } else {
                        0.0
                    };
                    assert!((literal - fast0).abs() <= 1e-13);
                }
                assert!((total - 1.0).abs() <= 1e-13);
                // De Boor's algorithm equals eq. (2) summed with the basis.
                let control = &spline.control_points()[span - k..=span];
                let p: DVec2 = control.iter().zip(&values).map(|(c, &v)| *c * v).sum();
                assert!(
                    (p - spline.point(u)).length() <= 1e-13 * scale_of(spline.control_points())
                );
            }
        }
    }

    #[test]
    fn periodic_seam_is_smooth() {
        for points in [irregular_closed(), circle(16, 1.0, DVec2::ZERO)] {
            for degree in 2..=5 {
                let spline = BSpline::interpolate_closed(&points, degree).unwrap();
                let (a, b) = spline.domain();
                // The last polynomial piece at its right end against the
                // first piece at its left end.
                let before = spline.derivatives_in_span(spline.last_span, b);
                let after = spline.derivatives_in_span(degree, a);
                let orders = (degree - 1).min(2);
                for order in 0..=orders {
                    let size = before[order]
                        .length()
                        .max(after[order].length())
                        .max(1e-300);
                    let jump = (before[order] - after[order]).length();
                    assert!(
                        jump <= 1e-9 * size,
                        "degree {degree}, order {order}: jump {jump}"
                    );
                }
                // The public evaluation wraps: one period further is the same point.
                for u in [a, 0.3 * b, b - 1e-9] {
                    let p = spline.point(u);
                    let q = spline.point(u + (b - a));
                    let r = spline.point(u - 3.0 * (b - a));
                    assert!((p - q).length() <= 1e-12 && (p - r).length() <= 1e-12);
                }
            }
        }
    }

    #[test]
    fn open_curve_closed_by_a_repeated_point_has_a_corner() {
        // The open curve through the same points, closed by repeating the
        // first point, has a corner where the periodic one has none: the
        // seam test above is able to fail.
        let mut points = irregular_closed();
        points.push(points[0]);
        let open = BSpline::interpolate_open(&points, 3).unwrap();
        let (a, b) = open.domain();
        let jump = (open.derivative(a) - open.derivative(b)).length();
        assert!(jump > 1e-3);
    }

    #[test]
    fn first_derivative_is_the_full_table_s_to_the_bit() {
        let mut splines = Vec::new();
        for degree in 1..=MAX_DEGREE {
            splines.push(BSpline::interpolate_open(&irregular_open(), degree).unwrap());
            if let Ok(closed) = BSpline::interpolate_closed(&irregular_closed(), degree) {
                splines.push(closed);
            }
        }
        assert!(splines.len() > MAX_DEGREE);
        for spline in &splines {
            let (a, b) = spline.domain();
            for u in sample(spline, 97) {
                for u in [
                    u,
                    u + 0.013 * (b - a),
                    spline.map_parameter(u - 1e-3 * (b - a)),
                ] {
                    let span = spline.span(u);
                    let full = spline.derivatives_in_span(span, u)[1];
                    let first = spline.first_derivative_in_span(span, u);
                    assert_eq!(
                        full.x.to_bits(),
                        first.x.to_bits(),
                        "degree {}",
                        spline.degree
                    );
                    assert_eq!(
                        full.y.to_bits(),
                        first.y.to_bits(),
                        "degree {}",
                        spline.degree
                    );
                }
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let splines = [
            BSpline::interpolate_open(&irregular_open(), 3).unwrap(),
            BSpline::interpolate_open(&irregular_open(), 4).unwrap(),
            BSpline::interpolate_open(&irregular_open()[..3], 3).unwrap(),
            BSpline::interpolate_closed(&irregular_closed(), 3).unwrap(),
            BSpline::interpolate_closed(&irregular_closed(), 2).unwrap(),
        ];
        for spline in &splines {
            let (a, b) = spline.domain();
            let h = 1e-5 * (b - a);
            // Stay off the knots, where the second derivative may jump.
            for u in sample(spline, 41) {
                let u = u + 0.37 * (b - a) / 41.0;
                if u + 2.0 * h > b {
                    continue;
                }
                let knots = spline.knots();
                if knots.iter().any(|&t| (t - u).abs() < 3.0 * h) {
                    continue;
                }
                let [p, d1, d2] = spline.derivatives(u);
                assert!(
                    (p - spline.point(u)).length() <= 1e-14 * scale_of(spline.control_points())
                );
                let fd1 = (spline.point(u + h) - spline.point(u - h)) / (2.0 * h);
                let fd2 = (spline.derivative(u + h) - spline.derivative(u - h)) / (2.0 * h);
                assert!(
                    (fd1 - d1).length() <= 1e-7 * d1.length().max(1.0),
                    "P' at {u}"
                );
                assert!(
                    (fd2 - d2).length() <= 1e-6 * d2.length().max(1.0),
                    "P'' at {u}"
                );
                assert_eq!(d1, spline.derivative(u));
                assert_eq!(d2, spline.second_derivative(u));
            }
        }
    }

    #[test]
    fn curvature_of_a_circle() {
        let r = 2.5;
        let ccw = BSpline::interpolate_closed(&circle(64, r, DVec2::new(1.0, 1.0)), 3).unwrap();
        let mut cw_points = circle(64, r, DVec2::new(1.0, 1.0));
        cw_points.reverse();
        let cw = BSpline::interpolate_closed(&cw_points, 3).unwrap();
        for u in sample(&ccw, 50) {
            assert!(
                (ccw.curvature(u) - 1.0 / r).abs() <= 1e-3 / r,
                "{}",
                ccw.curvature(u)
            );
        }
        for u in sample(&cw, 50) {
            assert!((cw.curvature(u) + 1.0 / r).abs() <= 1e-3 / r);
        }
    }

    #[test]
    fn arc_length_of_a_circle() {
        let r = 2.5;
        let exact = 2.0 * PI * r;
        let mut previous = f64::INFINITY;
        for n in [8, 16, 32, 64] {
            let spline =
                BSpline::interpolate_closed(&circle(n, r, DVec2::new(-3.0, 7.0)), 3).unwrap();
            let (a, b) = spline.domain();
            let length = spline.arc_length(a, b);
            assert_eq!(length, spline.length());
            let error = (length - exact).abs() / exact;
            // Fourth-order convergence of the cubic interpolant.
            assert!(
                error < previous / 10.0,
                "n {n}: error {error}, before {previous}"
            );
            previous = error;
        }
        assert!(previous < 1e-6, "error with 64 points: {previous}");
        let spline = BSpline::interpolate_closed(&circle(16, r, DVec2::ZERO), 3).unwrap();
        assert!((spline.length() - exact).abs() / exact < 1e-4);
    }

    /// Arc length by composite Simpson with many panels, for comparison.
    fn simpson_length(spline: &BSpline, u0: f64, u1: f64, panels: usize) -> f64 {
        let h = (u1 - u0) / panels as f64;
        let speed = |u: f64| spline.derivative(u).length();
        let mut sum = speed(u0) + speed(u1);
        for i in 1..panels {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * speed(u0 + h * i as f64);
        }
        sum * h / 3.0
    }

    #[test]
    fn arc_length_matches_fine_quadrature() {
        let open = BSpline::interpolate_open(&irregular_open(), 3).unwrap();
        let closed = BSpline::interpolate_closed(&irregular_closed(), 3).unwrap();
        for spline in [&open, &closed] {
            let (a, b) = spline.domain();
            // Simpson over whole knot spans is accurate to ~h^4.
            let mut reference = 0.0;
            for w in spline.knots().windows(2) {
                let (lo, hi) = (w[0].max(a), w[1].min(b));
                if lo < hi {
                    reference += simpson_length(spline, lo, hi, 2000);
                }
            }
            let length = spline.arc_length(a, b);
            assert!(
                (length - reference).abs() <= 1e-10 * reference,
                "{length} vs {reference}"
            );
            // Additive over pieces, antisymmetric.
            let m = 0.37 * a + 0.63 * b;
            let sum = spline.arc_length(a, m) + spline.arc_length(m, b);
            assert!((sum - length).abs() <= 1e-13 * length);
            assert!((spline.arc_length(b, m) + spline.arc_length(m, b)).abs() <= 1e-15 * length);
            // The chord never exceeds the arc.
            let chord = (spline.point(m) - spline.point(a)).length();
            assert!(spline.arc_length(a, m) >= chord);
        }
        // Open: clamped to the domain.
        let (a, b) = open.domain();
        assert_eq!(open.arc_length(a - 5.0, b + 5.0), open.arc_length(a, b));
        // Closed: across the seam and over several turns.
        let (a, b) = closed.domain();
        let period = b - a;
        let total = closed.length();
        let across = closed.arc_length(b - 0.1 * period, b + 0.2 * period);
        let pieces =
            closed.arc_length(b - 0.1 * period, b) + closed.arc_length(a, a + 0.2 * period);
        assert!((across - pieces).abs() <= 1e-12 * total);
        assert!((closed.arc_length(a, a + 3.0 * period) - 3.0 * total).abs() <= 1e-12 * total);
        assert!((closed.arc_length(a + 2.0 * period, a) + 2.0 * total).abs() <= 1e-12 * total);
    }

    #[test]
    fn parameter_at_arc_length_inverts_arc_length() {
        let splines = [
            BSpline::interpolate_open(&irregular_open(), 3).unwrap(),
            BSpline::interpolate_open(&irregular_open()[..3], 3).unwrap(),
            BSpline::interpolate_open(&irregular_open()[..2], 3).unwrap(),
            BSpline::interpolate_closed(&irregular_closed(), 3).unwrap(),
            BSpline::interpolate_closed(&circle(200, 1.0, DVec2::ZERO), 3).unwrap(),
        ];
        for spline in &splines {
            let (a, b) = spline.domain();
            let total = spline.length();
            for u0 in [a, 0.2 * a + 0.8 * b, 0.61 * b] {
                for i in 0..=40 {
                    let u1 = a + (b - a) * i as f64 / 40.0;
                    let s = spline.arc_length(u0, u1);
                    let back = spline.parameter_at_arc_length(u0, s);
                    assert!((back - u1).abs() <= 1e-10 * (b - a), "u1 {u1} got {back}");
                }
                for i in 0..=40 {
                    let s = total * (i as f64 / 20.0 - 1.0);
                    let u = spline.parameter_at_arc_length(u0, s);
                    let reached = spline.arc_length(u0, u);
                    if spline.is_periodic() {
                        assert!((reached - s).abs() <= 1e-12 * total, "s {s}: {reached}");
                    } else {
                        let wanted = s.clamp(-spline.arc_length(a, u0), spline.arc_length(u0, b));
                        assert!(
                            (reached - wanted).abs() <= 1e-12 * total,
                            "s {s}: {reached}"
                        );
                        assert!((a..=b).contains(&u));
                    }
                }
            }
        }
    }

    #[test]
    fn parameter_at_arc_length_spaces_points_evenly() {
        // Placing points every s along the curve gives equal arc pieces.
        let spline = BSpline::interpolate_closed(&irregular_closed(), 3).unwrap();
        let (a, _) = spline.domain();
        let count = 37;
        let step = spline.length() / count as f64;
        let mut u = a;
        for _ in 0..count {
            let next = spline.parameter_at_arc_length(u, step);
            assert!(next > u);
            assert!((spline.arc_length(u, next) - step).abs() <= 1e-12 * spline.length());
            u = next;
        }
        let (a, b) = spline.domain();
        assert!((u - b).abs() <= 1e-10 * (b - a), "{u} vs {b}");
    }

    // ---- SciPy reference curves (tests/data/bspline/make_reference.py) ----

    struct Reference {
        name: String,
        closed: bool,
        degree: usize,
        scipy_degree: usize,
        points: Vec<DVec2>,
        parameters: Vec<f64>,
        samples: Vec<[f64; 7]>,
    }

    fn read_reference(name: &str) -> Reference {
        let path = format!(
            "{}/tests/data/bspline/{name}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let number = |x: &serde_json::Value| x.as_f64().unwrap();
        Reference {
            name: v["name"].as_str().unwrap().to_string(),
            closed: v["closed"].as_bool().unwrap(),
            degree: v["degree"].as_u64().unwrap() as usize,
            scipy_degree: v["scipy_degree"].as_u64().unwrap() as usize,
            points: v["points"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| DVec2::new(number(&p[0]), number(&p[1])))
                .collect(),
            parameters: v["parameters"]
                .as_array()
                .unwrap()
                .iter()
                .map(number)
                .collect(),
            samples: v["samples"]
                .as_array()
                .unwrap()
                .iter()
                .map(|s| {
                    let row = s.as_array().unwrap();
                    assert_eq!(row.len(), 7);
                    std::array::from_fn(|i| number(&row[i]))
                })
                .collect(),
        }
    }

    fn check_reference(name: &str) {
        let reference = read_reference(name);
        assert_eq!(reference.name, name);
        let spline = if reference.closed {
            BSpline::interpolate_closed(&reference.points, reference.degree)
        } else {
            BSpline::interpolate_open(&reference.points, reference.degree)
        }
        .unwrap();
        assert_eq!(spline.degree(), reference.scipy_degree, "{name}");
        assert_eq!(spline.parameters().len(), reference.parameters.len());
        for (mine, theirs) in spline.parameters().iter().zip(&reference.parameters) {
            assert!(
                (mine - theirs).abs() <= 1e-14 * theirs.abs().max(1.0),
                "{name}: t"
            );
        }
        assert!(reference.samples.len() >= 50);
        let size = |f: &dyn Fn(&[f64; 7]) -> DVec2| {
            reference
                .samples
                .iter()
                .fold(0.0_f64, |m, s| m.max(f(s).length()))
                .max(1e-300)
        };
        let pos_scale = size(&|s| DVec2::new(s[1], s[2]));
        let d1_scale = size(&|s| DVec2::new(s[3], s[4]));
        let d2_scale = size(&|s| DVec2::new(s[5], s[6]));
        let mut worst = [0.0_f64; 3];
        for s in &reference.samples {
            let u = s[0];
            let [p, d1, d2] = spline.derivatives(u);
            let errors = [
                (p - DVec2::new(s[1], s[2])).length() / pos_scale,
                (d1 - DVec2::new(s[3], s[4])).length() / d1_scale,
                (d2 - DVec2::new(s[5], s[6])).length() / d2_scale,
            ];
            for (w, e) in worst.iter_mut().zip(errors) {
                *w = w.max(e);
            }
        }
        assert!(worst[0] <= 1e-10, "{name}: position error {}", worst[0]);
        assert!(
            worst[1] <= 1e-10,
            "{name}: first derivative error {}",
            worst[1]
        );
        // The second derivative jumps at knots; a sample on a knot may be
        // taken from either side, so it is checked off the knots only.
        for s in &reference.samples {
            let u = s[0];
            if spline
                .knots()
                .iter()
                .any(|&t| (t - u).abs() <= 1e-12 * pos_scale)
            {
                continue;
            }
            let d2 = spline.second_derivative(u);
            let e = (d2 - DVec2::new(s[5], s[6])).length() / d2_scale;
            assert!(e <= 1e-10, "{name}: second derivative error {e} at {u}");
        }
    }

    #[test]
    fn agrees_with_scipy_closed_disk_ring() {
        check_reference("closed_disk16_k3");
    }

    #[test]
    fn agrees_with_scipy_open_cubic() {
        check_reference("open7_k3");
    }

    #[test]
    fn agrees_with_scipy_open_quadratic() {
        check_reference("open3_k2");
        check_reference("open3_k3_lowered");
    }

    #[test]
    fn agrees_with_scipy_other_degrees_and_small_closed_curves() {
        for name in [
            "open8_k4",
            "open8_k5",
            "closed3_k3",
            "closed9_k3",
            "closed9_k2",
            "closed9_k5",
        ] {
            check_reference(name);
        }
    }

    #[test]
    fn disk_reference_uses_the_shared_geometry_ring() {
        // The reference is built from the shared disk.json ring; its points
        // lie on the unit circle, and the curve nearly does.
        let reference = read_reference("closed_disk16_k3");
        assert_eq!(reference.points.len(), 16);
        let spline = BSpline::interpolate_closed(&reference.points, 3).unwrap();
        for u in sample(&spline, 200) {
            assert!((spline.point(u).length() - 1.0).abs() < 1e-3);
        }
    }

    #[test]
    fn large_closed_curve_uses_the_bordered_solver() {
        // Well above DENSE_LIMIT: compare against the dense solve.
        let mut points = circle(3 * DENSE_LIMIT + 5, 1.0, DVec2::ZERO);
        for (i, p) in points.iter_mut().enumerate() {
            *p *= 1.0 + 0.2 * ((i * 7) % 5) as f64 / 5.0;
        }
        for degree in 1..=MAX_DEGREE {
            let spline = BSpline::interpolate_closed(&points, degree).unwrap();
            assert_interpolates(&spline, &points);
            let n = points.len();
            let params = chord_parameters(&points, true).unwrap();
            let knots = periodic_knots(&params, degree);
            let mut a = vec![0.0; n * n];
            for (i, &t) in params.iter().enumerate().take(n) {
                let span = find_span(&knots, degree, n + degree, spline.last_span, t);
                let values = basis_functions(&knots, degree, span, t);
                for r in 0..=degree {
                    a[i * n + (span - degree + r) % n] += values[r];
                }
            }
            let lu = DenseLu::factor(n, a).unwrap();
            let mut xs: Vec<f64> = points.iter().map(|p| p.x).collect();
            lu.solve(&mut xs);
            for (j, c) in spline.control_points().iter().enumerate() {
                assert!(
                    (c.x - xs[j % n]).abs() <= 1e-12,
                    "degree {degree}, control {j}"
                );
            }
        }
    }

    // ---- errors and garbage input ----

    #[test]
    fn every_error_variant() {
        let p = |x: f64, y: f64| DVec2::new(x, y);
        assert_eq!(
            BSpline::interpolate_open(&[], 3),
            Err(SplineError::TooFewPoints { needed: 2, got: 0 })
        );
        assert_eq!(
            BSpline::interpolate_open(&[p(1.0, 1.0)], 3),
            Err(SplineError::TooFewPoints { needed: 2, got: 1 })
        );
        assert_eq!(
            BSpline::interpolate_closed(&[p(0.0, 0.0), p(1.0, 0.0)], 3),
            Err(SplineError::TooFewPoints { needed: 3, got: 2 })
        );
        assert_eq!(
            BSpline::interpolate_open(&[p(0.0, 0.0), p(1.0, 0.0), p(1.0, 0.0), p(2.0, 0.0)], 3),
            Err(SplineError::CoincidentPoints {
                first: 1,
                second: 2
            })
        );
        // The first point repeated at the end of a closed curve.
        assert_eq!(
            BSpline::interpolate_closed(&[p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 0.0)], 3),
            Err(SplineError::CoincidentPoints {
                first: 3,
                second: 0
            })
        );
        // A chord too small to move the running parameter.
        assert_eq!(
            BSpline::interpolate_open(&[p(0.0, 0.0), p(1e6, 0.0), p(1e6 + 1e-11, 0.0)], 3),
            Err(SplineError::CoincidentPoints {
                first: 1,
                second: 2
            })
        );
        assert_eq!(
            BSpline::interpolate_open(&[p(0.0, 0.0), p(f64::NAN, 0.0), p(2.0, 0.0)], 3),
            Err(SplineError::NonFinite { index: 1 })
        );
        assert_eq!(
            BSpline::interpolate_closed(&[p(0.0, 0.0), p(1.0, 0.0), p(0.0, f64::INFINITY)], 3),
            Err(SplineError::NonFinite { index: 2 })
        );
        assert_eq!(
            BSpline::interpolate_open(&[p(-f64::MAX, 0.0), p(f64::MAX, 0.0)], 1),
            Err(SplineError::NonFinite { index: 1 })
        );
        assert_eq!(
            BSpline::interpolate_open(&[p(0.0, 0.0), p(1.0, 0.0)], 0),
            Err(SplineError::UnsupportedDegree { degree: 0 })
        );
        assert_eq!(
            BSpline::interpolate_closed(&circle(5, 1.0, DVec2::ZERO), MAX_DEGREE + 1),
            Err(SplineError::UnsupportedDegree {
                degree: MAX_DEGREE + 1
            })
        );
        // Chords 1 and 1e-14: the collocation matrix is numerically singular.
        let uneven = [
            p(0.0, 0.0),
            p(1.0, 0.0),
            p(1.0, 1e-14),
            p(2.0, 1.0),
            p(3.0, 0.0),
        ];
        assert_eq!(
            BSpline::interpolate_open(&uneven, 3),
            Err(SplineError::Singular)
        );
        // Messages name the place.
        let message = SplineError::CoincidentPoints {
            first: 3,
            second: 0,
        }
        .to_string();
        assert!(message.contains('3') && message.contains('0'));
    }

    #[test]
    fn singular_band_and_dense_systems_are_reported() {
        let band = Banded::new(3, 1, 1);
        assert!(matches!(band.factor(), Err(SplineError::Singular)));
        let mut band = Banded::new(2, 1, 1);
        for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            assert!(band.add(i, j, 1.0));
        }
        assert!(matches!(band.factor(), Err(SplineError::Singular)));
        assert!(DenseLu::factor(2, vec![1.0, 2.0, 2.0, 4.0]).is_err());
        assert!(DenseLu::factor(2, vec![f64::NAN, 0.0, 0.0, 1.0]).is_err());
    }

    /// Small deterministic generator (xorshift64*) for the garbage test.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }

        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }

        fn uniform(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 10.0 - 5.0
        }

        fn garbage(&mut self) -> f64 {
            match self.below(12) {
                0 => f64::NAN,
                1 => f64::INFINITY,
                2 => -f64::INFINITY,
                3 => f64::MAX * if self.below(2) == 0 { 1.0 } else { -1.0 },
                4 => f64::MIN_POSITIVE * self.below(4) as f64,
                5 => 1e-300 * self.below(3) as f64,
                6 => 0.0,
                7 => self.below(3) as f64,
                8 => 1e150 * (self.below(5) as f64 - 2.0),
                _ => self.uniform(),
            }
        }
    }

    #[test]
    fn garbage_input_never_panics() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut built = 0;
        for _ in 0..3000 {
            let n = rng.below(12) as usize;
            let wild = rng.below(3) == 0;
            let mut points: Vec<DVec2> = Vec::with_capacity(n);
            for _ in 0..n {
                let p = match (wild, points.last()) {
                    (_, Some(&last)) if rng.below(10) == 0 => last,
                    (true, _) => DVec2::new(rng.garbage(), rng.garbage()),
                    (false, _) => DVec2::new(rng.uniform(), rng.uniform()),
                };
                points.push(p);
            }
            let degree = rng.below(10) as usize;
            let results = [
                BSpline::interpolate_open(&points, degree),
                BSpline::interpolate_closed(&points, degree),
            ];
            for spline in results.iter().flatten() {
                built += 1;
                let (a, b) = spline.domain();
                assert!(a <= b);
                for u in [
                    a,
                    b,
                    0.5 * (a + b),
                    rng.garbage(),
                    f64::NAN,
                    f64::INFINITY,
                    -1e300,
                ] {
                    let _ = spline.point(u);
                    let _ = spline.derivatives(u);
                    let _ = spline.curvature(u);
                    let _ = spline.arc_length(a, u);
                    let _ = spline.parameter_at_arc_length(u, rng.garbage());
                    let _ = spline.parameter_at_arc_length(a, spline.length() * 0.3);
                }
                // A spline that was built interpolates its points.
                for (i, p) in points.iter().enumerate() {
                    let q = spline.point(spline.parameters()[i]);
                    let scale = scale_of(&points).max(1.0);
                    assert!(
                        (q - *p).length() <= 1e-6 * scale
                            || !q.is_finite()
                            || !spline.length().is_finite()
                    );
                }
            }
        }
        assert!(built > 1000, "only {built} splines built");
    }
}
