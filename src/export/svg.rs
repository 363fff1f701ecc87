//! An SVG picture of the mesh, coloured by domain or by element quality.
//!
//! Structure (what the tests check):
//!
//! ```text
//! <svg viewBox="0 0 W H" width=.. height=..>
//!   <g id="triangles">     one <path> per domain (or quality class); every
//!                          triangle is one closed subpath "Mx y l dx dy dx dy z"
//!                          of the path of its domain (class), in mesh order;
//!                          at order 2 a curved edge is a quadratic Bezier
//!                          "q cx cy dx dy" through its mid-edge node
//!   <path id="interfaces"> edges with triangles on both sides that are
//!                          boundary edges (shared ring edges, embedded lines)
//!   <path id="boundary">   edges with a triangle on one side only
//! </svg>
//! ```
//!
//! Compact for large meshes: coordinates are integers on a grid of about
//! 20 sqrt(triangles) units across the longer side (at least 1,000), the
//! triangle corners after the first are relative, and attributes are set
//! once per path. Strokes do not scale (`vector-effect`): element edges are
//! 0.25 px lines below 20,000 triangles and fill-coloured above (they then
//! only hide the seams between fills), interfaces 1 px, the boundary 1.6 px.
//! A mesh of 1,000,000 triangles gives a file of about 25 MB.

use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::io::Write;

use crate::mesh::Mesh;
use crate::quality::element_quality;

use super::ExportError;

/// What the colours of the picture show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SvgColoring {
    /// One colour per domain id.
    #[default]
    Domain,
    /// Six classes of the normalised radius ratio 2 r / R, red (bad) to blue (equilateral).
    Quality,
}

/// Colours for domains, repeated when there are more domains (Tableau 10, light).
const DOMAIN_COLOURS: [&str; 10] = [
    "#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94", "#f7b6d2", "#dbdb8d",
    "#9edae5", "#c7c7c7",
];

/// Radius-ratio class bounds and colours.
const QUALITY_CLASSES: [(f64, &str); 6] = [
    (0.5, "#d73027"),
    (0.6, "#fc8d59"),
    (0.7, "#fee090"),
    (0.8, "#e0f3f8"),
    (0.9, "#91bfdb"),
    (f64::INFINITY, "#4575b4"),
];

/// Below this many triangles element edges are drawn as dark lines.
const EDGE_LINES_UP_TO: usize = 20_000;

/// Writes the SVG picture of `mesh` to `out`.
pub fn write_svg<W: Write>(mesh: &Mesh, out: W, coloring: SvgColoring) -> Result<(), ExportError> {
    let options = super::WriteOptions {
        svg_coloring: coloring,
        ..super::WriteOptions::default()
    };
    super::write_to(mesh, out, super::Format::Svg, &options)
}

/// Appends the subpath of one triangle.
fn push_triangle(d: &mut String, corners: [[i64; 2]; 3]) {
    let [a, b, c] = corners;
    let _ = write!(
        d,
        "M{} {}l{}",
        a[0],
        a[1],
        pairs(&[b[0] - a[0], b[1] - a[1], c[0] - b[0], c[1] - b[1]])
    );
    d.push('z');
}

/// The control point of the quadratic Bezier from `a` to `b` through
/// `mid` at its middle (2 mid - (a + b) / 2, in picture units), or `None`
/// when the edge is straight in the picture.
fn control_point(a: [i64; 2], b: [i64; 2], mid: [i64; 2]) -> Option<[i64; 2]> {
    let bulge = [2 * mid[0] - a[0] - b[0], 2 * mid[1] - a[1] - b[1]];
    if bulge[0].abs() <= 1 && bulge[1].abs() <= 1 {
        return None;
    }
    // The picture's grid is integer: the control point within a unit.
    Some([
        2 * mid[0] - (a[0] + b[0]) / 2,
        2 * mid[1] - (a[1] + b[1]) / 2,
    ])
}

/// Appends a relative move or line from `a` to `b`, as a quadratic Bezier
/// through `mid` when the edge is curved.
fn push_edge(d: &mut String, a: [i64; 2], b: [i64; 2], mid: Option<[i64; 2]>) {
    match mid.and_then(|m| control_point(a, b, m)) {
        Some(c) => {
            let _ = write!(
                d,
                "q{}",
                pairs(&[c[0] - a[0], c[1] - a[1], b[0] - a[0], b[1] - a[1]])
            );
        }
        None => {
            let _ = write!(d, "l{}", pairs(&[b[0] - a[0], b[1] - a[1]]));
        }
    }
}

/// Appends the subpath of one 6-node triangle: curved edges as quadratic
/// Beziers through their mid-edge nodes.
fn push_triangle6(d: &mut String, nodes: [[i64; 2]; 6]) {
    let _ = write!(d, "M{} {}", nodes[0][0], nodes[0][1]);
    for k in 0..3 {
        push_edge(d, nodes[k], nodes[(k + 1) % 3], Some(nodes[3 + k]));
    }
    d.push('z');
}

/// Numbers separated by a space, or by nothing before a minus sign.
fn pairs(values: &[i64]) -> String {
    let mut s = String::new();
    for (i, v) in values.iter().enumerate() {
        if i > 0 && *v >= 0 {
            s.push(' ');
        }
        let _ = write!(s, "{v}");
    }
    s
}

