//! Shewchuk's Triangle file formats: `.node`, `.ele`, `.neigh`, `.poly`.
//!
//! ```text
//! NAME.node   n 2 1 1       vertex x y spacing marker      (marker: ring tag, 0 inside)
//! NAME.ele    m 3 1         triangle a b c domain           (CCW, as Triangle writes)
//!             m 6 1         (order 2) a b c, then the mid-edge nodes opposite a, b, c (Triangle's -o2)
//! NAME.neigh  m 3           triangle n0 n1 n2               (n_i opposite corner i, -1: none)
//! NAME.poly   0 2 1 1       (the vertices are those of NAME.node)
//!             s 1           segment a b marker             (each boundary edge once)
//!             h             hole x y                       (a point inside each hole)
//!             r             region x y domain -1           (a point in each domain)
//! ```
//!
//! Numbering starts at 1 by default, as Triangle's own output does, or at 0
//! with [`super::WriteOptions::index_base`] = 0 (Triangle detects the base
//! from the first vertex). The boundary markers are the ring tags 1, 2, ...
//! of the boundary rings in order of first appearance in
//! [`Mesh::boundary_edges`]; comment lines `# ring TAG: domain D ring R` at
//! the top of the `.poly` file say which ring each tag is, and
//! [`read_triangle`] reads them back. A node on several rings carries the
//! tag of the first. An edge shared by two domains is one segment (with the
//! first domain's ring tag).

use std::collections::{HashMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use super::{ring_tags, ExportError, Float, ReadBoundaryEdge, ReadMesh, WriteOptions};
use crate::mesh::Mesh;
use crate::NO_NEIGHBOR;

/// The four file names written for a target path (its extension replaced).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TriangleFiles {
    /// `NAME.node`: vertices, spacing attribute, boundary markers.
    pub node: PathBuf,
    /// `NAME.ele`: triangles with the domain as attribute.
    pub ele: PathBuf,
    /// `NAME.neigh`: the neighbours of each triangle.
    pub neigh: PathBuf,
    /// `NAME.poly`: boundary segments, hole points, region points.
    pub poly: PathBuf,
}

impl TriangleFiles {
    /// The files for `path` (`mesh.node` or just `mesh`).
    pub fn for_path(path: &Path) -> Self {
        Self {
            node: path.with_extension("node"),
            ele: path.with_extension("ele"),
            neigh: path.with_extension("neigh"),
            poly: path.with_extension("poly"),
        }
    }
}

/// Writes the four Triangle files for `path` (see [`TriangleFiles::for_path`]),
/// each through a temporary file renamed into place once all four are complete.
pub fn write_triangle_files(
    mesh: &Mesh,
    path: &Path,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    super::write_file(mesh, path, super::Format::Triangle, options)
}

