//! What MODFLOW 6 makes of a DISV file, rebuilt for the tests: the file read
//! back from its text, the cell connections built by MODFLOW 6's own rule,
//! and a steady confined flow solve on them, compared with the analytic
//! drawdown of a well at the centre of a disk (Thiem; Hunt and Scott's
//! two-aquifer form for the layered model).
//!
//! MODFLOW 6's rule for a DISV grid (its `DisvGeom` and `Connections`
//! modules): each cell's vertex list is closed (the first vertex appended
//! when the list does not repeat it); two cells in the same layer are
//! connected when some consecutive pair (a, b) of the first list appears
//! reversed, (b, a), in the second, and the *first* such pair is the face:
//! its length is the face width `hwva`, and `cl1`, `cl2` are the distances
//! from the two cell centres to the line through it. A cell is connected to
//! the cell under it through its area, with half of each cell's thickness as
//! `cl1`, `cl2`. The conductance of a horizontal face is
//! `K b hwva / (cl1 + cl2)` (equal K and thickness everywhere here, so the
//! harmonic means of MODFLOW 6's formula are the values themselves), of a
//! vertical one `area / (cl1 / K33_1 + cl2 / K33_2)`.
#![allow(dead_code)] // each test binary uses a different subset

use std::collections::HashMap;

use psmesh::Geometry;

/// Radius of the Thiem disk (m).
pub const RADIUS: f64 = 1000.0;
/// Pumping rate of the well (m^3/d).
pub const PUMPING: f64 = 1000.0;
/// Transmissivity of one aquifer (m^2/d): K 10 m/d over 10 m.
pub const TRANSMISSIVITY: f64 = 100.0;

/// The Thiem disk: one closed curved ring of radius [`RADIUS`] through 64
/// data points (spacing 60 m), a well at the centre (spacing 10 m).
pub fn thiem_disk() -> Geometry {
    let mut geometry = Geometry::new();
    let count = 64;
    let ring: Vec<u32> = (0..count)
        .map(|k| {
            let angle = 2.0 * std::f64::consts::PI * f64::from(k) / f64::from(count);
            geometry.add_point(RADIUS * angle.cos(), RADIUS * angle.sin(), 60.0)
        })
        .collect();
    let well = geometry.add_point(0.0, 0.0, 10.0);
    geometry.add_domain(1).expect("domain");
    let curved = vec![true; ring.len()];
    geometry.add_ring(1, &ring, Some(&curved)).expect("ring");
    geometry.add_embedded_point(well).expect("well");
    geometry
}

/// Radius of the inner domain of [`thiem_disk_two_domains`] (m).
pub const INNER_RADIUS: f64 = 400.0;
/// How far domain 2's elevations of [`two_domain_elevations`] lie below
/// domain 1's (m): the layers keep their thickness, so the flow is the
/// one-domain model's.
pub const DOMAIN_2_OFFSET: f64 = 3.0;

/// The Thiem disk split by a curved interface at [`INNER_RADIUS`]: domain 1
/// the inner disk with the well, domain 2 the ring around it.
pub fn thiem_disk_two_domains() -> Geometry {
    let mut geometry = Geometry::new();
    let circle = |geometry: &mut Geometry, radius: f64, count: u32, spacing: f64| -> Vec<u32> {
        (0..count)
            .map(|k| {
                let angle = 2.0 * std::f64::consts::PI * f64::from(k) / f64::from(count);
                geometry.add_point(radius * angle.cos(), radius * angle.sin(), spacing)
            })
            .collect()
    };
    let outer = circle(&mut geometry, RADIUS, 64, 60.0);
    let inner = circle(&mut geometry, INNER_RADIUS, 48, 25.0);
    let well = geometry.add_point(0.0, 0.0, 10.0);
    geometry.add_domain(1).expect("domain 1");
    geometry.add_domain(2).expect("domain 2");
    geometry
        .add_ring(1, &inner, Some(&vec![true; inner.len()]))
        .expect("inner ring");
    geometry
        .add_ring(2, &outer, Some(&vec![true; outer.len()]))
        .expect("outer ring");
    let reversed: Vec<u32> = inner.iter().rev().copied().collect();
    geometry
        .add_ring(2, &reversed, Some(&vec![true; reversed.len()]))
        .expect("interface seen from domain 2");
    geometry.add_embedded_point(well).expect("well");
    geometry
}

