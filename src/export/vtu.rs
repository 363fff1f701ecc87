//! VTK XML unstructured grid (`.vtu`), ASCII encoding.
//!
//! What [`write_vtu`] writes, in the order VTK's own writers use:
//!
//! ```text
//! <VTKFile type="UnstructuredGrid">
//!   <Piece NumberOfPoints=n NumberOfCells=m>
//!     PointData  spacing       Float64 x n      Mesh::node_spacing
//!     CellData   domain        Int32   x m      Mesh::triangle_domain
//!     Points     Points        Float64 x 3n     (x, y, 0) per node
//!     Cells      connectivity  Int64   x 3m     Mesh::triangles, 0-based, CCW
//!                offsets       Int64   x m      3, 6, 9, ...
//!                types         UInt8   x m      5 (VTK_TRIANGLE)
//! ```
//!
//! Floats are written in Rust's shortest round-trip form, so [`read_vtu`] gives
//! back bitwise the values that were written. ASCII rather than appended
//! binary: the files diff and grep, and writing stays well under a second per
//! million triangles (see `benches/mesh_throughput.rs`).

use std::fmt;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::mesh::Mesh;

/// VTK cell type number of a linear triangle.
const VTK_TRIANGLE: u8 = 5;

/// Values of `types` written per line: keeps lines short without one line per cell.
const TYPES_PER_LINE: usize = 64;

/// Why a `.vtu` file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum VtuError {
    /// The operating system refused a read, write, create or rename.
    #[error("I/O error: {0}")]
    Io(#[from] io::Error),
    /// The mesh given to the writer breaks one of the [`Mesh`] invariants.
    #[error("mesh cannot be written: {detail}")]
    InconsistentMesh {
        /// Which array and which entry.
        detail: String,
    },
    /// The file is not a well-formed `.vtu` file as [`write_vtu`] writes them.
    #[error("malformed .vtu file: {detail}")]
    Malformed {
        /// What is wrong and where (element, array, value index).
        detail: String,
    },
    /// The file is well formed but holds something [`read_vtu`] does not read
    /// (binary or appended data, several pieces, cells other than triangles, z != 0).
    #[error("unsupported .vtu content: {detail}")]
    Unsupported {
        /// What is not supported and where.
        detail: String,
    },
}

fn malformed(detail: impl Into<String>) -> VtuError {
    VtuError::Malformed {
        detail: detail.into(),
    }
}

fn unsupported(detail: impl Into<String>) -> VtuError {
    VtuError::Unsupported {
        detail: detail.into(),
    }
}

fn inconsistent(detail: impl Into<String>) -> VtuError {
    VtuError::InconsistentMesh {
        detail: detail.into(),
    }
}

/// A triangle mesh as read back from a `.vtu` file: the arrays [`write_vtu`]
/// writes, with the same names and invariants as in [`Mesh`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VtuMesh {
    /// Node coordinates (x, y); the file's z is checked to be 0.
    pub nodes: Vec<[f64; 2]>,
    /// Point array `spacing`, one value per node.
    pub node_spacing: Vec<f64>,
    /// Triangles: three 0-based node indices each, in file order.
    pub triangles: Vec<[u32; 3]>,
    /// Cell array `domain`, one value per triangle.
    pub triangle_domain: Vec<i32>,
}

/// Writes `mesh` as an ASCII VTK XML unstructured grid to `out`.
///
/// The output is buffered here, so `out` may be an unbuffered [`fs::File`].
/// The mesh is checked first (array lengths agree, node indices in range,
/// coordinates and spacings finite); nothing is written when a check fails.
///
/// ```
/// use psmesh::export::{read_vtu, write_vtu};
/// use psmesh::Mesh;
/// let mesh = Mesh {
///     nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
///     node_spacing: vec![0.5; 3],
///     triangles: vec![[0, 1, 2]],
///     triangle_domain: vec![1],
///     ..Mesh::default()
/// };
/// let mut bytes = Vec::new();
/// write_vtu(&mesh, &mut bytes).unwrap();
/// let back = read_vtu(&bytes[..]).unwrap();
/// assert_eq!(back.triangles, mesh.triangles);
/// ```
pub fn write_vtu<W: Write>(mesh: &Mesh, out: W) -> Result<(), VtuError> {
    check_mesh(mesh)?;
    let mut w = BufWriter::with_capacity(1 << 16, out);
    write_checked(mesh, &mut w)?;
    w.flush()?;
    Ok(())
}