pub(crate) fn write_files_atomic(
    mesh: &Mesh,
    path: &Path,
    options: &WriteOptions,
    cancel: Option<&AtomicBool>,
) -> Result<(), ExportError> {
    if mesh.neighbors.len() != mesh.triangles.len() {
        return Err(ExportError::InconsistentMesh(format!(
            "{} triangles but {} neighbour entries (the .neigh file needs them)",
            mesh.triangles.len(),
            mesh.neighbors.len()
        )));
    }
    let files = TriangleFiles::for_path(path);
    let base = options.index_base;
    type Body<'a> = Box<dyn Fn(&mut dyn Write) -> Result<(), ExportError> + 'a>;
    let bodies: [(&Path, Body<'_>); 4] = [
        (&files.node, Box::new(|w| write_node(mesh, w, base))),
        (&files.ele, Box::new(|w| write_ele(mesh, w, base))),
        (&files.neigh, Box::new(|w| write_neigh(mesh, w, base))),
        (&files.poly, Box::new(|w| write_poly(mesh, w, base))),
    ];
    let mut finished = Vec::new();
    for (target, body) in &bodies {
        let temporary = super::temporary_for(target)?;
        super::fill_temporary(&temporary, target, cancel, |file| {
            let mut w = std::io::BufWriter::with_capacity(1 << 16, file);
            body(&mut w)?;
            w.flush()?;
            Ok(())
        })?;
        finished.push((temporary, *target));
    }
    for (temporary, target) in finished {
        super::persist(temporary, target)?;
    }
    Ok(())
}

/// The node's boundary marker: the tag of the first ring it lies on, else 0.
fn node_markers(mesh: &Mesh, tags: &[u32]) -> Vec<u32> {
    let mut markers = vec![0u32; mesh.nodes.len()];
    for (edge, &tag) in mesh.boundary_edges.iter().zip(tags) {
        for v in edge.nodes {
            if markers[v as usize] == 0 {
                markers[v as usize] = tag;
            }
        }
    }
    markers
}

/// Writes `NAME.node`.
pub fn write_node(mesh: &Mesh, w: &mut dyn Write, base: u32) -> Result<(), ExportError> {
    let (_, tags) = ring_tags(mesh);
    let markers = node_markers(mesh, &tags);
    writeln!(
        w,
        "# psmesh {}: x y spacing boundary-marker",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(w, "{} 2 1 1", mesh.nodes.len())?;
    for (i, (&[x, y], &s)) in mesh.nodes.iter().zip(&mesh.node_spacing).enumerate() {
        writeln!(
            w,
            "{} {} {} {} {}",
            i as u64 + u64::from(base),
            Float(x),
            Float(y),
            Float(s),
            markers[i]
        )?;
    }
    Ok(())
}

/// Writes `NAME.ele`: 3 corners per triangle, or at order 2 the 6 nodes in
/// Triangle's own `-o2` order (the corners, then the mid-edge nodes
/// opposite corners 1, 2 and 3, that is of the edges 2-3, 3-1 and 1-2).
pub fn write_ele(mesh: &Mesh, w: &mut dyn Write, base: u32) -> Result<(), ExportError> {
    let b = u64::from(base);
    if !mesh.triangles6.is_empty() {
        writeln!(
            w,
            "# psmesh {}: counter-clockwise corners, then the mid-edge nodes opposite them, domain id",
            env!("CARGO_PKG_VERSION")
        )?;
        writeln!(w, "{} 6 1", mesh.triangles6.len())?;
        for (t, (six, &d)) in mesh
            .triangles6
            .iter()
            .zip(&mesh.triangle_domain)
            .enumerate()
        {
            // VTK order (mid-edge nodes of 0-1, 1-2, 2-0) to Triangle's.
            let nodes = [six[0], six[1], six[2], six[4], six[5], six[3]].map(|v| u64::from(v) + b);
            let [c0, c1, c2, m0, m1, m2] = nodes;
            writeln!(w, "{} {c0} {c1} {c2} {m0} {m1} {m2} {d}", t as u64 + b)?;
        }
        return Ok(());
    }
    writeln!(
        w,
        "# psmesh {}: counter-clockwise corners, domain id",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(w, "{} 3 1", mesh.triangles.len())?;
    for (t, (&[p, q, r], &d)) in mesh.triangles.iter().zip(&mesh.triangle_domain).enumerate() {
        let [p, q, r] = [p, q, r].map(|v| u64::from(v) + b);
        writeln!(w, "{} {p} {q} {r} {d}", t as u64 + b)?;
    }
    Ok(())
}

/// Writes `NAME.neigh`.
pub fn write_neigh(mesh: &Mesh, w: &mut dyn Write, base: u32) -> Result<(), ExportError> {
    writeln!(w, "{} 3", mesh.triangles.len())?;
    let b = i64::from(base);
    let index = |n: u32| {
        if n == NO_NEIGHBOR {
            -1
        } else {
            i64::from(n) + b
        }
    };
    for (t, n) in mesh.neighbors.iter().enumerate() {
        writeln!(
            w,
            "{} {} {} {}",
            t as i64 + b,
            index(n[0]),
            index(n[1]),
            index(n[2])
        )?;
    }
    Ok(())
}

/// Writes `NAME.poly`.
pub fn write_poly(mesh: &Mesh, w: &mut dyn Write, base: u32) -> Result<(), ExportError> {
    let (rings, tags) = ring_tags(mesh);
    writeln!(
        w,
        "# psmesh {}: boundary segments of the mesh in NAME.node",
        env!("CARGO_PKG_VERSION")
    )?;
    for (i, &(domain, ring)) in rings.iter().enumerate() {
        writeln!(w, "# ring {}: domain {domain} ring {ring}", i + 1)?;
    }
    writeln!(w, "0 2 1 1")?;
    let mut seen = HashSet::new();
    let segments: Vec<usize> = (0..mesh.boundary_edges.len())
        .filter(|&e| {
            let [a, b] = mesh.boundary_edges[e].nodes;
            seen.insert((a.min(b), a.max(b)))
        })
        .collect();
    writeln!(w, "{} 1", segments.len())?;
    let b = u64::from(base);
    for (s, &e) in segments.iter().enumerate() {
        let [p, q] = mesh.boundary_edges[e].nodes;
        writeln!(
            w,
            "{} {} {} {}",
            s as u64 + b,
            u64::from(p) + b,
            u64::from(q) + b,
            tags[e]
        )?;
    }
    let holes = hole_points(mesh);
    writeln!(w, "{}", holes.len())?;
    for (h, [x, y]) in holes.iter().enumerate() {
        writeln!(w, "{} {} {}", h as u64 + b, Float(*x), Float(*y))?;
    }
    let mut regions: Vec<(i32, usize)> = Vec::new();
    for (t, &d) in mesh.triangle_domain.iter().enumerate() {
        if !regions.iter().any(|r| r.0 == d) {
            regions.push((d, t));
        }
    }
    writeln!(w, "{}", regions.len())?;
    for (r, &(d, t)) in regions.iter().enumerate() {
        let [x, y] = centroid(mesh, t);
        writeln!(w, "{} {} {} {d} -1", r as u64 + b, Float(x), Float(y))?;
    }
    Ok(())
}

fn centroid(mesh: &Mesh, t: usize) -> [f64; 2] {
    let [a, b, c] = mesh.triangles[t].map(|v| mesh.nodes[v as usize]);
    // From differences to one corner: exact enough at UTM coordinates.
    [
        a[0] + ((b[0] - a[0]) + (c[0] - a[0])) / 3.0,
        a[1] + ((b[1] - a[1]) + (c[1] - a[1])) / 3.0,
    ]
}

/// One point inside each hole: an inner ring (ring > 0) with no triangle on
/// the right of any of its edges is a hole's boundary; the point sits just to
/// the right of the middle of its longest edge (a thousandth of its length off).
fn hole_points(mesh: &Mesh) -> Vec<[f64; 2]> {
    let mut directed = HashSet::new();
    for t in &mesh.triangles {
        for i in 0..3 {
            directed.insert((t[i], t[(i + 1) % 3]));
        }
    }
    let mut groups: HashMap<(i32, u32), (bool, f64, [u32; 2])> = HashMap::new();
    let mut order = Vec::new();
    for e in &mesh.boundary_edges {
        if e.domain == 0 || e.ring == 0 {
            continue;
        }
        let [a, b] = e.nodes;
        let [pa, pb] = [mesh.nodes[a as usize], mesh.nodes[b as usize]];
        let length = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
        let entry = groups.entry((e.domain, e.ring)).or_insert_with(|| {
            order.push((e.domain, e.ring));
            (true, -1.0, [a, b])
        });
        entry.0 &= !directed.contains(&(b, a));
        if length > entry.1 {
            entry.1 = length;
            entry.2 = [a, b];
        }
    }
    order
        .iter()
        .filter_map(|key| {
            let (empty, length, [a, b]) = groups[key];
            if !empty || length <= 0.0 {
                return None;
            }
            let [pa, pb] = [mesh.nodes[a as usize], mesh.nodes[b as usize]];
            let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
            // Right of a->b is (dy, -dx).
            Some([pa[0] + 0.5 * dx + 1e-3 * dy, pa[1] + 0.5 * dy - 1e-3 * dx])
        })
        .collect()
}

fn malformed(file: &str, detail: impl Into<String>) -> ExportError {
    ExportError::Malformed {
        format: "triangle",
        detail: format!("{file}: {}", detail.into()),
    }
}

/// The records of a Triangle file: lines without comments (`#` to the end)
/// and without blank lines, split into words.
fn records(text: &str) -> Vec<Vec<&str>> {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .map(|l| l.split_ascii_whitespace().collect::<Vec<_>>())
        .filter(|words| !words.is_empty())
        .collect()
}

fn number<T: std::str::FromStr>(
    file: &str,
    words: &[&str],
    k: usize,
    what: &str,
) -> Result<T, ExportError> {
    let word = words
        .get(k)
        .ok_or_else(|| malformed(file, format!("record {words:?} has no {what}")))?;
    word.parse()
        .map_err(|_| malformed(file, format!("{what} is {word:?} in record {words:?}")))
}

/// Reads the Triangle files of `path` (`NAME.node`, `NAME.ele`, and
/// `NAME.poly` when it exists).
pub fn read_triangle_files(path: &Path) -> Result<ReadMesh, ExportError> {
    let files = TriangleFiles::for_path(path);
    let read = |p: &Path| {
        std::fs::read_to_string(p).map_err(|source| ExportError::Io {
            action: "read",
            path: p.to_path_buf(),
            source,
        })
    };
    let poly = if files.poly.exists() {
        Some(read(&files.poly)?)
    } else {
        None
    };
    read_triangle(&read(&files.node)?, &read(&files.ele)?, poly.as_deref())
}

/// Reads the text of a `.node` and an `.ele` file (and of a `.poly` file for
/// the boundary edges) as psmesh writes them: the index base is taken from
/// the first vertex, the first vertex attribute is the spacing, the first
/// triangle attribute the domain.
pub fn read_triangle(node: &str, ele: &str, poly: Option<&str>) -> Result<ReadMesh, ExportError> {
    let node_records = records(node);
    let header = node_records
        .first()
        .ok_or_else(|| malformed(".node", "empty file"))?;
    let count: usize = number(".node", header, 0, "the number of vertices")?;
    let attributes: usize = number(".node", header, 2, "the number of attributes")?;
    if node_records.len() != count + 1 {
        return Err(malformed(
            ".node",
            format!(
                "{} vertex records, {count} declared",
                node_records.len() - 1
            ),
        ));
    }
    let base: i64 = match node_records.get(1) {
        Some(first) => number(".node", first, 0, "the first vertex number")?,
        None => 1,
    };
    if base != 0 && base != 1 {
        return Err(malformed(
            ".node",
            format!("first vertex number {base}, 0 or 1 expected"),
        ));
    }
    let mut mesh = ReadMesh::default();
    for (i, words) in node_records[1..].iter().enumerate() {
        let id: i64 = number(".node", words, 0, "a vertex number")?;
        if id != i as i64 + base {
            return Err(malformed(".node", format!("vertex {id} out of order")));
        }
        mesh.nodes.push([
            number(".node", words, 1, "x")?,
            number(".node", words, 2, "y")?,
        ]);
        if attributes > 0 {
            mesh.node_spacing
                .push(number(".node", words, 3, "the spacing")?);
        }
    }
    let vertex = |file: &str, words: &[&str], k: usize| -> Result<u32, ExportError> {
        let v: i64 = number(file, words, k, "a vertex number")?;
        let index = v - base;
        if index < 0 || index >= count as i64 {
            return Err(malformed(file, format!("vertex {v} does not exist")));
        }
        Ok(index as u32)
    };
    let ele_records = records(ele);
    let header = ele_records
        .first()
        .ok_or_else(|| malformed(".ele", "empty file"))?;
    let triangles: usize = number(".ele", header, 0, "the number of triangles")?;
    let corners: usize = number(".ele", header, 1, "the nodes per triangle")?;
    if corners != 3 || ele_records.len() != triangles + 1 {
        return Err(malformed(
            ".ele",
            "3 corners per triangle and one record each expected",
        ));
    }
    for words in &ele_records[1..] {
        mesh.triangles.push([
            vertex(".ele", words, 1)?,
            vertex(".ele", words, 2)?,
            vertex(".ele", words, 3)?,
        ]);
        mesh.triangle_domain
            .push(number(".ele", words, 4, "the domain")?);
    }
    if let Some(poly) = poly {
        let mut names: HashMap<u32, (i32, u32)> = HashMap::new();
        for line in poly.lines() {
            let words: Vec<&str> = line.split_ascii_whitespace().collect();
            if let ["#", "ring", tag, "domain", d, "ring", r] = words.as_slice() {
                if let (Ok(tag), Ok(d), Ok(r)) =
                    (tag.trim_end_matches(':').parse(), d.parse(), r.parse())
                {
                    names.insert(tag, (d, r));
                }
            }
        }
        let poly_records = records(poly);
        let segments: usize = match poly_records.get(1) {
            Some(words) => number(".poly", words, 0, "the number of segments")?,
            None => return Err(malformed(".poly", "no segment header")),
        };
        let rows = poly_records
            .get(2..2 + segments)
            .ok_or_else(|| malformed(".poly", "fewer segments than declared"))?;
        for words in rows {
            let marker: u32 = number(".poly", words, 3, "a boundary marker")?;
            let (domain, ring) = names.get(&marker).copied().unwrap_or((0, marker));
            mesh.boundary_edges.push(ReadBoundaryEdge {
                nodes: [vertex(".poly", words, 1)?, vertex(".poly", words, 2)?],
                domain,
                ring,
                edge: 0,
            });
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_and_one_based_files_read_back() {
        let mesh = Mesh {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            node_spacing: vec![0.5; 3],
            triangles: vec![[0, 1, 2]],
            triangle_domain: vec![4],
            neighbors: vec![[NO_NEIGHBOR; 3]],
            ..Mesh::default()
        };
        for base in [0, 1] {
            let (mut node, mut ele, mut poly) = (Vec::new(), Vec::new(), Vec::new());
            write_node(&mesh, &mut node, base).unwrap();
            write_ele(&mesh, &mut ele, base).unwrap();
            write_poly(&mesh, &mut poly, base).unwrap();
            let text = |b: &[u8]| String::from_utf8(b.to_vec()).unwrap();
            let back = read_triangle(&text(&node), &text(&ele), Some(&text(&poly))).unwrap();
            assert_eq!(back.nodes, mesh.nodes);
            assert_eq!(back.triangles, mesh.triangles);
            assert_eq!(back.triangle_domain, mesh.triangle_domain);
            assert!(text(&node)
                .lines()
                .nth(2)
                .unwrap()
                .starts_with(&base.to_string()));
        }
    }

    #[test]
    fn bad_vertex_numbers_are_errors() {
        let node = "3 2 1 1\n1 0 0 1 0\n2 1 0 1 0\n3 0 1 1 0\n";
        assert!(read_triangle(node, "1 3 1\n1 1 2 4 1\n", None).is_err());
        assert!(read_triangle(node, "1 3 1\n1 1 2 x 1\n", None).is_err());
        assert!(read_triangle("2 2 1 1\n1 0 0 1 0\n", "0 3 1\n", None).is_err());
        assert!(read_triangle(node, "1 3 1\n1 1 2 3 1\n", None).is_ok());
    }
}
