//! What the fuzz targets (`fuzz/fuzz_targets/`) run, shared with
//! `tests/fuzz_regressions.rs`, which replays every stored finding and seed
//! through the same code in the normal `cargo test` run:
//!
//! - [`json_case`]: bytes -> the CLI's reading of a geometry file (UTF-8,
//!   then [`Geometry::from_json_str`]) -> a mesh with a small node budget;
//! - [`PolygonCase`]: bytes -> (through the `arbitrary` crate) random
//!   polygons with holes, neighbouring domains, wells and rivers on a small
//!   integer grid, so that collinear points, touching rings and shared
//!   edges are frequent -> a mesh with a small node budget.
//!
//! Both end in [`check_outcome`]: a typed error (anything but
//! [`MeshError::Internal`]) or a mesh that passes the mesh checks of
//! `tests/common`. A panic is a finding too (libFuzzer reports it; the
//! regression test fails on it).
#![allow(dead_code)] // each user takes a different part

#[path = "../common/mod.rs"]
pub mod common;

use arbitrary::{Arbitrary, Unstructured};
use psmesh::{BoundaryMethod, Geometry, InteriorMethod, Mesh, MeshError, Options};
use std::collections::HashMap;

/// Node budget of every fuzz run: small, so that one execution takes
/// milliseconds; a larger mesh ends in [`MeshError::LimitReached`], a typed error.
pub const MAX_NODES: usize = 20_000;

/// The verdict on one run: `Ok` for a typed error or a mesh that meets the
/// invariants, `Err(report)` for an internal error or a broken invariant.
///
/// The checks are those of `common::verify_mesh` except two that random
/// input breaks by design: the minimum node distance (sharp corners put
/// boundary points closer than half their spacing) and Euler's formula for
/// one connected region (random domains may be disjoint). Orientation,
/// links, orphan nodes, open edges = listed boundary, every input edge a
/// chain of mesh edges, wells as nodes, the area of every domain and the
/// Delaunay property of the unconstrained edges together pin the mesh down.
/// With the quality method (and no budget stop), the angle guarantee holds
/// too ([`check_angle_guarantee`]).
///
/// A run over a subset of the domains (`Options::domains`) is checked
/// against those domains alone, without matching its embedded segments to
/// the input (which of them lie in the subset is not known from the input
/// alone).
pub fn check_outcome(
    geometry: &Geometry,
    options: &Options,
    result: Result<Mesh, MeshError>,
) -> Result<(), String> {
    let mesh = match result {
        Ok(mesh) => mesh,
        Err(MeshError::Internal { stage, detail }) => {
            return Err(format!("internal error in {stage}: {detail}"))
        }
        Err(error) => {
            // A typed error must name its cause.
            let message = error.to_string();
            return if message.trim().is_empty() {
                Err(format!("{error:?} has an empty message"))
            } else {
                Ok(())
            };
        }
    };
    common::check_arrays(&mesh)?;
    let geometry = &as_meshed(geometry, &options.domains);
    // A subset run is checked without the embedded features (see
    // `as_meshed`): the segments it lists are still checked to be triangle
    // edges (check_open_edges_are_boundary), not matched to the input.
    let mut rings_only = mesh.clone();
    if !options.domains.is_empty() {
        rings_only.boundary_edges.retain(|e| e.domain != 0);
    }
    let mut checks = vec![
        common::check_orientation(&mesh),
        common::check_neighbors(&mesh),
        common::check_no_orphan_nodes(&mesh),
        common::check_open_edges_are_boundary(&mesh),
        common::check_input_edges_present(&rings_only, geometry),
        common::check_embedded_points_are_nodes(&mesh, geometry),
        common::check_area(&mesh, geometry),
        common::check_delaunay(&mesh),
    ];
    checks.push(check_angle_guarantee(&mesh, options));
    common::verdict(&mesh, geometry, checks)
}

/// The quality method's guarantee: no triangle below the bar but those
/// that touch a boundary corner sharper than 60 degrees or span its wedge
/// (`psmesh::quality::excused_triangles`), unless the run says why: the
/// node budget stopped it, or the guarantee left triangles at a feature
/// below its refinement floor or on an interface (`Report::guarantee_left`).
/// The paper's methods are not held to it.
fn check_angle_guarantee(mesh: &Mesh, options: &Options) -> Result<(), String> {
    if options.method != InteriorMethod::Quality || mesh.report.budget_exhausted {
        return Ok(());
    }
    let s = psmesh::quality::quality_summary(mesh, 0);
    let below = s.triangles_below_bar_away_from_sharp_corners;
    let said = mesh.report.guarantee_left;
    if below > said {
        return Err(format!(
            "the angle guarantee: {below} triangles below {} degrees away from sharp corners (smallest {:.2}), the report says {said}",
            psmesh::quality::ANGLE_BAR_DEG,
            s.min_angle_away_from_sharp_corners_deg
        ));
    }
    Ok(())
}