/// Writes `mesh` to the file `path` so that `path` never holds a partial file:
/// the data go to a temporary file in the same directory, which is renamed
/// onto `path` only after everything was written. On error the temporary file
/// is removed and `path` is left as it was.
pub fn write_vtu_file(mesh: &Mesh, path: &Path) -> Result<(), VtuError> {
    check_mesh(mesh)?;
    let temporary = temporary_path(path);
    let result = fs::File::create(&temporary)
        .map_err(VtuError::from)
        .and_then(|file| {
            let mut w = BufWriter::with_capacity(1 << 16, file);
            write_checked(mesh, &mut w)?;
            let file = w.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            Ok(())
        })
        .and_then(|()| fs::rename(&temporary, path).map_err(VtuError::from));
    if result.is_err() {
        // Best effort: the error being reported is the first one, not this.
        let _ = fs::remove_file(&temporary);
    }
    result
}

/// `dir/.name.<pid>.tmp`: same directory (so the rename cannot cross file
/// systems), hidden, and distinct for concurrent processes.
fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh.vtu".to_owned());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

fn check_mesh(mesh: &Mesh) -> Result<(), VtuError> {
    let node_count = mesh.nodes.len();
    if mesh.node_spacing.len() != node_count {
        return Err(inconsistent(format!(
            "{} nodes but {} node spacings",
            node_count,
            mesh.node_spacing.len()
        )));
    }
    if mesh.triangle_domain.len() != mesh.triangles.len() {
        return Err(inconsistent(format!(
            "{} triangles but {} triangle domains",
            mesh.triangles.len(),
            mesh.triangle_domain.len()
        )));
    }
    for (i, (node, spacing)) in mesh.nodes.iter().zip(&mesh.node_spacing).enumerate() {
        if !(node[0].is_finite() && node[1].is_finite() && spacing.is_finite()) {
            return Err(inconsistent(format!(
                "node {i} is ({}, {}) with spacing {spacing}: not finite",
                node[0], node[1]
            )));
        }
    }
    for (t, triangle) in mesh.triangles.iter().enumerate() {
        if let Some(&v) = triangle.iter().find(|&&v| v as usize >= node_count) {
            return Err(inconsistent(format!(
                "triangle {t} refers to node {v}, but there are {node_count} nodes"
            )));
        }
    }
    Ok(())
}

/// Writes a float in shortest round-trip form. Rust's `Display` never uses an
/// exponent, which would spell 1e-300 with 300 zeros; outside a moderate range
/// the exponent form (also shortest round-trip) is used instead.
struct Float(f64);

impl fmt::Display for Float {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude == 0.0 || (1e-5..1e16).contains(&magnitude) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

fn write_checked<W: Write>(mesh: &Mesh, w: &mut W) -> io::Result<()> {
    let node_count = mesh.nodes.len();
    let cell_count = mesh.triangles.len();
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<!-- psmesh {}: 2D triangle mesh, z = 0 -->",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{node_count}\" NumberOfCells=\"{cell_count}\">"
    )?;

