//! The broad phase every pairwise test of validation shares: one sweep over
//! boxes sorted along the longer side of their common bounding box, with an
//! active list of the boxes that still reach the sweep position.

use glam::DVec2;
use std::ops::ControlFlow;

/// Calls `visit(earlier, later)` for every pair of closed boxes `(min, max)`
/// that overlap or touch, `earlier` being the box met first by the sweep.
/// The sweep runs along x, or along y when the boxes together are taller
/// than wide: along the short side a thin strip keeps every box active at
/// once and the sweep turns quadratic (a strip of 100k edges along y). The
/// order of the visits is fixed by the boxes and their positions alone, so
/// the first pair a caller stops at is the same on every run.
pub(super) fn overlapping_boxes<B>(
    boxes: &[(DVec2, DVec2)],
    mut visit: impl FnMut(usize, usize) -> ControlFlow<B>,
) -> ControlFlow<B> {
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    for (min, max) in boxes {
        lo = lo.min(*min);
        hi = hi.max(*max);
    }
    let along_y = hi.y - lo.y > hi.x - lo.x;
    // (sweep axis, cross axis) of a point.
    let axes = |p: DVec2| if along_y { (p.y, p.x) } else { (p.x, p.y) };
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by(|&a, &b| {
        axes(boxes[a].0)
            .0
            .total_cmp(&axes(boxes[b].0).0)
            .then(a.cmp(&b))
    });
    let mut active: Vec<usize> = Vec::new();
    for &current in &order {
        let (current_min, current_max) = (axes(boxes[current].0), axes(boxes[current].1));
        active.retain(|&a| axes(boxes[a].1).0 >= current_min.0);
        for &other in &active {
            let (other_min, other_max) = (axes(boxes[other].0), axes(boxes[other].1));
            if other_max.1 < current_min.1 || other_min.1 > current_max.1 {
                continue;
            }
            visit(other, current)?;
        }
        active.push(current);
    }
    ControlFlow::Continue(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(boxes: &[(DVec2, DVec2)]) -> Vec<(usize, usize)> {
        let mut found = Vec::new();
        let _ = overlapping_boxes::<()>(boxes, |a, b| {
            found.push((a.min(b), a.max(b)));
            ControlFlow::Continue(())
        });
        found.sort_unstable();
        found
    }

    #[test]
    fn finds_exactly_the_overlapping_and_touching_pairs_on_either_axis() {
        let unit = |x: f64, y: f64| (DVec2::new(x, y), DVec2::new(x + 1.0, y + 1.0));
        // Wide: along x. Box 0 touches 1 at x = 1, 2 overlaps 1, 3 is apart.
        let wide = [
            unit(0.0, 0.0),
            unit(1.0, 0.5),
            unit(1.5, 0.0),
            unit(5.0, 0.0),
        ];
        assert_eq!(pairs(&wide), vec![(0, 1), (1, 2)]);
        // The same boxes transposed: along y, same pairs.
        let tall: Vec<_> = wide
            .iter()
            .map(|(a, b)| (DVec2::new(a.y, a.x), DVec2::new(b.y, b.x)))
            .collect();
        assert_eq!(pairs(&tall), vec![(0, 1), (1, 2)]);
    }
}
