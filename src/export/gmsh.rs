//! Gmsh MSH files, ASCII, version 4.1 (the default) and 2.2.
//!
//! ```text
//! $MeshFormat      4.1 0 8  (or 2.2 0 8)
//! $PhysicalNames   dim 2: tag = domain id, name "domain_<id>"
//!                  dim 1: tag 1, 2, ... per boundary ring, name "domain_<id>_ring_<r>"
//!                         ("embedded_line_<k>" for an embedded line)
//! $Entities        (4.1) one surface per domain, one curve per ring, each
//!                  with its bounding box and its physical tag
//! $Nodes           tags 1..n, z = 0; (4.1) one block on the first surface
//! $Elements        triangles (type 2; order 2: type 9, the six nodes of
//!                  Mesh::triangles6) tags 1..m in mesh order, in one block per
//!                  domain; boundary edges (type 1; order 2: type 8, the ends
//!                  then the mid-edge node) tags m+1..m+b in
//!                  Mesh::boundary_edges order, one block per ring; (2.2) the
//!                  tags are physical, elementary
//! $NodeData        view "spacing": Mesh::node_spacing per node
//! ```
//!
//! Coordinates are written in shortest round-trip form, so [`read_msh`]
//! gives back bitwise the nodes and spacings written. An edge shared by two
//! domains is one line element per domain (each ring keeps its own). The
//! edge position within a ring ([`crate::BoundaryEdge::edge`]) is not kept:
//! read-back edges have `edge` 0.

use std::collections::HashMap;
use std::io::{self, Write};
use std::path::Path;

use super::{
    parse_ring_name, ring_name, ring_tags, ExportError, Float, ReadBoundaryEdge, ReadMesh,
};
use crate::mesh::Mesh;

/// The MSH file version written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MshVersion {
    /// MSH 4.1, Gmsh's current format (the default for `.msh`).
    V41,
    /// MSH 2.2, for older readers.
    V22,
}

/// Writes `mesh` as an ASCII MSH file of `version` to `out`.
pub fn write_msh<W: Write>(mesh: &Mesh, out: W, version: MshVersion) -> Result<(), ExportError> {
    let format = match version {
        MshVersion::V41 => super::Format::Msh41,
        MshVersion::V22 => super::Format::Msh22,
    };
    super::write_to(mesh, out, format, &super::WriteOptions::default())
}

/// The domain ids in order of first appearance.
fn domains_of(mesh: &Mesh) -> Vec<i32> {
    let mut seen = std::collections::HashSet::new();
    mesh.triangle_domain
        .iter()
        .copied()
        .filter(|d| seen.insert(*d))
        .collect()
}

/// Bounding box of the nodes of a set of elements.
fn bounds(mesh: &Mesh, nodes: impl Iterator<Item = u32>) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for v in nodes {
        let [x, y] = mesh.nodes[v as usize];
        b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    }
    if b[0] > b[2] {
        [0.0; 4]
    } else {
        b
    }
}

