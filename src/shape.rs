//! The shape of one triangle: angles, radius ratio and signed area, shared
//! by the removal modes (eq. (9)) and the quality report, so both judge a
//! triangle by the same numbers.

use glam::DVec2;

use crate::predicates::{orient2d_value, unit_scale};

/// Quality of one triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleQuality {
    /// Smallest interior angle, degrees, in [0, 60]; 0 for a degenerate triangle.
    pub min_angle_deg: f64,
    /// Largest interior angle, degrees, in [60, 180]; 180 for a degenerate triangle.
    pub max_angle_deg: f64,
    /// Normalised radius ratio q = 2 r_in / R_circ, in [0, 1]: 1 for an
    /// equilateral triangle, 0 for a degenerate one.
    pub radius_ratio: f64,
    /// Signed area: positive when the corners run counter-clockwise, negative
    /// when clockwise, exactly 0 when collinear (0 also when not finite).
    pub area: f64,
}

impl TriangleQuality {
    /// The worst value of every measure: what a degenerate triangle reports.
    pub const DEGENERATE: TriangleQuality = TriangleQuality {
        min_angle_deg: 0.0,
        max_angle_deg: 180.0,
        radius_ratio: 0.0,
        area: 0.0,
    };

    /// True when the triangle has no usable shape: collinear corners or a
    /// non-finite one (radius ratio 0). A clockwise triangle with non-zero
    /// area is not degenerate: its shape measures are those of its mirror
    /// image and its `area` is negative. (A tiny triangle whose area
    /// underflows in the user's units keeps its shape and is not degenerate.)
    pub fn is_degenerate(&self) -> bool {
        self.radius_ratio == 0.0
    }
}

/// Quality of the triangle (a, b, c) given by its corner coordinates.
///
/// The angles are `atan2(|2A|, dot)` at each corner with the same exact-sign
/// 2A for all three, which is accurate for needle and cap triangles alike
/// (unlike `acos` of a cosine) and makes the three angles sum to 180 up to
/// rounding. The radius ratio uses 2 r/R = 16 A^2 / (perimeter * l0 l1 l2).
pub fn triangle_quality(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> TriangleQuality {
    let (pa, pb, pc) = (DVec2::from(a), DVec2::from(b), DVec2::from(c));
    if !(pa.is_finite() && pb.is_finite() && pc.is_finite()) {
        return TriangleQuality::DEGENERATE;
    }
    // Measured on the corners times a power of two that brings the largest
    // coordinate to order one (exact): the products of the angles and the
    // radius ratio neither underflow for a mesh at 1e-250 nor overflow at
    // 1e250. The area is scaled back at the end.
    let largest = pa.abs().max(pb.abs()).max(pc.abs()).max_element();
    let scale = unit_scale(largest);
    let (pa, pb, pc) = (pa * scale, pb * scale, pc * scale);
    // Exact sign; magnitude accurate to rounding of the (local) differences.
    let twice_area = orient2d_value(pa, pb, pc);
    if twice_area == 0.0 || !twice_area.is_finite() {
        return TriangleQuality::DEGENERATE;
    }
    let abs2 = twice_area.abs();
    let (ab, bc, ca) = (pb - pa, pc - pb, pa - pc);
    // Angle at each corner between its two outgoing edge vectors.
    let angle = |u: DVec2, v: DVec2| abs2.atan2(u.dot(v)).to_degrees();
    let angles = [angle(ab, -ca), angle(bc, -ab), angle(ca, -bc)];
    let min_angle_deg = angles.iter().copied().fold(f64::INFINITY, f64::min);
    let max_angle_deg = angles.iter().copied().fold(0.0, f64::max);
    let (l0, l1, l2) = (ab.length(), bc.length(), ca.length());
    // Scale-free form: divide every length by the longest side first, so the
    // fourth powers neither overflow nor underflow for tiny or huge triangles.
    let longest = l0.max(l1).max(l2);
    let (u0, u1, u2) = (l0 / longest, l1 / longest, l2 / longest);
    let area_unit = abs2 / longest / longest;
    // 16 A^2 = 4 (2A)^2.
    let mut radius_ratio = 4.0 * area_unit * area_unit / ((u0 + u1 + u2) * u0 * u1 * u2);
    if !radius_ratio.is_finite() {
        // Only reachable when a side length overflows (coordinates ~1e308).
        return TriangleQuality {
            area: 0.5 * twice_area / scale / scale,
            ..TriangleQuality::DEGENERATE
        };
    }
    // Rounding can push an equilateral triangle a hair above 1.
    radius_ratio = radius_ratio.min(1.0);
    TriangleQuality {
        min_angle_deg,
        max_angle_deg,
        radius_ratio,
        area: 0.5 * twice_area / scale / scale,
    }
}

/// Smallest interior angle of triangle (a, b, c), in degrees: the measure
/// eq. (9) ranks removal modes by; 0 for a degenerate triangle.
#[inline]
pub fn min_angle_deg(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    triangle_quality(a.to_array(), b.to_array(), c.to_array()).min_angle_deg
}

/// The sine of the smallest angle and the radius ratio 2 r / R of the
/// triangle (a, b, c), in plain floating point: the cheap form of
/// [`triangle_quality`] for the inner loop of smoothing, whose caller has
/// already checked the orientation exactly. The smallest angle lies opposite
/// the shortest side, and its sine is 2A over the product of the other two.
#[inline]
pub fn sine_min_angle_and_radius_ratio(a: DVec2, b: DVec2, c: DVec2) -> (f64, f64) {
    let (ab, bc, ca) = (b - a, c - b, a - c);
    let twice_area = ab.perp_dot(-ca).abs();
    let (l0, l1, l2) = (ab.length(), bc.length(), ca.length());
    let product = l0 * l1 * l2;
    let shortest = l0.min(l1).min(l2);
    let sine = (twice_area * shortest / product).min(1.0);
    let ratio = (4.0 * twice_area * twice_area / ((l0 + l1 + l2) * product)).min(1.0);
    (sine, ratio)
}
