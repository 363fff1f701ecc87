//! Boundary points that match the spacing: each edge (straight or a piece
//! of a curve) gets the whole number of pieces nearest to its length in the
//! spacing metric, n = round(integral of ds / h(s)), and its points sit at
//! equal steps of that integral, so every piece is as close to its local
//! spacing as a whole number of pieces allows. Recursive halving (eq. (5),
//! eq. (6)) can only give pieces of L / 2^k, between 1 and 2 times the
//! spacing.
//!
//! The spacing h(s) along an edge is the one eq. (6) gives at every point:
//! linear in the distance along the edge between the spacings of its ends,
//! capped by the curvature option on curves. Without the cap the integral
//! and its inverse have a closed form; with it they are summed over a fine
//! sampling of the edge.

/// Most samples the capped integral takes per edge.
const MAX_SAMPLES: usize = 1 << 16;

/// Fewest samples the capped integral takes per edge.
const MIN_SAMPLES: usize = 64;

/// The distances from the edge's first end (in [0, length]) and the
/// spacings of the points strictly inside an edge of `length` whose ends
/// have spacings `h0` and `h1`; `cap(s)` bounds the spacing at distance `s`
/// (`None`: no cap). `None` when more than `max_points` points would be
/// needed, or the figures are not finite.
pub(super) fn equidistribute(
    length: f64,
    h0: f64,
    h1: f64,
    cap: Option<&dyn Fn(f64) -> f64>,
    max_points: usize,
) -> Option<Vec<(f64, f64)>> {
    if !(length.is_finite() && length > 0.0 && h0 > 0.0 && h1 > 0.0) {
        return Some(Vec::new());
    }
    let linear = |s: f64| h0 + (h1 - h0) * (s / length);
    match cap {
        None => {
            // integral_0^s ds / h = (L / dh) ln(h(s) / h0), or s / h0 when dh = 0.
            let dh = h1 - h0;
            let flat = dh.abs() <= 1e-12 * h0.max(h1);
            let total = if flat {
                length / h0
            } else {
                length / dh * (h1 / h0).ln()
            };
            let pieces = pieces_for(total, max_points)?;
            Some(
                (1..pieces)
                    .map(|k| {
                        // Positions from the piece count and the ratio of
                        // the end spacings alone, so that a geometry and the
                        // same geometry scaled (whose spacings round a little
                        // differently) get the same points.
                        let fraction = k as f64 / pieces as f64;
                        let s = if flat {
                            length * fraction
                        } else {
                            let ratio = h1 / h0;
                            length * (ratio.powf(fraction) - 1.0) / (ratio - 1.0)
                        };
                        let s = s.clamp(0.0, length);
                        (s, linear(s))
                    })
                    .collect(),
            )
        }
        Some(cap) => {
            // Where the cap binds at no sample the closed form is used, so
            // that an edge the cap does not reach keeps exactly the points
            // it has without one.
            let binds = std::cell::Cell::new(false);
            let h = |s: f64| {
                let (l, c) = (linear(s), cap(s));
                if c < l {
                    binds.set(true);
                }
                l.min(c)
            };
            // Samples half the local spacing apart (bounded either way);
            // between two samples h is taken as linear, and 1 / h is
            // integrated exactly there, so that a spacing that grows by
            // orders of magnitude within one sample step still gives pieces
            // that grow with it (geometrically), not a run of equal ones.
            let (min_step, max_step) = (length / MAX_SAMPLES as f64, length / MIN_SAMPLES as f64);
            let mut at_s = vec![0.0];
            let mut at_h = vec![h(0.0)];
            let mut cumulative = vec![0.0];
            let mut s = 0.0;
            while s < length && at_s.len() <= MAX_SAMPLES {
                let previous = at_h[at_h.len() - 1];
                let step = (0.5 * previous).clamp(min_step, max_step);
                s = (s + step).min(length);
                let here = h(s);
                let last = cumulative[cumulative.len() - 1];
                let ds = s - at_s[at_s.len() - 1];
                cumulative.push(last + linear_integral(ds, previous, here));
                at_s.push(s);
                at_h.push(here);
            }
            let samples = at_s.len() - 1;
            if !binds.get() {
                return equidistribute(length, h0, h1, None, max_points);
            }
            let total = cumulative[samples];
            let pieces = pieces_for(total, max_points)?;
            let mut out = Vec::with_capacity(pieces.saturating_sub(1));
            let mut at = 0usize;
            for k in 1..pieces {
                let t = total * k as f64 / pieces as f64;
                while at + 1 < samples && cumulative[at + 1] < t {
                    at += 1;
                }
                let ds = at_s[at + 1] - at_s[at];
                let offset = linear_inverse(t - cumulative[at], ds, at_h[at], at_h[at + 1]);
                let s = (at_s[at] + offset).clamp(0.0, length);
                out.push((s, h(s)));
            }
            Some(out)
        }
    }
}