    writeln!(w, "      <PointData Scalars=\"spacing\">")?;
    writeln!(
        w,
        "        <DataArray type=\"Float64\" Name=\"spacing\" format=\"ascii\">"
    )?;
    for &spacing in &mesh.node_spacing {
        writeln!(w, "{}", Float(spacing))?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </PointData>")?;

    writeln!(w, "      <CellData Scalars=\"domain\">")?;
    writeln!(
        w,
        "        <DataArray type=\"Int32\" Name=\"domain\" format=\"ascii\">"
    )?;
    for &domain in &mesh.triangle_domain {
        writeln!(w, "{domain}")?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </CellData>")?;

    writeln!(w, "      <Points>")?;
    writeln!(
        w,
        "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">"
    )?;
    for &[x, y] in &mesh.nodes {
        writeln!(w, "{} {} 0", Float(x), Float(y))?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Points>")?;

    writeln!(w, "      <Cells>")?;
    writeln!(
        w,
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    )?;
    for &[a, b, c] in &mesh.triangles {
        writeln!(w, "{a} {b} {c}")?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(
        w,
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    )?;
    for cell in 1..=cell_count as u64 {
        writeln!(w, "{}", 3 * cell)?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(
        w,
        "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    )?;
    let mut left = cell_count;
    while left > 0 {
        let row = left.min(TYPES_PER_LINE);
        for i in 0..row {
            let separator = if i + 1 == row { b'\n' } else { b' ' };
            w.write_all(&[b'0' + VTK_TRIANGLE, separator])?;
        }
        left -= row;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Cells>")?;

    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")?;
    Ok(())
}

/// Reads a `.vtu` file as [`write_vtu`] writes it: one piece of triangles with
/// ASCII data arrays, the point array `spacing` and the cell array `domain`.
///
/// Reads the whole input into memory. Anything else (not UTF-8, a missing or
/// unclosed element, a count that disagrees with `NumberOfPoints` or
/// `NumberOfCells`, a value that does not parse, a node index out of range)
/// is a [`VtuError::Malformed`]; binary or appended data, several pieces,
/// other cell types and z != 0 are [`VtuError::Unsupported`]. The reader
/// never panics, whatever the bytes.
pub fn read_vtu<R: io::Read>(mut input: R) -> Result<VtuMesh, VtuError> {
    let mut bytes = Vec::new();
    input.read_to_end(&mut bytes)?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        malformed(format!(
            "not UTF-8 text (byte {} is invalid)",
            e.valid_up_to()
        ))
    })?;
    parse(text)
}

/// Opens `path` and reads it with [`read_vtu`].
pub fn read_vtu_file(path: &Path) -> Result<VtuMesh, VtuError> {
    read_vtu(fs::File::open(path)?)
}

/// One element's opening tag and the text up to its closing tag.
struct Element<'a> {
    attributes: Vec<(&'a str, &'a str)>,
    content: &'a str,
    /// Byte position in the searched text just after the closing tag.
    end: usize,
}

impl<'a> Element<'a> {
    fn attribute(&self, name: &str) -> Option<&'a str> {
        self.attributes
            .iter()
            .find(|(key, _)| *key == name)
            .map(|&(_, value)| value)
    }
}

/// Finds the next element `<name ...>...</name>` in `text` at or after `from`.
/// Elements of these files do not nest inside an element of the same name,
/// so the first closing tag after the opening one closes it.
fn find_element<'a>(
    text: &'a str,
    name: &str,
    from: usize,
) -> Result<Option<Element<'a>>, VtuError> {
    let open = format!("<{name}");
    let mut search = from;
    // Bounded: each round moves `search` forward by at least one byte.
    while let Some(found) = text.get(search..).and_then(|rest| rest.find(&open)) {
        let start = search + found;
        let after_name = start + open.len();
        search = after_name;
        // `<Points` must not match `<PointData`.
        match text[after_name..].chars().next() {
            Some(c) if c.is_ascii_whitespace() || c == '>' || c == '/' => {}
            _ => continue,
        }
        let tag_end = text[after_name..]
            .find('>')
            .map(|i| after_name + i)
            .ok_or_else(|| malformed(format!("<{name}> tag is not closed with '>'")))?;
        let mut tag_body = &text[after_name..tag_end];
        let self_closing = tag_body.ends_with('/');
        if self_closing {
            tag_body = &tag_body[..tag_body.len() - 1];
        }
        let attributes = parse_attributes(tag_body, name)?;
        if self_closing {
            return Ok(Some(Element {
                attributes,
                content: "",
                end: tag_end + 1,
            }));
        }
        let close = format!("</{name}>");
        let content_start = tag_end + 1;
        let content_end = text[content_start..]
            .find(&close)
            .map(|i| content_start + i)
            .ok_or_else(|| malformed(format!("<{name}> has no closing </{name}>")))?;
        return Ok(Some(Element {
            attributes,
            content: &text[content_start..content_end],
            end: content_end + close.len(),
        }));
    }
    Ok(None)
}

fn require_element<'a>(text: &'a str, name: &str, parent: &str) -> Result<Element<'a>, VtuError> {
    find_element(text, name, 0)?
        .ok_or_else(|| malformed(format!("no <{name}> element in <{parent}>")))
}