/// `geometry` with its embedded lines split where validation splits them
/// (`ValidGeometry::line_splits`: a well or another line's point exactly on
/// a segment that does not list it), so that the positions of the line
/// segments are those of `Mesh::boundary_edges`.
/// With a subset of `domains`, the other domains and the embedded features
/// are left out.
fn as_meshed(geometry: &Geometry, domains: &[i32]) -> Geometry {
    let valid = geometry.validate();
    // Validation's repairs (T-junctions, crossings, clipped pieces) renumber
    // the ring edges and line segments the mesh's boundary edges name: the
    // mesh is checked against the geometry as repaired.
    let mut meshed = match &valid {
        Ok(v) => v.repaired.clone().unwrap_or_else(|| geometry.clone()),
        Err(_) => geometry.clone(),
    };
    if !domains.is_empty() {
        meshed.domains.retain(|d| domains.contains(&d.id));
        meshed.embedded = Default::default();
        return meshed;
    }
    let Ok(valid) = valid else {
        return meshed;
    };
    if valid.repaired.is_some() {
        return meshed;
    }
    let at = |i: u32| {
        let p = geometry.points[i as usize];
        [p.x, p.y]
    };
    for (index, line) in meshed.embedded.lines.iter_mut().enumerate() {
        let mut split = Vec::with_capacity(line.len());
        for segment in line.windows(2) {
            let (a, b) = (segment[0], segment[1]);
            split.push(a);
            let mut inside: Vec<u32> = valid
                .line_splits
                .iter()
                .filter(|s| s.line == index as u32 && s.from == a && s.to == b)
                .map(|s| s.point)
                .collect();
            let from_a = |p: u32| {
                let (q, o) = (at(p), at(a));
                (q[0] - o[0]).hypot(q[1] - o[1])
            };
            inside.sort_by(|&p, &q| from_a(p).total_cmp(&from_a(q)).then(p.cmp(&q)));
            inside.dedup();
            split.extend(inside);
        }
        split.extend(line.last().copied());
        *line = split;
    }
    meshed
}

/// The options of the JSON target: the CLI's defaults, with the small
/// budget and one thread (libFuzzer runs one input at a time).
pub fn json_options() -> Options {
    Options {
        max_nodes: MAX_NODES,
        threads: 1,
        ..Options::default()
    }
}

/// One word for how a run ended, for corpus statistics
/// (`tests/fuzz_regressions.rs`, `corpus_outcomes`).
pub fn outcome_word(result: &Result<Mesh, MeshError>) -> String {
    match result {
        Ok(_) => "meshed".into(),
        Err(MeshError::Geometry(e)) => {
            let variant = format!("{e:?}");
            let end = variant.find([' ', '{', '(']).unwrap_or(variant.len());
            format!("geometry: {}", &variant[..end])
        }
        Err(MeshError::InvalidOption { name, .. }) => format!("invalid option {name}"),
        Err(MeshError::CoincidentNodes { .. }) => "coincident nodes".into(),
        Err(MeshError::InvalidSpacingFunction { .. }) => "invalid spacing function".into(),
        Err(MeshError::LimitReached { stage, .. }) => format!("limit reached in {stage}"),
        Err(MeshError::Internal { stage, .. }) => format!("INTERNAL in {stage}"),
    }
}

/// The JSON target: `bytes` read as the CLI reads a geometry file (text
/// that is not UTF-8 is refused before the reader), meshed when it parses.
pub fn json_case(bytes: &[u8]) -> Result<(), String> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return Ok(());
    };
    let geometry = match Geometry::from_json_str(text) {
        Ok(geometry) => geometry,
        Err(error) => {
            let message = error.to_string();
            return if message.trim().is_empty() {
                Err(format!("{error:?} has an empty message"))
            } else {
                Ok(())
            };
        }
    };
    let options = json_options();
    let result = psmesh::generate(&geometry, &options);
    check_outcome(&geometry, &options, result)
}