pub(crate) fn write_checked<W: Write>(
    mesh: &Mesh,
    w: &mut W,
    version: MshVersion,
) -> Result<(), ExportError> {
    let domains = domains_of(mesh);
    let (rings, edge_tags) = ring_tags(mesh);
    let m = mesh.triangles.len();
    let n = mesh.nodes.len();
    let b = mesh.boundary_edges.len();
    // Order 2: 6-node triangles (type 9) and 3-node lines (type 8, ends then middle).
    let mids = super::boundary_mid_nodes(mesh);
    let (triangle_type, line_type) = if mids.is_some() { (9, 8) } else { (2, 1) };
    let triangle_nodes = |t: usize| -> String {
        let nodes: &[u32] = match mesh.triangles6.get(t) {
            Some(six) => six,
            None => &mesh.triangles[t],
        };
        nodes
            .iter()
            .map(|v| (v + 1).to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let line_nodes = |e: usize| -> String {
        let [p, q] = mesh.boundary_edges[e].nodes;
        match &mids {
            Some(mid) => format!("{} {} {}", p + 1, q + 1, mid[e].wrapping_add(1)),
            None => format!("{} {}", p + 1, q + 1),
        }
    };

    let version_line = match version {
        MshVersion::V41 => "4.1 0 8",
        MshVersion::V22 => "2.2 0 8",
    };
    writeln!(w, "$MeshFormat\n{version_line}\n$EndMeshFormat")?;
    writeln!(w, "$PhysicalNames\n{}", domains.len() + rings.len())?;
    for (tag, &(domain, ring)) in rings.iter().enumerate() {
        writeln!(w, "1 {} \"{}\"", tag + 1, ring_name(domain, ring))?;
    }
    for d in &domains {
        writeln!(w, "2 {d} \"domain_{d}\"")?;
    }
    writeln!(w, "$EndPhysicalNames")?;

    // Triangles per domain entity (surface tag = position + 1), lines per ring curve.
    let surface_of: HashMap<i32, usize> =
        domains.iter().enumerate().map(|(i, &d)| (d, i)).collect();
    let mut triangles_of = vec![Vec::new(); domains.len()];
    for (t, d) in mesh.triangle_domain.iter().enumerate() {
        triangles_of[surface_of[d]].push(t);
    }
    let mut lines_of = vec![Vec::new(); rings.len()];
    for (e, &tag) in edge_tags.iter().enumerate() {
        lines_of[tag as usize - 1].push(e);
    }

    match version {
        MshVersion::V41 => {
            writeln!(w, "$Entities\n0 {} {} 0", rings.len(), domains.len())?;
            for (i, lines) in lines_of.iter().enumerate() {
                let [x0, y0, x1, y1] = bounds(
                    mesh,
                    lines.iter().flat_map(|&e| mesh.boundary_edges[e].nodes),
                );
                writeln!(
                    w,
                    "{} {} {} 0 {} {} 0 1 {} 0",
                    i + 1,
                    Float(x0),
                    Float(y0),
                    Float(x1),
                    Float(y1),
                    i + 1
                )?;
            }
            for (i, triangles) in triangles_of.iter().enumerate() {
                let [x0, y0, x1, y1] =
                    bounds(mesh, triangles.iter().flat_map(|&t| mesh.triangles[t]));
                writeln!(
                    w,
                    "{} {} {} 0 {} {} 0 1 {} 0",
                    i + 1,
                    Float(x0),
                    Float(y0),
                    Float(x1),
                    Float(y1),
                    domains[i]
                )?;
            }
            writeln!(w, "$EndEntities")?;

            writeln!(w, "$Nodes")?;
            if n == 0 {
                writeln!(w, "0 0 0 0")?;
            } else {
                let entity = if domains.is_empty() { 0 } else { 1 };
                writeln!(w, "1 {n} 1 {n}\n2 {entity} 0 {n}")?;
                for tag in 1..=n {
                    writeln!(w, "{tag}")?;
                }
                for &[x, y] in &mesh.nodes {
                    writeln!(w, "{} {} 0", Float(x), Float(y))?;
                }
            }
            writeln!(w, "$EndNodes")?;

            writeln!(w, "$Elements")?;
            let blocks = triangles_of.len() + lines_of.len();
            let (min_tag, max_tag) = if m + b == 0 { (0, 0) } else { (1, m + b) };
            writeln!(w, "{blocks} {} {min_tag} {max_tag}", m + b)?;
            for (i, triangles) in triangles_of.iter().enumerate() {
                writeln!(w, "2 {} {triangle_type} {}", i + 1, triangles.len())?;
                for &t in triangles {
                    writeln!(w, "{} {}", t + 1, triangle_nodes(t))?;
                }
            }
            for (i, lines) in lines_of.iter().enumerate() {
                writeln!(w, "1 {} {line_type} {}", i + 1, lines.len())?;
                for &e in lines {
                    writeln!(w, "{} {}", m + e + 1, line_nodes(e))?;
                }
            }
            writeln!(w, "$EndElements")?;
        }
        MshVersion::V22 => {
            writeln!(w, "$Nodes\n{n}")?;
            for (i, &[x, y]) in mesh.nodes.iter().enumerate() {
                writeln!(w, "{} {} {} 0", i + 1, Float(x), Float(y))?;
            }
            writeln!(w, "$EndNodes")?;
            writeln!(w, "$Elements\n{}", m + b)?;
            for t in 0..m {
                let domain = mesh.triangle_domain[t];
                let entity = surface_of[&domain] + 1;
                writeln!(
                    w,
                    "{} {triangle_type} 2 {domain} {entity} {}",
                    t + 1,
                    triangle_nodes(t)
                )?;
            }
            for (e, &tag) in edge_tags.iter().enumerate() {
                writeln!(
                    w,
                    "{} {line_type} 2 {tag} {tag} {}",
                    m + e + 1,
                    line_nodes(e)
                )?;
            }
            writeln!(w, "$EndElements")?;
        }
    }

    // One view, one time step, one component per node.
    writeln!(w, "$NodeData\n1\n\"spacing\"\n1\n0\n3\n0\n1\n{n}")?;
    for (i, &s) in mesh.node_spacing.iter().enumerate() {
        writeln!(w, "{} {}", i + 1, Float(s))?;
    }
    writeln!(w, "$EndNodeData")?;
    Ok(())
}

fn malformed(detail: impl Into<String>) -> ExportError {
    ExportError::Malformed {
        format: "msh",
        detail: detail.into(),
    }
}

/// Reads a `.msh` file (4.1 or 2.2, ASCII) written by psmesh back.
pub fn read_msh_file(path: &Path) -> Result<ReadMesh, ExportError> {
    let bytes = std::fs::read(path).map_err(|source| ExportError::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    read_msh(&bytes[..])
}

/// The sections of a file: name -> lines between `$Name` and `$EndName`.
fn sections(text: &str) -> Result<HashMap<&str, Vec<&str>>, ExportError> {
    let mut out: HashMap<&str, Vec<&str>> = HashMap::new();
    let mut current: Option<(&str, Vec<&str>)> = None;
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        if let Some(name) = line.strip_prefix("$End") {
            match current.take() {
                Some((open, lines)) if open == name => {
                    out.insert(open, lines);
                }
                _ => {
                    return Err(malformed(format!(
                        "line {}: unexpected $End{name}",
                        number + 1
                    )))
                }
            }
        } else if let Some(name) = line.strip_prefix('$') {
            if let Some((open, _)) = &current {
                return Err(malformed(format!(
                    "line {}: ${name} inside ${open}",
                    number + 1
                )));
            }
            current = Some((name, Vec::new()));
        } else if let Some((_, lines)) = &mut current {
            if !line.is_empty() {
                lines.push(line);
            }
        }
    }
    if let Some((open, _)) = current {
        return Err(malformed(format!("${open} is not closed")));
    }
    Ok(out)
}

/// Whitespace-separated numbers of a section, read in order.
struct Tokens<'a> {
    section: &'static str,
    words: Box<dyn Iterator<Item = &'a str> + 'a>,
}

impl<'a> Tokens<'a> {
    fn new(section: &'static str, lines: &'a [&'a str]) -> Self {
        Self {
            section,
            words: Box::new(lines.iter().flat_map(|l| l.split_ascii_whitespace())),
        }
    }

    fn next<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, ExportError> {
        let word = self
            .words
            .next()
            .ok_or_else(|| malformed(format!("${} ends before {what}", self.section)))?;
        word.parse()
            .map_err(|_| malformed(format!("${}: {what} is {word:?}", self.section)))
    }

    /// A count that `limit` bounds (so a corrupt count cannot allocate the world).
    fn count(&mut self, what: &str, limit: usize) -> Result<usize, ExportError> {
        let value: usize = self.next(what)?;
        if value > limit {
            return Err(malformed(format!(
                "${}: {what} {value} is too large",
                self.section
            )));
        }
        Ok(value)
    }
}

/// Reads an ASCII MSH file of version 4.1 or 2.2 as psmesh writes them:
/// nodes, triangles (ordered by element tag) with their physical tag as
/// domain, line elements whose physical group is named like a ring
/// (`domain_<id>_ring_<r>`, `embedded_line_<k>`) as boundary edges, and the
/// `spacing` node data when present.
pub fn read_msh<R: io::Read>(mut input: R) -> Result<ReadMesh, ExportError> {
    let mut text = String::new();
    input
        .read_to_string(&mut text)
        .map_err(|e| malformed(format!("not UTF-8 text: {e}")))?;
    let limit = text.len();
    let sections = sections(&text)?;
    let get = |name: &'static str| {
        sections
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| malformed(format!("no ${name} section")))
    };
    let format_line = get("MeshFormat")?.first().copied().unwrap_or("");
    let version = format_line.split_ascii_whitespace().next().unwrap_or("");
    let (v41, file_type) = match version {
        "4.1" => (true, format_line.split_ascii_whitespace().nth(1)),
        "2.2" => (false, format_line.split_ascii_whitespace().nth(1)),
        other => {
            return Err(ExportError::Unsupported {
                format: "msh",
                detail: format!("version {other:?}; 4.1 and 2.2 are read"),
            })
        }
    };
    if file_type != Some("0") {
        return Err(ExportError::Unsupported {
            format: "msh",
            detail: "binary MSH files".to_owned(),
        });
    }

    let mut names: HashMap<(u32, i64), String> = HashMap::new();
    if let Some(lines) = sections.get("PhysicalNames") {
        for line in lines.iter().skip(1) {
            let mut parts = line.splitn(3, char::is_whitespace);
            let dim = parts.next().and_then(|d| d.parse().ok());
            let tag = parts.next().and_then(|t| t.parse().ok());
            let name = parts.next().map(|n| n.trim().trim_matches('"').to_owned());
            match (dim, tag, name) {
                (Some(dim), Some(tag), Some(name)) => {
                    names.insert((dim, tag), name);
                }
                _ => return Err(malformed(format!("$PhysicalNames line {line:?}"))),
            }
        }
    }

    // (dim, entity tag) -> physical tag (4.1 only; 2.2 has it per element).
    let mut physical: HashMap<(u32, i64), i64> = HashMap::new();
    if v41 {
        let lines = get("Entities")?;
        let mut t = Tokens::new("Entities", lines);
        let counts = [
            t.count("the number of points", limit)?,
            t.count("the number of curves", limit)?,
            t.count("the number of surfaces", limit)?,
            t.count("the number of volumes", limit)?,
        ];
        for (dim, &count) in counts.iter().enumerate() {
            for _ in 0..count {
                let tag: i64 = t.next("an entity tag")?;
                let coordinates = if dim == 0 { 3 } else { 6 };
                for _ in 0..coordinates {
                    t.next::<f64>("a bounding box coordinate")?;
                }
                let tags = t.count("the number of physical tags", limit)?;
                for k in 0..tags {
                    let p: i64 = t.next("a physical tag")?;
                    if k == 0 {
                        physical.insert((dim as u32, tag), p);
                    }
                }
                if dim > 0 {
                    let bounding = t.count("the number of bounding entities", limit)?;
                    for _ in 0..bounding {
                        t.next::<i64>("a bounding entity")?;
                    }
                }
            }
        }
    }

    // Nodes: tag -> position in the file.
    let mut node_tags: Vec<u64> = Vec::new();
    let mut nodes: Vec<[f64; 2]> = Vec::new();
    {
        let lines = get("Nodes")?;
        let mut t = Tokens::new("Nodes", lines);
        let read_xyz = |t: &mut Tokens<'_>| -> Result<[f64; 2], ExportError> {
            let x = t.next("x")?;
            let y = t.next("y")?;
            let z: f64 = t.next("z")?;
            if z != 0.0 {
                return Err(ExportError::Unsupported {
                    format: "msh",
                    detail: format!("a node has z = {z}; psmesh meshes are planar"),
                });
            }
            Ok([x, y])
        };
        if v41 {
            let blocks = t.count("the number of node blocks", limit)?;
            let total = t.count("the number of nodes", limit)?;
            t.next::<u64>("the smallest node tag")?;
            t.next::<u64>("the largest node tag")?;
            for _ in 0..blocks {
                t.next::<u32>("an entity dimension")?;
                t.next::<i64>("an entity tag")?;
                let parametric: u32 = t.next("the parametric flag")?;
                if parametric != 0 {
                    return Err(malformed("parametric nodes"));
                }
                let count = t.count("the number of nodes in a block", limit)?;
                let first = node_tags.len();
                for _ in 0..count {
                    node_tags.push(t.next("a node tag")?);
                }
                for _ in first..node_tags.len() {
                    nodes.push(read_xyz(&mut t)?);
                }
            }
            if nodes.len() != total {
                return Err(malformed(format!(
                    "{} nodes in the blocks, {total} declared",
                    nodes.len()
                )));
            }
        } else {
            let total = t.count("the number of nodes", limit)?;
            for _ in 0..total {
                node_tags.push(t.next("a node tag")?);
                nodes.push(read_xyz(&mut t)?);
            }
        }
    }
    let index_of: HashMap<u64, u32> = node_tags
        .iter()
        .enumerate()
        .map(|(i, &tag)| (tag, i as u32))
        .collect();
    if index_of.len() != node_tags.len() {
        return Err(malformed("a node tag is used twice"));
    }
    let node = |tag: u64| {
        index_of.get(&tag).copied().ok_or_else(|| {
            malformed(format!(
                "an element refers to node {tag}, which is not defined"
            ))
        })
    };

    // Elements: (element tag, type, physical tag, node tags).
    let mut elements: Vec<(u64, u32, i64, Vec<u32>)> = Vec::new();
    {
        let lines = get("Elements")?;
        let mut t = Tokens::new("Elements", lines);
        let corners = |kind: u32| match kind {
            1 => Ok(2),
            2 => Ok(3),
            15 => Ok(1),
            other => Err(ExportError::Unsupported {
                format: "msh",
                detail: format!("element type {other}; lines (1) and triangles (2) are read"),
            }),
        };
        if v41 {
            let blocks = t.count("the number of element blocks", limit)?;
            t.count("the number of elements", limit)?;
            t.next::<u64>("the smallest element tag")?;
            t.next::<u64>("the largest element tag")?;
            for _ in 0..blocks {
                let dim: u32 = t.next("an entity dimension")?;
                let entity: i64 = t.next("an entity tag")?;
                let kind: u32 = t.next("an element type")?;
                let count = t.count("the number of elements in a block", limit)?;
                let k = corners(kind)?;
                let tag = physical.get(&(dim, entity)).copied().unwrap_or(0);
                for _ in 0..count {
                    let id: u64 = t.next("an element tag")?;
                    let mut v = Vec::with_capacity(k);
                    for _ in 0..k {
                        v.push(node(t.next("an element node")?)?);
                    }
                    elements.push((id, kind, tag, v));
                }
            }
        } else {
            let total = t.count("the number of elements", limit)?;
            for _ in 0..total {
                let id: u64 = t.next("an element tag")?;
                let kind: u32 = t.next("an element type")?;
                let k = corners(kind)?;
                let tags = t.count("the number of element tags", limit)?;
                let mut tag = 0;
                for i in 0..tags {
                    let value: i64 = t.next("an element tag value")?;
                    if i == 0 {
                        tag = value;
                    }
                }
                let mut v = Vec::with_capacity(k);
                for _ in 0..k {
                    v.push(node(t.next("an element node")?)?);
                }
                elements.push((id, kind, tag, v));
            }
        }
    }
    elements.sort_by_key(|e| e.0);

    let mut mesh = ReadMesh {
        nodes,
        ..ReadMesh::default()
    };
    for (id, kind, tag, v) in elements {
        match kind {
            2 => {
                mesh.triangles.push([v[0], v[1], v[2]]);
                mesh.triangle_domain.push(
                    i32::try_from(tag)
                        .map_err(|_| malformed(format!("element {id} has physical tag {tag}")))?,
                );
            }
            1 => {
                let (domain, ring) = names
                    .get(&(1, tag))
                    .and_then(|name| parse_ring_name(name))
                    .unwrap_or((0, tag.max(0) as u32));
                mesh.boundary_edges.push(ReadBoundaryEdge {
                    nodes: [v[0], v[1]],
                    domain,
                    ring,
                    edge: 0,
                });
            }
            _ => {}
        }
    }

    // The "spacing" node data, when present.
    if let Some(lines) = sections.get("NodeData") {
        if lines.get(1).map(|l| l.trim_matches('"')) == Some("spacing") {
            let mut t = Tokens::new("NodeData", lines);
            let strings = t.count("the number of string tags", limit)?;
            for _ in 0..strings {
                t.next::<String>("a string tag")?;
            }
            let reals = t.count("the number of real tags", limit)?;
            for _ in 0..reals {
                t.next::<f64>("a real tag")?;
            }
            let integers = t.count("the number of integer tags", limit)?;
            let mut values = Vec::new();
            for _ in 0..integers {
                values.push(t.next::<usize>("an integer tag")?);
            }
            let count = values.get(2).copied().unwrap_or(0).min(limit);
            let mut spacing = vec![f64::NAN; mesh.nodes.len()];
            for _ in 0..count {
                let tag: u64 = t.next("a node tag")?;
                let value: f64 = t.next("a spacing")?;
                spacing[node(tag)? as usize] = value;
            }
            if spacing.iter().any(|s| s.is_nan()) {
                return Err(malformed("spacing node data do not cover every node"));
            }
            mesh.node_spacing = spacing;
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::BoundaryEdge;

    fn square() -> Mesh {
        Mesh {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0 / 3.0]],
            node_spacing: vec![0.5, 0.25, 1e-300, 2.0],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_domain: vec![2, 5],
            boundary_edges: vec![
                BoundaryEdge {
                    nodes: [0, 1],
                    domain: 2,
                    ring: 0,
                    edge: 0,
                },
                BoundaryEdge {
                    nodes: [2, 0],
                    domain: 2,
                    ring: 0,
                    edge: 1,
                },
                BoundaryEdge {
                    nodes: [0, 2],
                    domain: 5,
                    ring: 0,
                    edge: 2,
                },
            ],
            ..Mesh::default()
        }
    }

    #[test]
    fn both_versions_round_trip() {
        let mesh = square();
        for version in [MshVersion::V41, MshVersion::V22] {
            let mut bytes = Vec::new();
            write_msh(&mesh, &mut bytes, version).unwrap();
            let back = read_msh(&bytes[..]).unwrap_or_else(|e| {
                panic!("{version:?}: {e}\n{}", String::from_utf8_lossy(&bytes))
            });
            assert_eq!(back.nodes, mesh.nodes, "{version:?}");
            assert_eq!(back.node_spacing, mesh.node_spacing, "{version:?}");
            assert_eq!(back.triangles, mesh.triangles, "{version:?}");
            assert_eq!(back.triangle_domain, mesh.triangle_domain, "{version:?}");
            let edges: Vec<_> = back
                .boundary_edges
                .iter()
                .map(|e| (e.nodes, e.domain, e.ring))
                .collect();
            assert_eq!(edges, vec![([0, 1], 2, 0), ([2, 0], 2, 0), ([0, 2], 5, 0)]);
        }
    }

    #[test]
    fn truncated_files_are_errors() {
        let mut bytes = Vec::new();
        write_msh(&square(), &mut bytes, MshVersion::V41).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        let cut = text.find("$EndElements").unwrap();
        for length in (0..cut).step_by(7) {
            assert!(
                read_msh(&text.as_bytes()[..length]).is_err(),
                "prefix {length}"
            );
        }
    }
}