/// Parses `key="value"` pairs (double or single quotes) of one tag.
fn parse_attributes<'a>(body: &'a str, element: &str) -> Result<Vec<(&'a str, &'a str)>, VtuError> {
    let mut attributes = Vec::new();
    let mut rest = body.trim_start();
    // Bounded: each round consumes at least `k="` from `rest`, or returns.
    while !rest.is_empty() {
        let equals = rest
            .find('=')
            .ok_or_else(|| malformed(format!("attribute without '=' in <{element}>")))?;
        let key = rest[..equals].trim();
        if key.is_empty() || key.contains(char::is_whitespace) {
            return Err(malformed(format!(
                "bad attribute name {key:?} in <{element}>"
            )));
        }
        let after = rest[equals + 1..].trim_start();
        let quote = after
            .chars()
            .next()
            .filter(|&c| c == '"' || c == '\'')
            .ok_or_else(|| malformed(format!("attribute {key} of <{element}> is not quoted")))?;
        let value_end = after[1..].find(quote).ok_or_else(|| {
            malformed(format!(
                "attribute {key} of <{element}> has no closing quote"
            ))
        })?;
        attributes.push((key, &after[1..1 + value_end]));
        rest = after[1 + value_end + 1..].trim_start();
    }
    Ok(attributes)
}

/// A `<DataArray>` with the attributes this reader needs.
struct DataArray<'a> {
    name: Option<&'a str>,
    value_type: &'a str,
    components: usize,
    content: &'a str,
}

fn data_arrays<'a>(section: &'a str, section_name: &str) -> Result<Vec<DataArray<'a>>, VtuError> {
    let mut arrays = Vec::new();
    let mut position = 0;
    while let Some(element) = find_element(section, "DataArray", position)? {
        position = element.end;
        let name = element.attribute("Name");
        let label = name.unwrap_or("(unnamed)");
        let value_type = element.attribute("type").ok_or_else(|| {
            malformed(format!("DataArray {label} in <{section_name}> has no type"))
        })?;
        match element.attribute("format") {
            Some("ascii") => {}
            Some(other) => {
                return Err(unsupported(format!(
                "DataArray {label} in <{section_name}> has format=\"{other}\"; only ascii is read"
            )))
            }
            None => {
                return Err(malformed(format!(
                    "DataArray {label} in <{section_name}> has no format"
                )))
            }
        }
        let components = match element.attribute("NumberOfComponents") {
            None => 1,
            Some(text) => text.trim().parse::<usize>().map_err(|_| {
                malformed(format!(
                    "DataArray {label} in <{section_name}>: NumberOfComponents={text:?} is not a count"
                ))
            })?,
        };
        arrays.push(DataArray {
            name,
            value_type,
            components,
            content: element.content,
        });
    }
    Ok(arrays)
}

fn named<'a, 'b>(
    arrays: &'b [DataArray<'a>],
    name: &str,
    section_name: &str,
) -> Result<&'b DataArray<'a>, VtuError> {
    arrays
        .iter()
        .find(|a| a.name == Some(name))
        .ok_or_else(|| malformed(format!("no DataArray named {name} in <{section_name}>")))
}

/// Parses exactly `expected` whitespace-separated values.
fn parse_values<T: FromStr>(
    content: &str,
    expected: usize,
    array: &str,
) -> Result<Vec<T>, VtuError> {
    // Never trust a count from the file for the allocation: every value takes
    // at least one byte and a separator.
    let mut values = Vec::with_capacity(expected.min(content.len() / 2 + 1));
    for (index, token) in content.split_ascii_whitespace().enumerate() {
        if index >= expected {
            return Err(malformed(format!(
                "{array} has more than the {expected} values the piece declares"
            )));
        }
        let value = token
            .parse::<T>()
            .map_err(|_| malformed(format!("{array} value {index} is {token:?}, not a number")))?;
        values.push(value);
    }
    if values.len() != expected {
        return Err(malformed(format!(
            "{array} has {} values, the piece declares {expected}",
            values.len()
        )));
    }
    Ok(values)
}

fn parse_count(piece: &Element<'_>, attribute: &str) -> Result<usize, VtuError> {
    let text = piece
        .attribute(attribute)
        .ok_or_else(|| malformed(format!("<Piece> has no {attribute}")))?;
    text.trim()
        .parse::<usize>()
        .map_err(|_| malformed(format!("<Piece> {attribute}={text:?} is not a count")))
}