/// Largest grid coordinate: points lie on {0, ..., GRID}^2 (times a scale).
const GRID: i32 = 12;

/// One random-polygon case: a geometry built through the public builder
/// API (`add_point`, `add_domain`, `add_ring`, `add_embedded_point`,
/// `add_embedded_line`) and the options to mesh it with.
#[derive(Debug, Clone)]
pub struct PolygonCase {
    /// The geometry; the builder's own refusals (an index out of range, a
    /// repeated domain id) are typed errors and end the case early.
    pub geometry: Geometry,
    /// A builder call that was refused, if any (then nothing is meshed).
    pub refused: Option<String>,
    /// Small budget, one thread, the other options drawn from the input.
    pub options: Options,
}

impl PolygonCase {
    /// Builds the case from raw fuzzer bytes (what the target and the
    /// regression test both do).
    pub fn from_bytes(bytes: &[u8]) -> Self {
        // `arbitrary` on an Unstructured never fails: short data reads as
        // the lower ends of the ranges, the first choice of every shape.
        let mut u = Unstructured::new(bytes);
        Self::arbitrary(&mut u).expect("PolygonCase never fails to build")
    }

    /// Meshes the case and checks the outcome.
    pub fn run(&self) -> Result<(), String> {
        if self.refused.is_some() {
            return Ok(());
        }
        let result = psmesh::generate(&self.geometry, &self.options);
        check_outcome(&self.geometry, &self.options, result)
    }
}

/// Builds the geometry: points deduplicated on the grid, so that rings that
/// touch share point indices as the format wants for shared edges.
struct Builder {
    geometry: Geometry,
    points: HashMap<(i32, i32), u32>,
    scale: f64,
    offset: [f64; 2],
    /// Spacing classes, in grid units.
    spacings: [f64; 6],
    rings: Vec<Vec<(i32, i32)>>,
    refused: Option<String>,
}

impl Builder {
    fn point(&mut self, u: &mut Unstructured, at: (i32, i32)) -> u32 {
        if let Some(&index) = self.points.get(&at) {
            return index;
        }
        let class = u.choose_index(self.spacings.len()).unwrap_or(0);
        let spacing = self.spacings[class] * self.scale;
        let x = self.offset[0] + f64::from(at.0) * self.scale;
        let y = self.offset[1] + f64::from(at.1) * self.scale;
        let index = self.geometry.add_point(x, y, spacing);
        self.points.insert(at, index);
        index
    }

    fn refuse(&mut self, what: String) {
        self.refused.get_or_insert(what);
    }
}

fn grid_point(u: &mut Unstructured) -> arbitrary::Result<(i32, i32)> {
    Ok((u.int_in_range(0..=GRID)?, u.int_in_range(0..=GRID)?))
}

/// Where a ring goes: the outer ring of the first domain, the outer ring of
/// a later domain (best beside an earlier ring), or an inner ring (best
/// inside its domain's outer ring).
#[derive(Clone, Copy, PartialEq)]
enum Role {
    First,
    Neighbour,
    Inner,
}

/// Bounding box of grid points: (min x, min y, max x, max y).
fn grid_box(ring: &[(i32, i32)]) -> (i32, i32, i32, i32) {
    ring.iter().fold((GRID, GRID, 0, 0), |b, p| {
        (b.0.min(p.0), b.1.min(p.1), b.2.max(p.0), b.3.max(p.1))
    })
}

/// A point of the box (edges included, so touching is frequent).
fn point_in(u: &mut Unstructured, b: (i32, i32, i32, i32)) -> arbitrary::Result<(i32, i32)> {
    if b.0 > b.2 || b.1 > b.3 {
        return grid_point(u);
    }
    Ok((u.int_in_range(b.0..=b.2)?, u.int_in_range(b.1..=b.3)?))
}