pub(crate) fn write_checked<W: Write>(
    mesh: &Mesh,
    w: &mut W,
    coloring: SvgColoring,
) -> Result<(), ExportError> {
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for &[x, y] in &mesh.nodes {
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    if mesh.nodes.is_empty() {
        (x0, y0, x1, y1) = (0.0, 0.0, 1.0, 1.0);
    }
    let long_side = (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE);
    let units = (20.0 * (mesh.triangles.len() as f64).sqrt()).clamp(1000.0, 1e7);
    let scale = units / long_side;
    let margin = (units / 50.0).ceil() as i64;
    // y grows downwards in SVG.
    let grid: Vec<[i64; 2]> = mesh
        .nodes
        .iter()
        .map(|&[x, y]| {
            [
                margin + ((x - x0) * scale).round() as i64,
                margin + ((y1 - y) * scale).round() as i64,
            ]
        })
        .collect();
    let width = ((x1 - x0) * scale).round() as i64 + 2 * margin;
    let height = ((y1 - y0) * scale).round() as i64 + 2 * margin;
    let pixels = 1200.0 / width.max(height) as f64;
    writeln!(
        w,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {width} {height}\" width=\"{}\" height=\"{}\">",
        (width as f64 * pixels).round(),
        (height as f64 * pixels).round()
    )?;
    writeln!(
        w,
        "<title>psmesh {}: {} nodes, {} triangles</title>",
        env!("CARGO_PKG_VERSION"),
        mesh.nodes.len(),
        mesh.triangles.len()
    )?;
    writeln!(w, "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>")?;

    // Class of each triangle: a domain or a quality class; classes in order of first use.
    let class_of: Vec<usize> = match coloring {
        SvgColoring::Domain => {
            let mut index: HashMap<i32, usize> = HashMap::new();
            let mut domains: Vec<i32> = mesh.triangle_domain.clone();
            domains.sort_unstable();
            domains.dedup();
            for (i, d) in domains.iter().enumerate() {
                index.insert(*d, i);
            }
            mesh.triangle_domain.iter().map(|d| index[d]).collect()
        }
        SvgColoring::Quality => (0..mesh.triangles.len())
            .map(|t| {
                let ratio = element_quality(mesh, t).map_or(0.0, |q| q.radius_ratio);
                QUALITY_CLASSES
                    .iter()
                    .position(|&(bound, _)| ratio < bound)
                    .unwrap_or(QUALITY_CLASSES.len() - 1)
            })
            .collect(),
    };
    let classes = class_of.iter().copied().max().map_or(0, |m| m + 1);
    let mut members = vec![Vec::new(); classes];
    for (t, &c) in class_of.iter().enumerate() {
        members[c].push(t);
    }
    let mut domain_ids: Vec<i32> = mesh.triangle_domain.clone();
    domain_ids.sort_unstable();
    domain_ids.dedup();

    writeln!(
        w,
        "<g id=\"triangles\" stroke-linejoin=\"round\" vector-effect=\"non-scaling-stroke\">"
    )?;
    let mut d = String::new();
    for (c, triangles) in members.iter().enumerate() {
        if triangles.is_empty() {
            continue;
        }
        let (colour, title) = match coloring {
            SvgColoring::Domain => (
                DOMAIN_COLOURS[c % DOMAIN_COLOURS.len()],
                format!("domain {}: {} triangles", domain_ids[c], triangles.len()),
            ),
            SvgColoring::Quality => {
                let low = if c == 0 {
                    0.0
                } else {
                    QUALITY_CLASSES[c - 1].0
                };
                let high = QUALITY_CLASSES[c].0.min(1.0);
                (
                    QUALITY_CLASSES[c].1,
                    format!(
                        "radius ratio {low} to {high}: {} triangles",
                        triangles.len()
                    ),
                )
            }
        };
        let (stroke, stroke_width) = if mesh.triangles.len() <= EDGE_LINES_UP_TO {
            ("#333", "0.25")
        } else {
            (colour, "0.5")
        };
        write!(
            w,
            "<path fill=\"{colour}\" stroke=\"{stroke}\" stroke-width=\"{stroke_width}\" vector-effect=\"non-scaling-stroke\" d=\""
        )?;
        for &t in triangles {
            d.clear();
            match mesh.triangles6.get(t) {
                Some(six) => push_triangle6(&mut d, six.map(|v| grid[v as usize])),
                None => push_triangle(&mut d, mesh.triangles[t].map(|v| grid[v as usize])),
            }
            w.write_all(d.as_bytes())?;
        }
        writeln!(w, "\"><title>{title}</title></path>")?;
    }
    writeln!(w, "</g>")?;

    // Boundary edges once each: on the boundary when only one side is meshed.
    let mut directed = HashSet::with_capacity(3 * mesh.triangles.len());
    for t in &mesh.triangles {
        for i in 0..3 {
            directed.insert((t[i], t[(i + 1) % 3]));
        }
    }
    let mut seen = HashSet::new();
    let (mut boundary, mut interfaces) = (String::new(), String::new());
    let mids = super::boundary_mid_nodes(mesh);
    for (k, e) in mesh.boundary_edges.iter().enumerate() {
        let [a, b] = e.nodes;
        if !seen.insert((a.min(b), a.max(b))) {
            continue;
        }
        let both = directed.contains(&(a, b)) && directed.contains(&(b, a));
        let target = if both { &mut interfaces } else { &mut boundary };
        let (p, q) = (grid[a as usize], grid[b as usize]);
        let mid = mids.as_ref().and_then(|m| grid.get(m[k] as usize).copied());
        let _ = write!(target, "M{} {}", p[0], p[1]);
        push_edge(target, p, q, mid);
    }
    for (id, path, width) in [
        ("interfaces", &interfaces, "1"),
        ("boundary", &boundary, "1.6"),
    ] {
        writeln!(
            w,
            "<path id=\"{id}\" fill=\"none\" stroke=\"#000\" stroke-width=\"{width}\" stroke-linecap=\"round\" vector-effect=\"non-scaling-stroke\" d=\"{path}\"/>"
        )?;
    }
    writeln!(w, "</svg>")?;
    Ok(())
}
