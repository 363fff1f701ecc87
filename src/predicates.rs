//! Exact geometric predicates (the `robust` crate's adaptive-precision
//! orient2d and incircle) returning enums, and the local coordinate frame.
//!
//! All meshing runs in a local frame: coordinates minus the centre of the
//! input's bounding box. UTM-sized coordinates (x ~ 5e5, y ~ 4e6) keep their
//! full precision in the differences the predicates and the spacing
//! arithmetic take.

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

/// Translation between the user's frame and the local meshing frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    /// The origin of the local frame, in user coordinates.
    pub origin: DVec2,
}

impl LocalFrame {
    /// The frame centred on the bounding box [min, max].
    pub fn centred(min: [f64; 2], max: [f64; 2]) -> Self {
        Self {
            origin: DVec2::new(0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])),
        }
    }

    /// User coordinates to local ones.
    #[inline]
    pub fn to_local(&self, x: f64, y: f64) -> DVec2 {
        DVec2::new(x - self.origin.x, y - self.origin.y)
    }

    /// Local coordinates back to user ones.
    #[inline]
    pub fn to_user(&self, p: DVec2) -> [f64; 2] {
        [p.x + self.origin.x, p.y + self.origin.y]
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
}
