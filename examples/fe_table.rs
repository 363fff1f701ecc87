//! The finite-element outputs on every shared case: the order-2 node count,
//! the smallest scaled Jacobian, the area error of the linear and the
//! quadratic mesh against the area the geometry's curves enclose, and the
//! bandwidth and profile of the Hilbert and reverse Cuthill-McKee numberings.
//!
//! `cargo run --release --example fe_table [GEOMETRY_DIR]`
//!
//! The reference area is the linear mesh's plus, for every curved boundary
//! edge, the signed area between its chord and its B-spline (built in the
//! user's frame from the geometry's data points, the curves SciPy's
//! make_interp_spline gives): 1/2 the integral of x y' - y x' along the
//! curve between the edge's end nodes (found on it by Newton projection)
//! less the triangle the chord makes with the origin. The ratio_* cases are
//! meshed with the direct method, which meshes them quickly.

use glam::DVec2;
use psmesh::bspline::BSpline;
use psmesh::fe::order2::{min_scaled_jacobian, quadratic_area, triangle6_nodes};
use psmesh::{generate, Geometry, InteriorMethod, Mesh, Options, Renumber};

fn project(curve: &BSpline, p: DVec2) -> (f64, f64) {
    let (a, b) = curve.domain();
    let samples = 64 * curve.parameters().len();
    let mut u = (0..=samples)
        .map(|k| a + (b - a) * k as f64 / samples as f64)
        .min_by(|&x, &y| {
            curve
                .point(x)
                .distance(p)
                .total_cmp(&curve.point(y).distance(p))
        })
        .unwrap_or(a);
    for _ in 0..50 {
        let [c, d1, d2] = curve.derivatives(u);
        let df = d1.dot(d1) + (c - p).dot(d2);
        if df <= 0.0 {
            break;
        }
        let next = u - (c - p).dot(d1) / df;
        let next = if curve.is_periodic() {
            next
        } else {
            next.clamp(a, b)
        };
        if next == u {
            break;
        }
        u = next;
    }
    (u, curve.point(u).distance(p))
}

/// 1/2 the integral of x y' - y x' from u0 to u1, 8-point Gauss on 8 pieces.
fn sector(curve: &BSpline, u0: f64, u1: f64) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let mut twice = 0.0;
    for piece in 0..8 {
        let lo = u0 + (u1 - u0) * f64::from(piece) / 8.0;
        let hi = u0 + (u1 - u0) * f64::from(piece + 1) / 8.0;
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        for k in 0..4 {
            for s in [-1.0, 1.0] {
                let [c, d, _] = curve.derivatives(mid + s * half * X[k]);
                twice += W[k] * half * c.perp_dot(d);
            }
        }
    }
    0.5 * twice
}

/// The geometry's curves, shifted by -`origin` (UTM coordinates keep their digits).
fn splines(geometry: &Geometry, origin: DVec2) -> Vec<BSpline> {
    let valid = geometry.validate().expect("valid geometry");
    valid
        .segmentation
        .curved
        .iter()
        .map(|segment| {
            let points: Vec<DVec2> = segment
                .points
                .iter()
                .map(|&i| {
                    DVec2::new(valid.points[i as usize].x, valid.points[i as usize].y) - origin
                })
                .collect();
            if segment.closed {
                BSpline::interpolate_closed(&points, 3).expect("closed spline")
            } else {
                BSpline::interpolate_open(&points, 3).expect("open spline")
            }
        })
        .collect()
}

/// The area the geometry's rings enclose with their curves, from the linear mesh.
fn reference_area(mesh: &Mesh, geometry: &Geometry, curves: &[BSpline], origin: DVec2) -> f64 {
    let linear: f64 = linear_area(mesh);
    let mut extra = 0.0;
    for e in mesh.boundary_edges.iter().filter(|e| e.domain != 0) {
        let Some(domain) = geometry.domains.iter().find(|d| d.id == e.domain) else {
            continue;
        };
        let ring = &domain.rings[e.ring as usize];
        if !ring.curved.get(e.edge as usize).copied().unwrap_or(false) {
            continue;
        }
        let [a, b] = e
            .nodes
            .map(|v| DVec2::from(mesh.nodes[v as usize]) - origin);
        // The curve both ends lie on.
        let Some((curve, ua, ub)) = curves
            .iter()
            .filter_map(|c| {
                let (ua, da) = project(c, a);
                let (ub, db) = project(c, b);
                (da < 1e-9 && db < 1e-9).then_some((c, ua, ub))
            })
            .next()
        else {
            continue;
        };
        let mut ub = ub;
        if curve.is_periodic() {
            let (lo, hi) = curve.domain();
            let period = hi - lo;
            while ub - ua > 0.5 * period {
                ub -= period;
            }
            while ua - ub > 0.5 * period {
                ub += period;
            }
        }
        extra += sector(curve, ua, ub) - 0.5 * a.perp_dot(b);
    }
    linear + extra
}

fn linear_area(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| DVec2::from(mesh.nodes[v as usize]));
            0.5 * (b - a).perp_dot(c - a)
        })
        .sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "../shared/geometries".to_owned());
    let mut names: Vec<String> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".json"))
        .collect();
    names.sort();
    println!("| case | P2 nodes | min scaled Jacobian | pulled | area error P1 | area error P2 | Hilbert bandwidth / profile | RCM bandwidth / profile (P1) | RCM bandwidth / profile (P2) |");
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for name in names {
        let geometry = Geometry::from_json_file(format!("{dir}/{name}").as_ref())?;
        let method = if name.starts_with("ratio_") {
            InteriorMethod::Direct
        } else {
            InteriorMethod::Quality
        };
        let options = |order: u32, renumber: Renumber| Options {
            method,
            element_order: order,
            renumber,
            ..Options::default()
        };
        let p1 = generate(&geometry, &options(1, Renumber::Hilbert))?;
        let rcm1 = generate(&geometry, &options(1, Renumber::Rcm))?;
        let p2 = generate(&geometry, &options(2, Renumber::Rcm))?;
        let origin = DVec2::new(geometry.points[0].x, geometry.points[0].y);
        let curves = splines(&geometry, origin);
        let (e1, e2) = if curves.is_empty() {
            ("straight".to_owned(), "straight".to_owned())
        } else {
            let exact = reference_area(&p1, &geometry, &curves, origin);
            let area2: f64 = (0..p2.triangles6.len())
                .map(|t| quadratic_area(&triangle6_nodes(&p2, t)))
                .sum();
            (
                format!("{:.2e}", (linear_area(&p1) - exact).abs() / exact),
                format!("{:.2e}", (area2 - exact).abs() / exact),
            )
        };
        println!(
            "| {} | {} | {:.4} | {} | {e1} | {e2} | {} / {} | {} / {} | {} / {} |",
            name.trim_end_matches(".json"),
            p2.nodes.len(),
            min_scaled_jacobian(&p2, 0).unwrap_or(f64::NAN),
            p2.report.mid_edge_nodes_pulled,
            p1.report.bandwidth,
            p1.report.profile,
            rcm1.report.bandwidth,
            rcm1.report.profile,
            p2.report.bandwidth,
            p2.report.profile,
        );
    }
    Ok(())
}