/// The layered test's elevations ([`LAYER_BOTM`], top 0) for domain 1, the
/// same [`DOMAIN_2_OFFSET`] lower for domain 2.
pub fn two_domain_elevations() -> psmesh::export::WriteOptions {
    psmesh::export::WriteOptions {
        top: 0.0,
        layer_botm: LAYER_BOTM.to_vec(),
        domain_elevations: vec![psmesh::export::DomainElevations {
            domain: 2,
            top: -DOMAIN_2_OFFSET,
            botm: LAYER_BOTM.iter().map(|b| b - DOMAIN_2_OFFSET).collect(),
        }],
        ..psmesh::export::WriteOptions::default()
    }
}

/// A DISV file read back: what MODFLOW 6 reads of it.
#[derive(Debug, Clone)]
pub struct Disv {
    pub nlay: usize,
    pub vertices: Vec<[f64; 2]>,
    /// Cell centres.
    pub centres: Vec<[f64; 2]>,
    /// Vertex lists, 0-based, as written (clockwise).
    pub cells: Vec<Vec<usize>>,
    /// Top of layer 1, one value per cell.
    pub top: Vec<f64>,
    /// Bottom of each layer, one value per cell.
    pub botm: Vec<Vec<f64>>,
    /// IDOMAIN per layer and cell (1 where the file has none).
    pub idomain: Vec<Vec<i32>>,
}

fn block<'a>(text: &'a str, name: &str) -> &'a str {
    let begin = format!("BEGIN {name}");
    let start = text
        .find(&begin)
        .unwrap_or_else(|| panic!("no {begin} block"));
    let rest = &text[start + begin.len()..];
    let end = rest
        .find(&format!("END {name}"))
        .unwrap_or_else(|| panic!("{begin} not closed"));
    &rest[..end]
}

/// Reads the arrays of a GRIDDATA block: `NAME [LAYERED]` followed by
/// `CONSTANT v` or `INTERNAL` and values, per layer when LAYERED.
fn grid_arrays(text: &str, nlay: usize, ncpl: usize) -> HashMap<String, Vec<Vec<f64>>> {
    let mut tokens = text.split_whitespace().peekable();
    let mut arrays = HashMap::new();
    while let Some(name) = tokens.next() {
        let layered = tokens.peek() == Some(&"LAYERED");
        if layered {
            tokens.next();
        }
        let count = if layered { nlay } else { 1 };
        let mut layers = Vec::new();
        for _ in 0..count {
            match tokens.next() {
                Some("CONSTANT") => {
                    let v: f64 = tokens.next().expect("constant").parse().expect("number");
                    layers.push(vec![v; ncpl]);
                }
                Some("INTERNAL") => {
                    let values: Vec<f64> = (0..ncpl)
                        .map(|_| tokens.next().expect("value").parse().expect("number"))
                        .collect();
                    layers.push(values);
                }
                other => panic!("{name}: CONSTANT or INTERNAL expected, found {other:?}"),
            }
        }
        arrays.insert(name.to_ascii_uppercase(), layers);
    }
    arrays
}

/// Parses a DISV file as psmesh writes it (comments start with `#`).
pub fn parse_disv(text: &str) -> Disv {
    let text: String = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let dimension = |key: &str| -> usize {
        let dims = block(&text, "DIMENSIONS");
        let mut words = dims.split_whitespace();
        while let Some(w) = words.next() {
            if w == key {
                return words.next().expect("value").parse().expect("integer");
            }
        }
        panic!("no {key}")
    };
    let (nlay, ncpl, nvert) = (dimension("NLAY"), dimension("NCPL"), dimension("NVERT"));
    let mut vertices = Vec::with_capacity(nvert);
    for (i, line) in block(&text, "VERTICES")
        .lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
    {
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(
            words[0].parse::<usize>().unwrap(),
            i + 1,
            "vertex numbering"
        );
        vertices.push([words[1].parse().unwrap(), words[2].parse().unwrap()]);
    }
    assert_eq!(vertices.len(), nvert, "NVERT");
    let (mut centres, mut cells) = (Vec::new(), Vec::new());
    for (i, line) in block(&text, "CELL2D")
        .lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
    {
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(words[0].parse::<usize>().unwrap(), i + 1, "cell numbering");
        centres.push([words[1].parse().unwrap(), words[2].parse().unwrap()]);
        let count: usize = words[3].parse().unwrap();
        assert_eq!(words.len(), 4 + count, "cell {}: NCVERT", i + 1);
        cells.push(
            words[4..]
                .iter()
                .map(|w| w.parse::<usize>().unwrap() - 1)
                .collect(),
        );
    }
    assert_eq!(cells.len(), ncpl, "NCPL");
    let arrays = grid_arrays(block(&text, "GRIDDATA"), nlay, ncpl);
    let top = arrays["TOP"][0].clone();
    let botm = arrays["BOTM"].clone();
    assert_eq!(botm.len(), nlay, "BOTM per layer");
    let idomain = arrays.get("IDOMAIN").map_or_else(
        || vec![vec![1; ncpl]; nlay],
        |layers| {
            let per_layer: Vec<Vec<i32>> = layers
                .iter()
                .map(|l| l.iter().map(|&v| v as i32).collect())
                .collect();
            if per_layer.len() == nlay {
                per_layer
            } else {
                vec![per_layer[0].clone(); nlay]
            }
        },
    );
    Disv {
        nlay,
        vertices,
        centres,
        cells,
        top,
        botm,
        idomain,
    }
}

