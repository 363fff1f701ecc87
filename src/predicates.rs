//! Exact geometric predicates (the `robust` crate's adaptive-precision
//! orient2d and incircle) returning enums, and the local coordinate frame.
//!
//! All meshing runs in a local frame ([`LocalFrame`]): coordinates minus the
//! centre of the input's bounding box, divided by the box's size and rounded
//! to a fine grid. UTM-sized coordinates (x ~ 5e5, y ~ 4e6) keep their
//! full precision in the differences the predicates and the spacing
//! arithmetic take, and a geometry of size 1e-250 or 1e250 is meshed as the
//! same geometry of size 1 (the predicates' products never overflow or
//! underflow).

use glam::DVec2;

/// The turn from a to b to c.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orientation {
    /// c lies to the left of the directed line a->b (a, b, c turn counter-clockwise).
    CounterClockwise,
    /// c lies to the right of a->b.
    Clockwise,
    /// a, b and c are on one line (exactly).
    Collinear,
}

/// Where d lies with respect to the circle through a, b, c.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CircleSide {
    /// Strictly inside the circumcircle.
    Inside,
    /// Exactly on it.
    On,
    /// Strictly outside.
    Outside,
}

#[inline]
fn coord(p: DVec2) -> robust::Coord<f64> {
    robust::Coord { x: p.x, y: p.y }
}

/// Twice the signed area of (a, b, c), computed exactly in sign: positive for
/// counter-clockwise, negative for clockwise, zero exactly when collinear.
#[inline]
pub fn orient2d_value(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    robust::orient2d(coord(a), coord(b), coord(c))
}

/// Exact orientation of (a, b, c).
#[inline]
pub fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> Orientation {
    let v = orient2d_value(a, b, c);
    if v > 0.0 {
        Orientation::CounterClockwise
    } else if v < 0.0 {
        Orientation::Clockwise
    } else {
        Orientation::Collinear
    }
}