/// An axis-parallel rectangle in the box, with up to two extra (collinear)
/// points on each side.
fn rectangle(u: &mut Unstructured, b: (i32, i32, i32, i32)) -> arbitrary::Result<Vec<(i32, i32)>> {
    let (bx0, by0, bx1, by1) = if b.2 > b.0 && b.3 > b.1 {
        b
    } else {
        (0, 0, GRID, GRID)
    };
    let x0 = u.int_in_range(bx0..=bx1 - 1)?;
    let y0 = u.int_in_range(by0..=by1 - 1)?;
    // Lengths from the far end, so that short data makes a large rectangle.
    let x1 = bx1 - u.int_in_range(0..=bx1 - x0 - 1)?;
    let y1 = by1 - u.int_in_range(0..=by1 - y0 - 1)?;
    let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let mut ring = Vec::new();
    for side in 0..4 {
        let (a, b) = (corners[side], corners[(side + 1) % 4]);
        ring.push(a);
        let extra = u.int_in_range(0..=2u8)?;
        let length = (b.0 - a.0).abs().max((b.1 - a.1).abs());
        let mut steps: Vec<i32> = (0..extra)
            .map(|_| u.int_in_range(1..=length.max(1)))
            .collect::<arbitrary::Result<_>>()?;
        steps.sort_unstable();
        steps.dedup();
        for s in steps.into_iter().filter(|&s| s < length) {
            let t = |p: i32, q: i32| p + (q - p).signum() * s;
            ring.push((t(a.0, b.0), t(a.1, b.1)));
        }
    }
    Ok(ring)
}

/// A star around a centre in the box: points sorted by angle (ties, i.e.
/// points collinear with the centre, by distance).
fn star(
    u: &mut Unstructured,
    b: (i32, i32, i32, i32),
    reach: i32,
) -> arbitrary::Result<Vec<(i32, i32)>> {
    let centre = point_in(u, b)?;
    let count = u.int_in_range(3..=8usize)?;
    let mut ring = Vec::new();
    for k in 0..count {
        // Short data still gives a triangle around the centre.
        let default = [(1, 0), (0, 1), (-1, -1)][k % 3];
        // Any offset in [-reach, reach]; zero data gives the default.
        let span = 2 * reach + 1;
        let mut offset = |d: i32| -> arbitrary::Result<i32> {
            Ok((d * reach + u.int_in_range(0..=2 * reach)? + reach).rem_euclid(span) - reach)
        };
        let (dx, dy) = (offset(default.0)?, offset(default.1)?);
        let p = (
            (centre.0 + dx).clamp(b.0.min(b.2), b.2.max(b.0)),
            (centre.1 + dy).clamp(b.1.min(b.3), b.3.max(b.1)),
        );
        if p != centre && !ring.contains(&p) {
            ring.push(p);
        }
    }
    let angle = |p: &(i32, i32)| f64::from(p.1 - centre.1).atan2(f64::from(p.0 - centre.0));
    let distance = |p: &(i32, i32)| (p.0 - centre.0).pow(2) + (p.1 - centre.1).pow(2);
    ring.sort_by(|p, q| {
        angle(p)
            .total_cmp(&angle(q))
            .then(distance(p).cmp(&distance(q)))
    });
    Ok(ring)
}

/// A ring on the far side of an edge of an earlier ring: it shares the edge
/// (or, stretched, only part of it, or overlaps it beyond its end).
fn neighbour(
    u: &mut Unstructured,
    rings: &[Vec<(i32, i32)>],
    partial: bool,
) -> arbitrary::Result<Vec<(i32, i32)>> {
    let other = &rings[u.choose_index(rings.len())?];
    if other.len() < 2 {
        return Ok(other.clone());
    }
    let k = u.choose_index(other.len())?;
    let (a, b) = (other[k], other[(k + 1) % other.len()]);
    // Right-hand normal of a -> b: away from a counter-clockwise ring.
    let normal = (b.1 - a.1, a.0 - b.0);
    let depth = 1 + u.int_in_range(0..=2)?;
    let b2 = if partial {
        // One end moved along the edge line: half way or beyond the end.
        if u.arbitrary::<bool>()? {
            ((a.0 + b.0) / 2, (a.1 + b.1) / 2)
        } else {
            (2 * b.0 - a.0, 2 * b.1 - a.1)
        }
    } else {
        b
    };
    let clamp = |p: (i32, i32)| (p.0.clamp(0, GRID), p.1.clamp(0, GRID));
    let mut ring = vec![
        clamp(b2),
        a,
        clamp((a.0 + normal.0 * depth, a.1 + normal.1 * depth)),
    ];
    if !u.arbitrary::<bool>()? {
        ring.push(clamp((b2.0 + normal.0 * depth, b2.1 + normal.1 * depth)));
    }
    Ok(ring)
}