/// One horizontal connection as MODFLOW 6 builds it.
#[derive(Debug, Clone, Copy)]
pub struct Face {
    pub n: usize,
    pub m: usize,
    pub hwva: f64,
    pub cl1: f64,
    pub cl2: f64,
    /// How many consecutive vertex pairs of `n` appear reversed in `m`.
    pub shared_edges: usize,
}

fn closed(list: &[usize]) -> Vec<usize> {
    let mut l = list.to_vec();
    if l.first() != l.last() {
        l.push(l[0]);
    }
    l
}

/// Distance from `p` to the line through `a` and `b`, as MODFLOW 6's
/// `distance_normal` computes it.
fn distance_normal(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    ((b[0] - a[0]) * (a[1] - p[1]) - (a[0] - p[0]) * (b[1] - a[1])).abs()
        / (b[0] - a[0]).hypot(b[1] - a[1])
}

impl Disv {
    /// Signed area by MODFLOW 6's rule (clockwise positive).
    pub fn area(&self, c: usize) -> f64 {
        let list = &self.cells[c];
        let o = self.vertices[list[0]];
        let mut twice = 0.0;
        for k in 1..list.len() - 1 {
            let a = self.vertices[list[k]];
            let b = self.vertices[list[k + 1]];
            twice += (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]);
        }
        -0.5 * twice
    }

    /// The horizontal connections of one layer: every pair of cells that
    /// share a vertex and an edge (MODFLOW 6's `vertexconnect`), with the
    /// face of the first reversed pair (`shared_edge`, `cprops`), `n < m`.
    pub fn faces(&self) -> Vec<Face> {
        let lists: Vec<Vec<usize>> = self.cells.iter().map(|c| closed(c)).collect();
        let mut vertex_cells: Vec<Vec<usize>> = vec![Vec::new(); self.vertices.len()];
        for (c, list) in self.cells.iter().enumerate() {
            for &v in list {
                if vertex_cells[v].last() != Some(&c) {
                    vertex_cells[v].push(c);
                }
            }
        }
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for cells in &vertex_cells {
            for &n in cells {
                for &m in cells {
                    if n < m {
                        pairs.push((n, m));
                    }
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut faces = Vec::new();
        for (n, m) in pairs {
            let (l1, l2) = (&lists[n], &lists[m]);
            let mut first = None;
            let mut shared = 0;
            for i in 0..l1.len() - 1 {
                for j in (1..l2.len()).rev() {
                    if l1[i] == l2[j] && l1[i + 1] == l2[j - 1] {
                        shared += 1;
                        first.get_or_insert((l1[i], l1[i + 1]));
                    }
                }
            }
            let Some((a, b)) = first else { continue };
            let (pa, pb) = (self.vertices[a], self.vertices[b]);
            faces.push(Face {
                n,
                m,
                hwva: (pb[0] - pa[0]).hypot(pb[1] - pa[1]),
                cl1: distance_normal(self.centres[n], pa, pb),
                cl2: distance_normal(self.centres[m], pa, pb),
                shared_edges: shared,
            });
        }
        faces
    }

    /// Cells with an edge that no other cell lists reversed: the boundary cells.
    pub fn boundary_cells(&self) -> Vec<bool> {
        let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
        for (c, list) in self.cells.iter().enumerate() {
            let l = closed(list);
            for k in 0..l.len() - 1 {
                directed.insert((l[k], l[k + 1]), c);
            }
        }
        let mut boundary = vec![false; self.cells.len()];
        for (&(a, b), &c) in &directed {
            if !directed.contains_key(&(b, a)) {
                boundary[c] = true;
            }
        }
        boundary
    }

    /// Total length of the cell edges that no other cell lists reversed.
    pub fn unpaired_length(&self) -> f64 {
        let mut directed = std::collections::HashSet::new();
        for list in &self.cells {
            let l = closed(list);
            for k in 0..l.len() - 1 {
                directed.insert((l[k], l[k + 1]));
            }
        }
        directed
            .iter()
            .filter(|(a, b)| !directed.contains(&(*b, *a)))
            .map(|&(a, b)| {
                let (p, q) = (self.vertices[a], self.vertices[b]);
                (q[0] - p[0]).hypot(q[1] - p[1])
            })
            .sum()
    }
}

/// A symmetric positive definite system in coordinate form, solved by
/// conjugate gradients with a diagonal preconditioner.
#[derive(Debug, Default)]
pub struct System {
    pub diagonal: Vec<f64>,
    /// Off-diagonal entries (i, j, value), each pair once.
    pub off: Vec<(usize, usize, f64)>,
    pub rhs: Vec<f64>,
}

impl System {
    pub fn new(n: usize) -> Self {
        System {
            diagonal: vec![0.0; n],
            off: Vec::new(),
            rhs: vec![0.0; n],
        }
    }

    /// Adds a conductance between unknowns `i` and `j`.
    pub fn connect(&mut self, i: usize, j: usize, conductance: f64) {
        self.diagonal[i] += conductance;
        self.diagonal[j] += conductance;
        self.off.push((i, j, -conductance));
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        for (yi, (d, xi)) in y.iter_mut().zip(self.diagonal.iter().zip(x)) {
            *yi = d * xi;
        }
        for &(i, j, a) in &self.off {
            y[i] += a * x[j];
            y[j] += a * x[i];
        }
    }

    /// Preconditioned conjugate gradients to a relative residual of 1e-13,
    /// at most 20,000 iterations (panics beyond: the system is SPD).
    pub fn solve(&self) -> Vec<f64> {
        let n = self.rhs.len();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut x = vec![0.0; n];
        let mut r = self.rhs.clone();
        let mut z: Vec<f64> = r.iter().zip(&self.diagonal).map(|(r, d)| r / d).collect();
        let mut p = z.clone();
        let mut q = vec![0.0; n];
        let mut rz = dot(&r, &z);
        let norm = dot(&self.rhs, &self.rhs).sqrt();
        for _ in 0..20_000 {
            if dot(&r, &r).sqrt() <= 1e-13 * norm {
                return x;
            }
            self.apply(&p, &mut q);
            let alpha = rz / dot(&p, &q);
            for i in 0..n {
                x[i] += alpha * p[i];
                r[i] -= alpha * q[i];
            }
            for i in 0..n {
                z[i] = r[i] / self.diagonal[i];
            }
            let rz_next = dot(&r, &z);
            let beta = rz_next / rz;
            rz = rz_next;
            for i in 0..n {
                p[i] = z[i] + beta * p[i];
            }
        }
        panic!("conjugate gradients did not converge in 20,000 iterations");
    }
}

/// Thiem's steady drawdown at distance `r` from the well, for the rim held at 0.
pub fn thiem(r: f64) -> f64 {
    PUMPING / (2.0 * std::f64::consts::PI * TRANSMISSIVITY) * (RADIUS / r).ln()
}

/// The cells that take the well's pumping, with their share of it: the
/// cell whose centre is the well, or else the cells having the well as a
/// vertex, each its angle there over 2 pi. The angle shares keep the source
/// at the well only where the well's star is regular (their centre-weighted
/// mean is the well); `psmesh::export::point_source_shares` centres them.
pub fn well_cells(disv: &Disv) -> Vec<(usize, f64)> {
    if let Some(c) = (0..disv.cells.len()).find(|&c| disv.centres[c] == [0.0, 0.0]) {
        return vec![(c, 1.0)];
    }
    let well = disv
        .vertices
        .iter()
        .position(|&v| v == [0.0, 0.0])
        .expect("the well is a vertex");
    let mut shares = Vec::new();
    for (c, list) in disv.cells.iter().enumerate() {
        if let Some(k) = list.iter().position(|&v| v == well) {
            let n = list.len();
            let (a, b) = (
                disv.vertices[list[(k + n - 1) % n]],
                disv.vertices[list[(k + 1) % n]],
            );
            let angle = (a[0] * b[1] - a[1] * b[0])
                .abs()
                .atan2(a[0] * b[0] + a[1] * b[1]);
            shares.push((c, angle / (2.0 * std::f64::consts::PI)));
        }
    }
    shares
}

/// Drawdown errors relative to the analytic drawdown, over the cells whose
/// centre is between 0.05 R and 0.9 R: (maximum, mean, cells counted).
pub fn relative_errors(
    centres: &[[f64; 2]],
    drawdown: &[f64],
    exact: impl Fn(f64) -> f64,
) -> (f64, f64, usize) {
    let (mut max, mut sum, mut count) = (0.0f64, 0.0, 0);
    for (c, &s) in drawdown.iter().enumerate() {
        let r = centres[c][0].hypot(centres[c][1]);
        if (0.05 * RADIUS..=0.9 * RADIUS).contains(&r) {
            let e = exact(r);
            let error = (s - e).abs() / e;
            max = max.max(error);
            sum += error;
            count += 1;
        }
    }
    (max, sum / count.max(1) as f64, count)
}

/// The one-layer steady confined solve by MODFLOW 6's connections: every
/// boundary cell held at Thiem's drawdown at its centre, the well's rate
/// taken from [`well_cells`]. Returns each cell's drawdown.
pub fn thiem_drawdown(disv: &Disv) -> Vec<f64> {
    let boundary = disv.boundary_cells();
    let cells = disv.cells.len();
    let fixed = |c: usize| thiem(disv.centres[c][0].hypot(disv.centres[c][1]));
    let mut index = vec![usize::MAX; cells];
    let mut unknowns = 0;
    for c in 0..cells {
        if !boundary[c] {
            index[c] = unknowns;
            unknowns += 1;
        }
    }
    let mut system = System::new(unknowns);
    for face in disv.faces() {
        let conductance = TRANSMISSIVITY * face.hwva / (face.cl1 + face.cl2);
        match (index[face.n], index[face.m]) {
            (usize::MAX, usize::MAX) => {}
            (usize::MAX, j) => {
                system.diagonal[j] += conductance;
                system.rhs[j] += conductance * fixed(face.n);
            }
            (i, usize::MAX) => {
                system.diagonal[i] += conductance;
                system.rhs[i] += conductance * fixed(face.m);
            }
            (i, j) => system.connect(i, j, conductance),
        }
    }
    for (c, share) in well_cells(disv) {
        // Drawdown is the unknown: pumping raises it.
        system.rhs[index[c]] += PUMPING * share;
    }
    let solution = system.solve();
    (0..cells)
        .map(|c| {
            if boundary[c] {
                fixed(c)
            } else {
                solution[index[c]]
            }
        })
        .collect()
}

/// The files of a steady one-layer MODFLOW 6 simulation of the Thiem test
/// on `disv_text` (a DISV file with top 10 and bottom 0: K = 10 m/d gives
/// [`TRANSMISSIVITY`]), written into `dir`: every boundary cell held at
/// Thiem's head at its centre (the head is minus the drawdown), the well's
/// rate shared by `wells` (cell, 0-based; share), heads saved to `model.hds`.
pub fn write_mf6_thiem(dir: &std::path::Path, disv_text: &str, xt3d: bool, wells: &[(usize, f64)]) {
    write_mf6_model(dir, disv_text, xt3d, false, wells);
}

/// The files of the layered Thiem test ([`LAYER_BOTM`], [`LAYER_K`],
/// [`LAYER_K33`]) for MODFLOW 6: the aquifers' boundary cells held at
/// [`layered_exact`], the well in layer 3 (its cells by [`well_cells`]).
pub fn write_mf6_layered(dir: &std::path::Path, disv_text: &str) {
    let wells = well_cells(&parse_disv(disv_text));
    write_mf6_model(dir, disv_text, false, true, &wells);
}

fn write_mf6_model(
    dir: &std::path::Path,
    disv_text: &str,
    xt3d: bool,
    layered: bool,
    wells: &[(usize, f64)],
) {
    let disv = parse_disv(disv_text);
    let write = |name: &str, text: String| {
        std::fs::write(dir.join(name), text).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    write("model.disv", disv_text.to_owned());
    write(
        "mfsim.nam",
        "BEGIN OPTIONS\nEND OPTIONS\nBEGIN TIMING\n  TDIS6 sim.tdis\nEND TIMING\n\
         BEGIN MODELS\n  GWF6 model.nam model\nEND MODELS\nBEGIN EXCHANGES\nEND EXCHANGES\n\
         BEGIN SOLUTIONGROUP 1\n  IMS6 model.ims model\nEND SOLUTIONGROUP\n"
            .to_owned(),
    );
    write(
        "sim.tdis",
        "BEGIN OPTIONS\nEND OPTIONS\nBEGIN DIMENSIONS\n  NPER 1\nEND DIMENSIONS\n\
         BEGIN PERIODDATA\n  1.0 1 1.0\nEND PERIODDATA\n"
            .to_owned(),
    );
    write(
        "model.nam",
        "BEGIN OPTIONS\nEND OPTIONS\nBEGIN PACKAGES\n  DISV6 model.disv disv\n  NPF6 model.npf npf\n\
         IC6 model.ic ic\n  CHD6 model.chd chd\n  WEL6 model.wel wel\n  OC6 model.oc oc\nEND PACKAGES\n"
            .to_owned(),
    );
    // XT3D needs BICGSTAB; ILUT converges where ILU0 struggles.
    write(
        "model.ims",
        "BEGIN OPTIONS\n  COMPLEXITY SIMPLE\nEND OPTIONS\nBEGIN NONLINEAR\n  OUTER_DVCLOSE 1e-9\n  OUTER_MAXIMUM 50\nEND NONLINEAR\n\
         BEGIN LINEAR\n  INNER_MAXIMUM 2000\n  INNER_DVCLOSE 1e-11\n  INNER_RCLOSE 1e-9\n  LINEAR_ACCELERATION BICGSTAB\n\
         PRECONDITIONER_LEVELS 7\n  PRECONDITIONER_DROP_TOLERANCE 1e-5\nEND LINEAR\n"
            .to_owned(),
    );
    let conductivity = if layered {
        let layers = |values: &[f64]| -> String {
            values
                .iter()
                .map(|v| format!("    CONSTANT {v:e}\n"))
                .collect()
        };
        format!(
            "  K LAYERED\n{}  K33 LAYERED\n{}",
            layers(&LAYER_K),
            layers(&LAYER_K33)
        )
    } else {
        let k = TRANSMISSIVITY / (disv.top[0] - disv.botm[0][0]);
        format!("  K\n    CONSTANT {k}\n")
    };
    write(
        "model.npf",
        format!(
            "BEGIN OPTIONS\n{}END OPTIONS\nBEGIN GRIDDATA\n  ICELLTYPE\n    CONSTANT 0\n{conductivity}END GRIDDATA\n",
            if xt3d { "  XT3D\n" } else { "" }
        ),
    );
    write(
        "model.ic",
        "BEGIN OPTIONS\nEND OPTIONS\nBEGIN GRIDDATA\n  STRT\n    CONSTANT 0.0\nEND GRIDDATA\n"
            .to_owned(),
    );
    let boundary = disv.boundary_cells();
    let mut chd = String::new();
    let mut count = 0;
    let fixed_layers: &[usize] = if layered { &[0, 2] } else { &[0] };
    for &layer in fixed_layers {
        for (c, centre) in disv.centres.iter().enumerate() {
            if boundary[c] {
                let r = centre[0].hypot(centre[1]);
                let drawdown = if layered {
                    layered_exact(layer, r)
                } else {
                    thiem(r)
                };
                chd.push_str(&format!("  {} {} {:e}\n", layer + 1, c + 1, -drawdown));
                count += 1;
            }
        }
    }
    write(
        "model.chd",
        format!("BEGIN OPTIONS\nEND OPTIONS\nBEGIN DIMENSIONS\n  MAXBOUND {count}\nEND DIMENSIONS\nBEGIN PERIOD 1\n{chd}END PERIOD\n"),
    );
    let well_layer = if layered { 3 } else { 1 };
    let wel: String = wells
        .iter()
        .map(|&(c, share)| format!("  {well_layer} {} {:e}\n", c + 1, -PUMPING * share))
        .collect();
    write(
        "model.wel",
        format!(
            "BEGIN OPTIONS\nEND OPTIONS\nBEGIN DIMENSIONS\n  MAXBOUND {}\nEND DIMENSIONS\nBEGIN PERIOD 1\n{wel}END PERIOD\n",
            wells.len()
        ),
    );
    write(
        "model.oc",
        "BEGIN OPTIONS\n  HEAD FILEOUT model.hds\nEND OPTIONS\nBEGIN PERIOD 1\n  SAVE HEAD ALL\nEND PERIOD\n".to_owned(),
    );
}

/// The heads of the last time step in a MODFLOW 6 binary head file: one
/// vector per layer (records: kstp, kper, pertim, totim, text of 16 bytes,
/// ncol, nrow, ilay, then ncol x nrow doubles).
pub fn read_heads(path: &std::path::Path) -> Vec<Vec<f64>> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let i32_at = |o: usize| i32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
    let f64_at = |o: usize| f64::from_le_bytes(bytes[o..o + 8].try_into().expect("8 bytes"));
    let mut layers: Vec<Vec<f64>> = Vec::new();
    let mut offset = 0;
    while offset + 52 <= bytes.len() {
        let (ncol, nrow, ilay) = (
            i32_at(offset + 40),
            i32_at(offset + 44),
            i32_at(offset + 48),
        );
        let values = (ncol * nrow) as usize;
        let data = offset + 52;
        assert!(data + 8 * values <= bytes.len(), "truncated head file");
        let layer = (ilay - 1) as usize;
        if layers.len() <= layer {
            layers.resize(layer + 1, Vec::new());
        }
        layers[layer] = (0..values).map(|k| f64_at(data + 8 * k)).collect();
        offset = data + 8 * values;
    }
    layers
}

/// The layered Thiem test: two aquifers (layers 1 and 3, 10 m thick, K 10
/// m/d) with a leaky layer between (layer 2, 5 m, K33 [`AQUITARD_K33`],
/// horizontal K 1e-6 m/d), the well in layer 3.
pub const LAYER_BOTM: [f64; 3] = [-10.0, -15.0, -25.0];
/// Vertical K of the leaky layer (m/d).
pub const AQUITARD_K33: f64 = 0.003;
/// Horizontal K of each layer (m/d).
pub const LAYER_K: [f64; 3] = [10.0, 1e-6, 10.0];
/// Vertical K of each layer (m/d).
pub const LAYER_K33: [f64; 3] = [10.0, AQUITARD_K33, 10.0];

/// I0(x) by its power series (x <= 10 here: 60 terms are plenty).
fn bessel_i0(x: f64) -> f64 {
    let q = 0.25 * x * x;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..60 {
        term *= q / f64::from(k * k);
        sum += term;
    }
    sum
}

/// K0(x) by its power series, -(ln(x/2) + gamma) I0(x) + sum (x/2)^2k / k!^2 H_k
/// (accurate to 1e-12 relative for 0 < x <= 5).
fn bessel_k0(x: f64) -> f64 {
    const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
    let q = 0.25 * x * x;
    let (mut term, mut harmonic, mut sum) = (1.0, 0.0, 0.0);
    for k in 1..60 {
        term *= q / f64::from(k * k);
        harmonic += 1.0 / f64::from(k);
        sum += term * harmonic;
    }
    -((0.5 * x).ln() + EULER_GAMMA) * bessel_i0(x) + sum
}

/// The steady drawdown of the two-aquifer system, well in the lower aquifer,
/// both held at 0 at the rim (Hunt and Scott's decomposition): the sum
/// T1 s1 + T2 s2 is Thiem's for T1 + T2, the difference s2 - s1 decays with
/// the leakage factor. The leakance is the vertical resistance MODFLOW 6
/// puts between the aquifers' centres: half of each aquifer and the whole
/// leaky layer. Returns (upper, lower) drawdown at `r`.
pub fn two_aquifer_drawdown(r: f64) -> (f64, f64) {
    let (t1, t2) = (LAYER_K[0] * 10.0, LAYER_K[2] * 10.0);
    let resistance = 0.5 * 10.0 / LAYER_K33[0] + 5.0 / LAYER_K33[1] + 0.5 * 10.0 / LAYER_K33[2];
    let leakance = 1.0 / resistance;
    let lambda = 1.0 / (leakance * (1.0 / t1 + 1.0 / t2)).sqrt();
    let two_pi = 2.0 * std::f64::consts::PI;
    let sum = PUMPING / two_pi * (RADIUS / r).ln();
    let difference = PUMPING / (two_pi * t2)
        * (bessel_k0(r / lambda)
            - bessel_k0(RADIUS / lambda) / bessel_i0(RADIUS / lambda) * bessel_i0(r / lambda));
    (
        (sum - t2 * difference) / (t1 + t2),
        (sum + t1 * difference) / (t1 + t2),
    )
}

/// The analytic drawdown of layer `layer` (0-based; the leaky layer has none).
pub fn layered_exact(layer: usize, r: f64) -> f64 {
    let (upper, lower) = two_aquifer_drawdown(r);
    match layer {
        0 => upper,
        2 => lower,
        _ => f64::NAN,
    }
}

/// The layered solve by MODFLOW 6's connections (horizontal faces within
/// each layer, vertical ones through the cell areas, IDOMAIN 0 cells left
/// out): the aquifers' boundary cells held at the analytic drawdown at
/// their centres, the well in layer 3. Returns drawdown per layer and cell.
pub fn layered_drawdown(disv: &Disv) -> Vec<Vec<f64>> {
    assert_eq!(disv.nlay, 3, "the layered test has three layers");
    let cells = disv.cells.len();
    let boundary = disv.boundary_cells();
    let thickness = |layer: usize, c: usize| {
        let above = if layer == 0 {
            disv.top[c]
        } else {
            disv.botm[layer - 1][c]
        };
        above - disv.botm[layer][c]
    };
    let r = |c: usize| disv.centres[c][0].hypot(disv.centres[c][1]);
    let fixed = |layer: usize, c: usize| layer != 1 && boundary[c];
    let node = |layer: usize, c: usize| layer * cells + c;
    let mut index = vec![usize::MAX; 3 * cells];
    let mut unknowns = 0;
    for layer in 0..3 {
        for c in 0..cells {
            if disv.idomain[layer][c] > 0 && !fixed(layer, c) {
                index[node(layer, c)] = unknowns;
                unknowns += 1;
            }
        }
    }
    let mut system = System::new(unknowns);
    let connect = |system: &mut System,
                   (la, a): (usize, usize),
                   (lb, b): (usize, usize),
                   g: f64| match (index[node(la, a)], index[node(lb, b)]) {
        (usize::MAX, usize::MAX) => {}
        (usize::MAX, j) => {
            system.diagonal[j] += g;
            system.rhs[j] += g * layered_exact(la, r(a));
        }
        (i, usize::MAX) => {
            system.diagonal[i] += g;
            system.rhs[i] += g * layered_exact(lb, r(b));
        }
        (i, j) => system.connect(i, j, g),
    };
    let faces = disv.faces();
    for (layer, k) in LAYER_K.iter().enumerate() {
        for face in &faces {
            if disv.idomain[layer][face.n] > 0 && disv.idomain[layer][face.m] > 0 {
                let g = k * thickness(layer, face.n) * face.hwva / (face.cl1 + face.cl2);
                connect(&mut system, (layer, face.n), (layer, face.m), g);
            }
        }
    }
    for layer in 0..2 {
        for c in 0..cells {
            if disv.idomain[layer][c] > 0 && disv.idomain[layer + 1][c] > 0 {
                let resistance = 0.5 * thickness(layer, c) / LAYER_K33[layer]
                    + 0.5 * thickness(layer + 1, c) / LAYER_K33[layer + 1];
                connect(
                    &mut system,
                    (layer, c),
                    (layer + 1, c),
                    disv.area(c) / resistance,
                );
            }
        }
    }
    for (c, share) in well_cells(disv) {
        system.rhs[index[node(2, c)]] += PUMPING * share;
    }
    let solution = system.solve();
    (0..3)
        .map(|layer| {
            (0..cells)
                .map(|c| match index[node(layer, c)] {
                    usize::MAX if fixed(layer, c) => layered_exact(layer, r(c)),
                    usize::MAX => f64::NAN,
                    i => solution[i],
                })
                .collect()
        })
        .collect()
}