fn parse(text: &str) -> Result<VtuMesh, VtuError> {
    let file = require_element(text, "VTKFile", "the file")?;
    match file.attribute("type") {
        Some("UnstructuredGrid") => {}
        Some(other) => {
            return Err(unsupported(format!(
                "VTKFile type=\"{other}\"; only UnstructuredGrid is read"
            )))
        }
        None => return Err(malformed("<VTKFile> has no type")),
    }
    let grid = require_element(file.content, "UnstructuredGrid", "VTKFile")?;
    let piece = require_element(grid.content, "Piece", "UnstructuredGrid")?;
    if find_element(grid.content, "Piece", piece.end)?.is_some() {
        return Err(unsupported("more than one <Piece>; only one is read"));
    }
    if find_element(file.content, "AppendedData", 0)?.is_some() {
        return Err(unsupported(
            "<AppendedData>; only ascii DataArrays are read",
        ));
    }
    let node_count = parse_count(&piece, "NumberOfPoints")?;
    let cell_count = parse_count(&piece, "NumberOfCells")?;
    if node_count > u32::MAX as usize {
        return Err(unsupported(format!(
            "NumberOfPoints={node_count} exceeds the u32 node indices of psmesh"
        )));
    }
    let times_three = |count: usize, what: &str| {
        count
            .checked_mul(3)
            .ok_or_else(|| malformed(format!("<Piece> {what}={count} is too large")))
    };
    let coordinate_count = times_three(node_count, "NumberOfPoints")?;
    let corner_count = times_three(cell_count, "NumberOfCells")?;

    // Points: the first DataArray of <Points>, three components (x, y, z = 0).
    let points = require_element(piece.content, "Points", "Piece")?;
    let point_arrays = data_arrays(points.content, "Points")?;
    let coordinates = point_arrays
        .first()
        .ok_or_else(|| malformed("no DataArray in <Points>"))?;
    if coordinates.components != 3 {
        return Err(malformed(format!(
            "Points has NumberOfComponents={}, expected 3",
            coordinates.components
        )));
    }
    if !matches!(coordinates.value_type, "Float64" | "Float32") {
        return Err(unsupported(format!(
            "Points of type {}; Float64 or Float32 expected",
            coordinates.value_type
        )));
    }
    let xyz: Vec<f64> = parse_values(coordinates.content, coordinate_count, "Points")?;
    let mut nodes = Vec::with_capacity(node_count);
    for (i, point) in xyz.chunks_exact(3).enumerate() {
        if point[2] != 0.0 {
            return Err(unsupported(format!(
                "point {i} has z = {}; psmesh meshes are planar (z = 0)",
                point[2]
            )));
        }
        nodes.push([point[0], point[1]]);
    }

    // Cells: triangles only, offsets 3, 6, 9, ...
    let cells = require_element(piece.content, "Cells", "Piece")?;
    let cell_arrays = data_arrays(cells.content, "Cells")?;
    let types: Vec<u8> = parse_values(
        named(&cell_arrays, "types", "Cells")?.content,
        cell_count,
        "types",
    )?;
    if let Some((cell, &kind)) = types.iter().enumerate().find(|(_, &k)| k != VTK_TRIANGLE) {
        return Err(unsupported(format!(
            "cell {cell} has VTK type {kind}; only triangles ({VTK_TRIANGLE}) are read"
        )));
    }
    let offsets: Vec<u64> = parse_values(
        named(&cell_arrays, "offsets", "Cells")?.content,
        cell_count,
        "offsets",
    )?;
    for (cell, &offset) in offsets.iter().enumerate() {
        if offset != 3 * (cell as u64 + 1) {
            return Err(malformed(format!(
                "offsets value {cell} is {offset}, expected {} for triangles",
                3 * (cell as u64 + 1)
            )));
        }
    }
    let connectivity: Vec<i64> = parse_values(
        named(&cell_arrays, "connectivity", "Cells")?.content,
        corner_count,
        "connectivity",
    )?;
    let mut triangles = Vec::with_capacity(cell_count);
    for (cell, corners) in connectivity.chunks_exact(3).enumerate() {
        let mut triangle = [0u32; 3];
        for (slot, &node) in triangle.iter_mut().zip(corners) {
            if node < 0 || node as u64 >= node_count as u64 {
                return Err(malformed(format!(
                    "cell {cell} refers to node {node}; there are {node_count} points"
                )));
            }
            *slot = node as u32;
        }
        triangles.push(triangle);
    }

    // PointData `spacing`, CellData `domain`.
    let point_data = require_element(piece.content, "PointData", "Piece")?;
    let point_data_arrays = data_arrays(point_data.content, "PointData")?;
    let node_spacing: Vec<f64> = parse_values(
        named(&point_data_arrays, "spacing", "PointData")?.content,
        node_count,
        "spacing",
    )?;
    let cell_data = require_element(piece.content, "CellData", "Piece")?;
    let cell_data_arrays = data_arrays(cell_data.content, "CellData")?;
    let triangle_domain: Vec<i32> = parse_values(
        named(&cell_data_arrays, "domain", "CellData")?.content,
        cell_count,
        "domain",
    )?;

    Ok(VtuMesh {
        nodes,
        node_spacing,
        triangles,
        triangle_domain,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles of the unit square, with awkward floats.
    fn two_triangles() -> Mesh {
        Mesh {
            nodes: vec![
                [0.0, -0.0],
                [1e-300, 0.1],
                [1e300, 1.0 / 3.0],
                [-5e5, 4.2e6 + 0.125],
            ],
            node_spacing: vec![0.05, f64::MIN_POSITIVE, 1e-7, 123456.789],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_domain: vec![1, -7],
            ..Mesh::default()
        }
    }

    fn written(mesh: &Mesh) -> Vec<u8> {
        let mut bytes = Vec::new();
        write_vtu(mesh, &mut bytes).expect("write to memory");
        bytes
    }

    #[test]
    fn round_trip_is_bitwise() {
        let mesh = two_triangles();
        let back = read_vtu(&written(&mesh)[..]).expect("read back");
        assert_eq!(back.triangles, mesh.triangles);
        assert_eq!(back.triangle_domain, mesh.triangle_domain);
        let bits = |v: &[[f64; 2]]| {
            v.iter()
                .flat_map(|p| p.map(f64::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&back.nodes), bits(&mesh.nodes));
        let spacing_bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            spacing_bits(&back.node_spacing),
            spacing_bits(&mesh.node_spacing)
        );
    }

    #[test]
    fn empty_mesh_round_trips() {
        let back = read_vtu(&written(&Mesh::default())[..]).expect("read back");
        assert_eq!(back, VtuMesh::default());
    }

    #[test]
    fn types_rows_are_full_then_short() {
        let mut mesh = two_triangles();
        mesh.triangles = vec![[0, 1, 2]; TYPES_PER_LINE + 3];
        mesh.triangle_domain = vec![2; TYPES_PER_LINE + 3];
        let text = String::from_utf8(written(&mesh)).unwrap();
        let full_row = vec!["5"; TYPES_PER_LINE].join(" ");
        assert!(text.contains(&format!("\n{full_row}\n5 5 5\n")));
        assert_eq!(
            read_vtu(text.as_bytes()).unwrap().triangles.len(),
            TYPES_PER_LINE + 3
        );
    }

    #[test]
    fn writer_rejects_inconsistent_meshes() {
        let mut mesh = two_triangles();
        mesh.triangles[1][2] = 4;
        let mut bytes = Vec::new();
        let error = write_vtu(&mesh, &mut bytes).unwrap_err();
        assert!(
            error.to_string().contains("triangle 1 refers to node 4"),
            "{error}"
        );
        assert!(bytes.is_empty(), "nothing is written for a bad mesh");

        let mut mesh = two_triangles();
        mesh.node_spacing.pop();
        assert!(matches!(
            write_vtu(&mesh, &mut Vec::new()),
            Err(VtuError::InconsistentMesh { .. })
        ));

        let mut mesh = two_triangles();
        mesh.nodes[2][1] = f64::NAN;
        let error = write_vtu(&mesh, &mut Vec::new()).unwrap_err();
        assert!(error.to_string().contains("node 2"), "{error}");
    }

    #[test]
    fn every_truncation_is_an_error_not_a_panic() {
        let bytes = written(&two_triangles());
        // Cutting the file anywhere before the end of </Piece> loses data or a tag.
        let piece_end = String::from_utf8_lossy(&bytes).find("</Piece>").unwrap();
        for length in 0..piece_end {
            assert!(
                read_vtu(&bytes[..length]).is_err(),
                "prefix of {length} bytes was accepted"
            );
        }
    }

    fn read_edited(from: &str, to: &str) -> VtuError {
        let text = String::from_utf8(written(&two_triangles())).unwrap();
        assert!(text.contains(from), "test edit {from:?} does not apply");
        read_vtu(text.replacen(from, to, 1).as_bytes()).expect_err("edited file was accepted")
    }

    #[test]
    fn malformed_files_name_the_problem() {
        let cases: &[(&str, &str, &str)] = &[
            (
                "NumberOfPoints=\"4\"",
                "NumberOfPoints=\"5\"",
                "Points has 12 values, the piece declares 15",
            ),
            (
                "NumberOfPoints=\"4\"",
                "NumberOfPoints=\"3\"",
                "more than the 9 values",
            ),
            (
                "NumberOfPoints=\"4\"",
                "NumberOfPoints=\"-1\"",
                "not a count",
            ),
            (
                "NumberOfCells=\"2\"",
                "NumberOfCells=\"99999999999999999999\"",
                "not a count",
            ),
            (
                "NumberOfCells=\"2\"",
                "NumberOfCells=\"18446744073709551615\"",
                "too large",
            ),
            ("\n0 2 3\n", "\n0 2 4\n", "cell 1 refers to node 4"),
            ("\n0 2 3\n", "\n0 2 -1\n", "cell 1 refers to node -1"),
            ("\n0.05\n", "\n0.05x\n", "spacing value 0 is \"0.05x\""),
            ("\n6\n", "\n7\n", "offsets value 1 is 7"),
            (
                "Name=\"domain\"",
                "Name=\"region\"",
                "no DataArray named domain",
            ),
            ("</Cells>", "", "no closing </Cells>"),
            (
                "Name=\"spacing\" format",
                "Name=spacing format",
                "not quoted",
            ),
            ("\n1\n-7\n", "\n1\n-7.5\n", "domain value 1"),
        ];
        for &(from, to, expected) in cases {
            let error = read_edited(from, to);
            assert!(
                matches!(error, VtuError::Malformed { .. }),
                "{from} -> {to}: {error}"
            );
            assert!(
                error.to_string().contains(expected),
                "{from} -> {to}: {error}"
            );
        }
    }

    #[test]
    fn unsupported_content_is_reported() {
        let cases: &[(&str, &str, &str)] = &[
            ("\n5 5\n", "\n5 9\n", "cell 1 has VTK type 9"),
            (
                " 0\n1e-300 0.1 0\n",
                " 0\n1e-300 0.1 2\n",
                "point 1 has z = 2",
            ),
            (
                "Name=\"connectivity\" format=\"ascii\"",
                "Name=\"connectivity\" format=\"binary\"",
                "format=\"binary\"",
            ),
            (
                "UnstructuredGrid\" version",
                "PolyData\" version",
                "only UnstructuredGrid",
            ),
            (
                "    </Piece>\n",
                "    </Piece>\n<Piece NumberOfPoints=\"0\" NumberOfCells=\"0\"></Piece>\n",
                "more than one",
            ),
        ];
        for &(from, to, expected) in cases {
            let error = read_edited(from, to);
            assert!(
                matches!(error, VtuError::Unsupported { .. }),
                "{from} -> {to}: {error}"
            );
            assert!(
                error.to_string().contains(expected),
                "{from} -> {to}: {error}"
            );
        }
    }

    #[test]
    fn non_utf8_is_malformed() {
        let mut bytes = written(&two_triangles());
        bytes[10] = 0xff;
        assert!(matches!(
            read_vtu(&bytes[..]),
            Err(VtuError::Malformed { .. })
        ));
    }

    #[test]
    fn file_write_is_atomic_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("psmesh-vtu-unit-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("two.vtu");
        write_vtu_file(&two_triangles(), &path).unwrap();
        assert_eq!(read_vtu_file(&path).unwrap().triangles.len(), 2);
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("two.vtu")]);

        // A bad mesh leaves the old file untouched.
        let before = fs::read(&path).unwrap();
        let mut bad = two_triangles();
        bad.triangle_domain.clear();
        assert!(write_vtu_file(&bad, &path).is_err());
        assert_eq!(fs::read(&path).unwrap(), before);

        // A directory that does not exist is an I/O error.
        let error = write_vtu_file(&two_triangles(), &dir.join("missing/x.vtu")).unwrap_err();
        assert!(matches!(error, VtuError::Io(_)), "{error}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