/// Exact position of `d` against the circumcircle of the counter-clockwise
/// triangle (a, b, c).
#[inline]
pub fn incircle(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> CircleSide {
    let v = robust::incircle(coord(a), coord(b), coord(c), coord(d));
    if v > 0.0 {
        CircleSide::Inside
    } else if v < 0.0 {
        CircleSide::Outside
    } else {
        CircleSide::On
    }
}

/// `2^exponent` for `exponent` in [-1022, 1023] (a normal double), built
/// from its bits so that it is exact.
#[inline]
pub fn power_of_two(exponent: i32) -> f64 {
    let e = exponent.clamp(-1022, 1023);
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// The exponent `e` with `2^e <= x < 2^(e+1)` for a positive finite `x`
/// (subnormal `x` give -1023, below every normal double).
#[inline]
pub fn binary_exponent(x: f64) -> i32 {
    ((x.abs().to_bits() >> 52) & 0x7ff) as i32 - 1023
}

/// The power of two `s` that brings a half-extent `half` into [0.25, 0.5):
/// the geometry then fits in [-0.5, 0.5]^2 after centring, with room for the
/// bounding rectangle (III.B) within the unit box [-1, 1]^2.
#[inline]
pub fn unit_scale(half: f64) -> f64 {
    if !(half.is_finite() && half > 0.0) {
        return 1.0;
    }
    power_of_two(-binary_exponent(half) - 2)
}

/// Local coordinates are rounded to multiples of `2^-GRID_BITS` (the local
/// box is [-0.5, 0.5]^2; see [`LocalFrame`]).
pub const GRID_BITS: i32 = 48;

/// The change between the user's frame and the local meshing frame:
/// `local = round((user - origin) / length)`, rounded to the grid of
/// [`GRID_BITS`].
///
/// The origin is the centre of the bounding box, so UTM-sized coordinates
/// keep their precision in the differences; dividing by `length` (the larger
/// side of the box) brings the box onto [-0.5, 0.5]^2 whatever its size
/// (1e-250 or 1e250), so that the exact predicates never overflow or
/// underflow and every length the mesher computes is of order one.
///
/// The rounding to a grid of 2^-48 of the box makes the local coordinates
/// independent of the scale the user chose: the same geometry given in
/// metres or in kilometres (or at 10^k for any k) has input coordinates that
/// differ from an exact scaled copy in their last bits, and those last bits
/// would break the exact ties (cocircular points, centroids on a symmetry
/// line) of a symmetric layout differently at every scale. On the grid they
/// are the same numbers, so the mesh is the same. Features smaller than
/// 2^-48 of the box (about 3.6e-15) are below the frame's resolution; the
/// mesher refuses geometries that have them (input points that meet or a
/// ring that flattens in the local frame).
///
/// The output is made in the user's frame times [`LocalFrame::user_scale`],
/// a power of two: multiplying by it is exact, so the last Delaunay flips and
/// the orientation check there are those of the user's coordinates, safe
/// from overflow and underflow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    /// The origin of the local frame, in user coordinates.
    pub origin: DVec2,
    /// The user length of one local unit: the larger side of the box.
    pub length: f64,
    /// Local lengths per user length: `1 / length` (rounded).
    pub scale: f64,
    /// A power of two that brings the box's user coordinates to order one.
    pub user_scale: f64,
}

/// Significant bits a local spacing keeps (see [`LocalFrame::length_to_local`]).
pub const SPACING_BITS: u32 = 40;

/// A finite positive `x` rounded to its nearest value with `bits`
/// significant bits (ties away from zero); anything else unchanged.
#[inline]
fn round_significand(x: f64, bits: u32) -> f64 {
    if !(x.is_finite() && x > 0.0) || bits >= 52 {
        return x;
    }
    let drop = 52 - bits;
    let raw = x.to_bits();
    let rounded = (raw + (1u64 << (drop - 1))) & !((1u64 << drop) - 1);
    f64::from_bits(rounded)
}

/// `x` rounded to a multiple of 2^-[`GRID_BITS`] (exact operations only).
#[inline]
fn to_grid(x: f64) -> f64 {
    (x * power_of_two(GRID_BITS)).round() * power_of_two(-GRID_BITS)
}

impl LocalFrame {
    /// The frame centred on the bounding box [min, max], with the box's
    /// larger side as unit length.
    pub fn centred(min: [f64; 2], max: [f64; 2]) -> Self {
        // Halves first: min + max may overflow near f64::MAX.
        let origin = DVec2::new(0.5 * min[0] + 0.5 * max[0], 0.5 * min[1] + 0.5 * max[1]);
        let half = (0.5 * max[0] - 0.5 * min[0]).max(0.5 * max[1] - 0.5 * min[1]);
        let length = if half.is_finite() && half > 0.0 && 2.0 * half <= f64::MAX {
            2.0 * half
        } else {
            1.0
        };
        let largest = min.iter().chain(&max).fold(0.0f64, |m, &c| m.max(c.abs()));
        Self {
            origin,
            length,
            scale: 1.0 / length,
            user_scale: unit_scale(largest.max(half)),
        }
    }

    /// User coordinates to local ones.
    #[inline]
    pub fn to_local(&self, x: f64, y: f64) -> DVec2 {
        DVec2::new(
            to_grid((x - self.origin.x) / self.length),
            to_grid((y - self.origin.y) / self.length),
        )
    }

    /// Local coordinates back to user ones.
    #[inline]
    pub fn to_user(&self, p: DVec2) -> [f64; 2] {
        [
            p.x * self.length + self.origin.x,
            p.y * self.length + self.origin.y,
        ]
    }

    /// A user length (a point spacing) in local units, rounded to
    /// [`SPACING_BITS`] significant bits: the same spacing given at another
    /// scale (so off by an ulp or two after the division) comes out the
    /// same, as coordinates do on their grid.
    #[inline]
    pub fn length_to_local(&self, length: f64) -> f64 {
        round_significand(length / self.length, SPACING_BITS)
    }

    /// A local length back in user units.
    #[inline]
    pub fn length_to_user(&self, length: f64) -> f64 {
        length * self.length
    }

    /// How far, in local units, a node may move when the mesh goes to the
    /// user's frame: a cell of the local grid (an input point gets its
    /// exact coordinates back, up to half a cell away) plus the rounding of [`LocalFrame::to_user`]
    /// (a product and a sum, an ulp of the largest user coordinate each).
    /// Far from the origin (UTM coordinates, a box of a few hundred units
    /// at 3e5) the user's doubles are the coarser: an ulp of 3e5 is about
    /// 80 cells of a 200-unit box.
    pub fn resolution(&self) -> f64 {
        let cell = power_of_two(-GRID_BITS);
        let largest = self.origin.x.abs().max(self.origin.y.abs()) + self.length;
        if !(largest.is_finite() && self.length > 0.0) {
            return cell;
        }
        let ulp = power_of_two(binary_exponent(largest) - 52);
        let user = 2.0 * ulp / self.length;
        if user.is_finite() {
            cell + user
        } else {
            cell
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_signs() {
        let a = DVec2::new(0.0, 0.0);
        let b = DVec2::new(1.0, 0.0);
        assert_eq!(
            orient2d(a, b, DVec2::new(0.0, 1.0)),
            Orientation::CounterClockwise
        );
        assert_eq!(
            orient2d(a, b, DVec2::new(0.0, -1.0)),
            Orientation::Clockwise
        );
        assert_eq!(orient2d(a, b, DVec2::new(7.0, 0.0)), Orientation::Collinear);
    }

    #[test]
    fn incircle_cocircular_square() {
        let a = DVec2::new(0.0, 0.0);
        let b = DVec2::new(1.0, 0.0);
        let c = DVec2::new(1.0, 1.0);
        assert_eq!(incircle(a, b, c, DVec2::new(0.0, 1.0)), CircleSide::On);
        assert_eq!(incircle(a, b, c, DVec2::new(0.5, 0.5)), CircleSide::Inside);
        assert_eq!(incircle(a, b, c, DVec2::new(3.0, 3.0)), CircleSide::Outside);
    }

    #[test]
    fn local_frame_round_trip() {
        let f = LocalFrame::centred([5e5, 4.2e6], [5.12e5, 4.208e6]);
        let p = f.to_local(503_000.25, 4_202_000.5);
        assert_eq!(f.to_user(p), [503_000.25, 4_202_000.5]);
    }

    #[test]
    fn local_frame_fits_the_unit_box_at_any_scale() {
        for k in [-250, -80, 0, 80, 250] {
            let size = 10f64.powi(k);
            let f = LocalFrame::centred([0.0, 0.0], [8.0 * size, 3.0 * size]);
            assert_eq!(f.user_scale.to_bits() & ((1u64 << 52) - 1), 0, "{k}");
            let corner = f.to_local(8.0 * size, 3.0 * size);
            assert_eq!(corner, DVec2::new(0.5, 0.1875), "{k}");
            // A spacing keeps SPACING_BITS significant bits in the frame.
            let back = f.length_to_user(f.length_to_local(0.05 * size));
            assert!((back - 0.05 * size).abs() <= 2f64.powi(-40) * back, "{k}");
            let ulp_off = f64::from_bits((0.05 * size).to_bits() + 1);
            assert_eq!(f.length_to_local(ulp_off), f.length_to_local(0.05 * size));
        }
        assert_eq!(power_of_two(-3), 0.125);
        assert_eq!(binary_exponent(0.75), -1);
        assert_eq!(unit_scale(1.0), 0.25);
    }
}