/// A ring of grid points, by one of a few shapes that make degenerate but
/// mostly valid input likely. The first choice of each role (what short
/// input gives) is the one most likely valid.
fn ring_shape(
    u: &mut Unstructured,
    role: Role,
    outer: Option<&[(i32, i32)]>,
    rings: &[Vec<(i32, i32)>],
) -> arbitrary::Result<Vec<(i32, i32)>> {
    let whole = (0, 0, GRID, GRID);
    let inside = outer.map_or(whole, grid_box);
    let raw = |u: &mut Unstructured| -> arbitrary::Result<Vec<(i32, i32)>> {
        let count = u.int_in_range(3..=6usize)?;
        (0..count).map(|_| grid_point(u)).collect()
    };
    let choice = u.int_in_range(0..=5u8)?;
    match role {
        Role::First => match choice {
            0..=2 => rectangle(u, whole),
            3 | 4 => star(u, whole, 5),
            _ => raw(u),
        },
        Role::Neighbour if !rings.is_empty() => match choice {
            0 | 1 => neighbour(u, rings, false),
            2 => neighbour(u, rings, true),
            // An earlier ring again, reversed: a nested domain when that
            // ring is a hole, overlapping domains otherwise.
            3 => {
                let mut ring = rings[u.choose_index(rings.len())?].clone();
                ring.reverse();
                Ok(ring)
            }
            4 => rectangle(u, whole),
            _ => raw(u),
        },
        Role::Neighbour => rectangle(u, whole),
        Role::Inner => match choice {
            0 | 1 => rectangle(u, inside),
            2 => star(u, inside, 2),
            // An earlier domain's outer ring: a nested domain, given in
            // either direction.
            3 if !rings.is_empty() => Ok(rings[u.choose_index(rings.len())?].clone()),
            4 => {
                let mut ring = rectangle(u, inside)?;
                ring.reverse();
                Ok(ring)
            }
            _ => raw(u),
        },
    }
}

impl<'a> Arbitrary<'a> for PolygonCase {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        // Scale and offset: unit grid, millimetres, or UTM-sized coordinates.
        let (scale, offset) = match u.int_in_range(0..=3u8).unwrap_or(0) {
            0 => (1.0, [0.0, 0.0]),
            1 => (1e-3, [0.0, 0.0]),
            2 => (250.0, [512_345.0, 4_201_000.0]),
            _ => (0.1, [-3.0, 7.0]),
        };
        let mut builder = Builder {
            geometry: Geometry::new(),
            points: HashMap::new(),
            scale,
            offset,
            spacings: [0.35, 0.5, 0.8, 1.0, 1.7, 3.0],
            rings: Vec::new(),
            refused: None,
        };
        builder.geometry.name = "fuzz random polygons".into();
        let mut ids = Vec::new();
        let domain_count = u.int_in_range(1..=3usize).unwrap_or(1);
        for d in 0..domain_count {
            // Mostly 1, 2, 3; sometimes an id the builder refuses.
            let id = match u.int_in_range(0..=15u8).unwrap_or(0) {
                0 => 0,
                1 => -1,
                2 => 1,
                _ => d as i32 + 1,
            };
            if let Err(e) = builder.geometry.add_domain(id) {
                builder.refuse(format!("add_domain({id}): {e}"));
                continue;
            }
            ids.push(id);
            let ring_count = 1 + u.int_in_range(0..=2usize).unwrap_or(0);
            let mut outer: Option<Vec<(i32, i32)>> = None;
            for r in 0..ring_count {
                let role = match (r, d) {
                    (0, 0) => Role::First,
                    (0, _) => Role::Neighbour,
                    _ => Role::Inner,
                };
                let Ok(shape) = ring_shape(u, role, outer.as_deref(), &builder.rings) else {
                    break;
                };
                let indices: Vec<u32> = shape.iter().map(|&p| builder.point(u, p)).collect();
                // Curved edges now and then (never on short data).
                let curved: Option<Vec<bool>> = match u.int_in_range(0..=5u8).unwrap_or(0) {
                    1 => Some(vec![true; indices.len()]),
                    2 => Some(
                        (0..indices.len())
                            .map(|_| u.arbitrary::<bool>().unwrap_or(false))
                            .collect(),
                    ),
                    _ => None,
                };
                if let Err(e) = builder.geometry.add_ring(id, &indices, curved.as_deref()) {
                    builder.refuse(format!("add_ring({id}, {indices:?}): {e}"));
                }
                if r == 0 {
                    outer = Some(shape.clone());
                }
                builder.rings.push(shape);
            }
        }
        // Wells and rivers mostly in the box of the first ring (inside some
        // domain, or on its boundary, more often than not).
        let area = builder
            .rings
            .first()
            .map_or((0, 0, GRID, GRID), |r| grid_box(r));
        // Wells: new points, or points of the rings.
        for _ in 0..u.int_in_range(0..=3u8).unwrap_or(0) {
            let Ok(at) = point_in(u, area) else { break };
            let index = builder.point(u, at);
            if let Err(e) = builder.geometry.add_embedded_point(index) {
                builder.refuse(format!("add_embedded_point({index}): {e}"));
            }
        }
        // Rivers: open polylines of grid points.
        for _ in 0..u.int_in_range(0..=2u8).unwrap_or(0) {
            let count = u.int_in_range(2..=4usize).unwrap_or(2);
            let mut line = Vec::new();
            for _ in 0..count {
                let Ok(at) = point_in(u, area) else { break };
                line.push(builder.point(u, at));
            }
            if let Err(e) = builder.geometry.add_embedded_line(&line) {
                builder.refuse(format!("add_embedded_line({line:?}): {e}"));
            }
        }
        let method = match u.int_in_range(0..=2u8).unwrap_or(0) {
            0 => InteriorMethod::Direct,
            1 => InteriorMethod::PreTest,
            _ => InteriorMethod::Quality,
        };
        let boundary_method = if u.arbitrary::<bool>().unwrap_or(false) {
            BoundaryMethod::Halving
        } else {
            BoundaryMethod::Equidistributed
        };
        let gradation = [0.0, 0.0, 0.3, 1.0][u.choose_index(4).unwrap_or(0)];
        let alpha = [1.3, 1.3, 0.5, 2.0][u.choose_index(4).unwrap_or(0)];
        let spline_degree = 1 + u.int_in_range(0..=3u32).unwrap_or(2);
        let min_points_per_turn = [0.0, 0.0, 8.0][u.choose_index(3).unwrap_or(0)];
        // Now and then a subset of the domains (MPI ranks' runs).
        let domains = if ids.len() > 1 && u.int_in_range(0..=3u8).unwrap_or(0) == 0 {
            vec![ids[u.choose_index(ids.len()).unwrap_or(0)]]
        } else {
            Vec::new()
        };
        let options = Options {
            method,
            boundary_method,
            gradation,
            alpha,
            spline_degree,
            min_points_per_turn,
            smoothing_iterations: u.int_in_range(0..=4u32).unwrap_or(4),
            domains,
            threads: 1,
            max_nodes: MAX_NODES,
            ..Options::default()
        };
        Ok(PolygonCase {
            geometry: builder.geometry,
            refused: builder.refused,
            options,
        })
    }
}