/// The integral of 1 / h over a step of length `ds` along which h is
/// linear from `ha` to `hb`.
fn linear_integral(ds: f64, ha: f64, hb: f64) -> f64 {
    let dh = hb - ha;
    if dh.abs() <= 1e-9 * ha.max(hb) {
        ds * 2.0 / (ha + hb)
    } else {
        ds / dh * (hb / ha).ln()
    }
}

/// The distance into such a step at which the integral of 1 / h reaches
/// `g` (in [0, the step's integral]).
fn linear_inverse(g: f64, ds: f64, ha: f64, hb: f64) -> f64 {
    let dh = hb - ha;
    if dh.abs() <= 1e-9 * ha.max(hb) {
        (g * 0.5 * (ha + hb)).clamp(0.0, ds)
    } else {
        let k = dh / ds;
        (ha * (g * k).exp_m1() / k).clamp(0.0, ds)
    }
}

/// Half-way cases within this relative distance of a tie round down, so
/// that the rounding of coordinates (a geometry translated to UTM
/// coordinates, a change of frame) cannot flip the number of pieces of an
/// edge whose length is an odd multiple of half its spacing.
const TIE_MARGIN: f64 = 1e-7;

/// The whole number of pieces nearest to `total` (at least 1; ties and
/// near-ties round down), or `None` when the points it needs exceed
/// `max_points` or `total` is not finite.
fn pieces_for(total: f64, max_points: usize) -> Option<usize> {
    if !total.is_finite() {
        return None;
    }
    let pieces = (total * (1.0 - TIE_MARGIN)).round().max(1.0);
    if pieces - 1.0 > max_points as f64 {
        return None;
    }
    Some(pieces as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_spacing_gives_equal_pieces_of_about_the_spacing() {
        // Length 2, spacing 0.15: 13.33 -> 13 pieces of 0.1538 (halving: 0.25).
        let points = equidistribute(2.0, 0.15, 0.15, None, 1000).unwrap();
        assert_eq!(points.len(), 12);
        let mut last = 0.0;
        for &(s, h) in points.iter().chain(std::iter::once(&(2.0, 0.15))) {
            assert!((s - last - 2.0 / 13.0).abs() < 1e-12, "{s} {last}");
            assert_eq!(h, 0.15);
            last = s;
        }
    }

    #[test]
    fn graded_spacing_gives_pieces_that_follow_it() {
        let (length, h0, h1) = (1.0, 0.01, 0.1);
        let points = equidistribute(length, h0, h1, None, 10_000).unwrap();
        let total = length / (h1 - h0) * (h1 / h0).ln();
        assert_eq!(points.len() + 1, total.round() as usize);
        let mut ends = vec![(0.0, h0)];
        ends.extend(points.iter().copied());
        ends.push((length, h1));
        for w in ends.windows(2) {
            let piece = w[1].0 - w[0].0;
            let mid = 0.5 * (w[0].1 + w[1].1);
            let ratio = piece / mid;
            assert!(
                (0.9..1.1).contains(&ratio),
                "piece {piece} vs spacing {mid}"
            );
        }
    }

    #[test]
    fn half_way_lengths_round_down_whatever_the_rounding() {
        for length in [0.9 * (1.0 - 1e-12), 0.9, 0.9 * (1.0 + 1e-12)] {
            assert_eq!(
                equidistribute(length, 0.2, 0.2, None, 100).unwrap().len(),
                3
            );
        }
        assert_eq!(equidistribute(0.91, 0.2, 0.2, None, 100).unwrap().len(), 4);
    }

    #[test]
    fn short_edges_stay_one_piece_and_budgets_hold() {
        assert!(equidistribute(0.1, 1.0, 1.0, None, 10).unwrap().is_empty());
        assert!(equidistribute(1.0, 1e-9, 1e-9, None, 1000).is_none());
        assert!(equidistribute(1.0, 1e-300, 1.0, None, usize::MAX).is_some());
        assert!(equidistribute(f64::NAN, 1.0, 1.0, None, 10)
            .unwrap()
            .is_empty());
    }

    #[test]
    fn a_cap_refines_where_it_bites() {
        let cap = |s: f64| if s < 0.5 { 0.01 } else { f64::INFINITY };
        let points = equidistribute(1.0, 0.1, 0.1, Some(&cap), 10_000).unwrap();
        let below = points.iter().filter(|p| p.0 < 0.5).count();
        let above = points.len() - below;
        assert!((45..=55).contains(&below), "{below}");
        assert!((3..=7).contains(&above), "{above}");
        // The sampled integral matches the closed form without a cap.
        let none = |_s: f64| f64::INFINITY;
        let sampled = equidistribute(1.0, 0.01, 0.1, Some(&none), 10_000).unwrap();
        let exact = equidistribute(1.0, 0.01, 0.1, None, 10_000).unwrap();
        assert_eq!(sampled.len(), exact.len());
        for (a, b) in sampled.iter().zip(&exact) {
            assert!((a.0 - b.0).abs() < 1e-4, "{a:?} {b:?}");
        }
    }
}
