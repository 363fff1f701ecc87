//! Geometries drawn the way people draw them, where a mesher's spacing
//! field and angle guarantee are put to the test: a graded airfoil hole in
//! a channel, a letter with input points closer than the spacing, a comb of
//! slits narrower than the spacing, a spike with a spacing ratio of 1000,
//! and layers meeting at small angles.

use psmesh::Geometry;

/// A named awkward case.
pub struct Case {
    pub name: &'static str,
    pub geometry: Geometry,
}

/// Every awkward case.
pub fn all() -> Vec<Case> {
    vec![
        Case {
            name: "naca0012_channel",
            geometry: naca_channel(),
        },
        Case {
            name: "letter_a",
            geometry: letter_a(),
        },
        Case {
            name: "comb",
            geometry: comb(),
        },
        Case {
            name: "spike_ratio_1000",
            geometry: spike(),
        },
        Case {
            name: "thin_layers",
            geometry: thin_layers(),
        },
    ]
}

fn ring(geometry: &mut Geometry, points: &[(f64, f64, f64)]) -> Vec<u32> {
    points
        .iter()
        .map(|&(x, y, s)| geometry.add_point(x, y, s))
        .collect()
}

/// A NACA 0012 hole (chord 1, 29 points on each surface, cosine-spaced,
/// both surfaces curved, the blunt trailing edge straight), spacing 0.004
/// at the leading and trailing edges rising to 0.034 mid-chord, in a 6 x 3
/// channel with spacing 0.25 at its corners.
pub fn naca_channel() -> Geometry {
    let mut g = Geometry::new();
    let outer = ring(
        &mut g,
        &[
            (-2.0, -1.5, 0.25),
            (4.0, -1.5, 0.25),
            (4.0, 1.5, 0.25),
            (-2.0, 1.5, 0.25),
        ],
    );
    let thickness = |x: f64| {
        0.6 * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3)
            - 0.1015 * x.powi(4))
    };
    let spacing = |x: f64| 0.004 + 0.03 * (std::f64::consts::PI * x).sin();
    let n = 29;
    let xs: Vec<f64> = (0..n)
        .map(|k| 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / (n - 1) as f64).cos()))
        .collect();
    // Clockwise (a hole): from the trailing edge along the upper surface to
    // the leading edge, then back along the lower surface.
    let mut hole = Vec::new();
    for &x in xs.iter().rev() {
        hole.push((x, thickness(x), spacing(x)));
    }
    for &x in xs.iter().skip(1) {
        hole.push((x, -thickness(x), spacing(x)));
    }
    let hole = ring(&mut g, &hole);
    // Every edge curved but the trailing edge (from the last point back to
    // the first).
    let curved: Vec<bool> = (0..hole.len()).map(|k| k + 1 < hole.len()).collect();
    g.add_domain(1).unwrap();
    g.add_ring(1, &outer, None).unwrap();
    g.add_ring(1, &hole, Some(&curved)).unwrap();
    g
}

/// A letter A (outline with a triangular counter), uniform spacing 0.03,
/// with two pairs of input points closer together than the spacing (at the
/// serifs and at the apex).
pub fn letter_a() -> Geometry {
    let s = 0.03;
    let mut g = Geometry::new();
    let outline = ring(
        &mut g,
        &[
            (0.0, 0.0, s),
            (0.16, 0.0, s),
            (0.172, 0.012, s), // 0.017 from the point before
            (0.25, 0.3, s),
            (0.55, 0.3, s),
            (0.628, 0.012, s),
            (0.64, 0.0, s),
            (0.8, 0.0, s),
            (0.41, 1.0, s),
            (0.395, 1.0, s), // 0.015 from the point before
        ],
    );
    let counter = ring(&mut g, &[(0.3, 0.45, s), (0.4, 0.8, s), (0.5, 0.45, s)]);
    g.add_domain(1).unwrap();
    g.add_ring(1, &outline, None).unwrap();
    g.add_ring(1, &counter, None).unwrap();
    g
}

/// A comb: 40 slots 0.01 wide and 1.0 deep between teeth 0.02 wide, over
/// a base 0.3 high; spacing 0.02 at the slot bottoms, 0.05 at the tooth
/// tips and the base's corners.
pub fn comb() -> Geometry {
    let mut g = Geometry::new();
    let (slot, tooth, depth, base) = (0.01, 0.02, 1.0, 0.3);
    let slots = 40;
    let width = slots as f64 * (slot + tooth) + tooth;
    let mut points = vec![(0.0, 0.0, 0.05), (width, 0.0, 0.05)];
    // Along the top from right to left: tooth tip, slot, tooth tip, ...
    let mut x = width;
    points.push((x, base + depth, 0.05));
    for _ in 0..slots {
        x -= tooth;
        points.push((x, base + depth, 0.05));
        points.push((x, base, 0.02));
        x -= slot;
        points.push((x, base, 0.02));
        points.push((x, base + depth, 0.05));
    }
    points.push((0.0, base + depth, 0.05));
    let outline = ring(&mut g, &points);
    g.add_domain(1).unwrap();
    g.add_ring(1, &outline, None).unwrap();
    g
}

/// A 10 x 10 square with a spike 2 degrees wide cut into it from the
/// middle of its bottom side; spacing 1e-3 at the tip, 1 at the far
/// corners.
pub fn spike() -> Geometry {
    let mut g = Geometry::new();
    let half = (1f64).to_radians().tan() * 5.0; // half width at the mouth
    let outline = ring(
        &mut g,
        &[
            (0.0, 0.0, 0.5),
            (5.0 - half, 0.0, 0.2),
            (5.0, 5.0, 1e-3),
            (5.0 + half, 0.0, 0.2),
            (10.0, 0.0, 0.5),
            (10.0, 10.0, 1.0),
            (0.0, 10.0, 1.0),
        ],
    );
    g.add_domain(1).unwrap();
    g.add_ring(1, &outline, None).unwrap();
    g
}

/// Three layers stacked in a 4 x 1 box whose interfaces meet the left side
/// and each other at small angles (about 10 and 5 degrees), spacing 0.05.
pub fn thin_layers() -> Geometry {
    let s = 0.05;
    let mut g = Geometry::new();
    let p = ring(
        &mut g,
        &[
            (0.0, 0.0, s),  // 0
            (4.0, 0.0, s),  // 1
            (4.0, 0.7, s),  // 2
            (4.0, 1.0, s),  // 3
            (0.0, 1.0, s),  // 4
            (0.0, 0.3, s),  // 5: both interfaces start here
            (4.0, 0.35, s), // 6
        ],
    );
    // Domain 1: below the lower interface (5 -> 6); domain 2 between the
    // interfaces; domain 3 above the upper one (5 -> 2).
    g.add_domain(1).unwrap();
    g.add_ring(1, &[p[0], p[1], p[6], p[5]], None).unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(2, &[p[5], p[6], p[2]], None).unwrap();
    g.add_domain(3).unwrap();
    g.add_ring(3, &[p[5], p[2], p[3], p[4]], None).unwrap();
    g
}