/// `geometry` in the `psmesh-geometry` JSON format (numbers in Rust's
/// shortest round-trip form, so the file reads back bit for bit): a
/// finding of the polygon target can be stored, read and meshed as JSON.
pub fn geometry_json(geometry: &Geometry) -> String {
    let list = |items: &[u32]| {
        items
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let points: Vec<String> = geometry
        .points
        .iter()
        .map(|p| format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.spacing))
        .collect();
    let domains: Vec<String> = geometry
        .domains
        .iter()
        .map(|d| {
            let rings: Vec<String> = d
                .rings
                .iter()
                .map(|r| {
                    let curved: Vec<u32> = (0..r.curved.len() as u32)
                        .filter(|&k| r.curved[k as usize])
                        .collect();
                    if curved.is_empty() {
                        format!("{{\"points\": [{}]}}", list(&r.points))
                    } else {
                        format!(
                            "{{\"points\": [{}], \"curved\": [{}]}}",
                            list(&r.points),
                            list(&curved)
                        )
                    }
                })
                .collect();
            format!("{{\"id\": {}, \"rings\": [{}]}}", d.id, rings.join(", "))
        })
        .collect();
    let lines: Vec<String> = geometry
        .embedded
        .lines
        .iter()
        .map(|l| format!("[{}]", list(l)))
        .collect();
    format!(
        "{{\n  \"format\": \"psmesh-geometry\",\n  \"version\": 1,\n  \"name\": {:?},\n  \
         \"points\": [\n    {}\n  ],\n  \"domains\": [\n    {}\n  ],\n  \
         \"embedded\": {{\"points\": [{}], \"lines\": [{}]}}\n}}\n",
        geometry.name,
        points.join(",\n    "),
        domains.join(",\n    "),
        list(&geometry.embedded.points),
        lines.join(", ")
    )
}
