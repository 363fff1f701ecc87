//! VTK XML unstructured grid (`.vtu`): ASCII, or appended binary data (raw
//! bytes or base64) for large meshes.
//!
//! What [`write_vtu_with`] writes, in the order VTK's own writers use:
//!
//! ```text
//! <VTKFile type="UnstructuredGrid" header_type="UInt64">
//!   <Piece NumberOfPoints=n NumberOfCells=m+b>
//!     PointData  spacing        Float64  Mesh::node_spacing
//!     CellData   domain         Int32    Mesh::triangle_domain, then the boundary
//!                                        edge's domain (0: embedded line)
//!                MaterialIDs    Int32    the same values: the name OpenGeoSys reads
//!                boundary_ring  Int32    -1 for triangles, BoundaryEdge::ring for lines
//!                boundary_edge  Int32    -1 for triangles, BoundaryEdge::edge for lines
//!                min_angle, max_angle (degrees), radius_ratio, area: Float64,
//!                               only with WriteOptions::quality (0 for lines)
//!     Points     Points         Float64 x 3   (x, y, 0) per node
//!     Cells      connectivity   Int64    triangles (CCW, 0-based), then boundary edges
//!                offsets        Int64
//!                types          UInt8    5 (VTK_TRIANGLE) x m, 3 (VTK_LINE) x b
//! ```
//!
//! An order-2 mesh is written with its 6-node triangles, 22
//! (VTK_QUADRATIC_TRIANGLE: corners, then the mid-edge nodes of 0-1, 1-2,
//! 2-0, [`Mesh::triangles6`]); the boundary lines stay 2-node lines.
//!
//! The b boundary lines are [`Mesh::boundary_edges`] in order (an edge shared
//! by two domains appears once per domain); [`super::WriteOptions::boundary_lines`]
//! = false leaves them out, as an OpenGeoSys bulk mesh wants.
//!
//! ASCII floats are written in Rust's shortest round-trip form and binary
//! data are the values' bytes, so [`read_vtu`] gives back bitwise the values
//! that were written. Appended raw data are the most compact and fastest to
//! read (ParaView, meshio), but the file is then not well-formed XML;
//! base64 keeps it XML at 4/3 the size. [`VtuEncoding::Auto`] writes ASCII up
//! to [`AUTO_BINARY_TRIANGLES`] triangles (files that diff and grep) and raw
//! appended data above.
//!
//! [`read_vtu`] parses the XML with `roxmltree`; for raw appended data it
//! parses the XML before `<AppendedData>` and reads the arrays from the bytes
//! after it by their offsets.

use std::io::{self, Write};
use std::path::Path;

use base64::engine::general_purpose::STANDARD as BASE64;
use base64::Engine;

use super::{ExportError, Float, ReadBoundaryEdge, ReadMesh, WriteOptions};
use crate::mesh::Mesh;
use crate::quality::element_quality;

/// VTK cell type number of a linear triangle.
const VTK_TRIANGLE: u8 = 5;
/// VTK_QUADRATIC_TRIANGLE: corners, then the mid-edge nodes of 0-1, 1-2, 2-0
/// (the order of [`Mesh::triangles6`]).
const VTK_QUADRATIC_TRIANGLE: u8 = 22;
/// VTK cell type number of a line segment.
const VTK_LINE: u8 = 3;
/// Values of `types` written per ASCII line.
const TYPES_PER_LINE: usize = 64;
/// Above this many triangles [`VtuEncoding::Auto`] writes raw appended data.
pub const AUTO_BINARY_TRIANGLES: usize = 100_000;

/// How the data arrays of a `.vtu` file are encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VtuEncoding {
    /// ASCII up to [`AUTO_BINARY_TRIANGLES`] triangles, raw appended above.
    #[default]
    Auto,
    /// Every value as text inside its `<DataArray>`.
    Ascii,
    /// Appended binary data, base64-encoded (the file stays well-formed XML).
    Base64,
    /// Appended binary data as raw little-endian bytes.
    Raw,
}

fn malformed(detail: impl Into<String>) -> ExportError {
    ExportError::Malformed {
        format: "vtu",
        detail: detail.into(),
    }
}

fn unsupported(detail: impl Into<String>) -> ExportError {
    ExportError::Unsupported {
        format: "vtu",
        detail: detail.into(),
    }
}

/// Writes `mesh` as an ASCII VTK XML unstructured grid to `out` with the
/// default arrays (see the module docs).
///
/// The output is buffered here, so `out` may be an unbuffered file. The
/// mesh is checked first (array lengths agree, node indices in range,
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
pub fn write_vtu<W: Write>(mesh: &Mesh, out: W) -> Result<(), ExportError> {
    let options = WriteOptions {
        vtu_encoding: VtuEncoding::Ascii,
        ..WriteOptions::default()
    };
    write_vtu_with(mesh, out, &options)
}

/// Writes `mesh` as a `.vtu` to `out` with the encoding and arrays chosen in `options`.
pub fn write_vtu_with<W: Write>(
    mesh: &Mesh,
    out: W,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    super::write_to(mesh, out, super::Format::Vtu, options)
}

/// Writes `mesh` to the file `path` atomically (ASCII or binary as
/// [`VtuEncoding::Auto`] chooses): the data go to a temporary file in the
/// same directory, renamed onto `path` only after everything was written.
pub fn write_vtu_file(mesh: &Mesh, path: &Path) -> Result<(), ExportError> {
    super::write_file(mesh, path, super::Format::Vtu, &WriteOptions::default())
}

/// One value of a data array.
#[derive(Clone, Copy)]
enum Value {
    F64(f64),
    I32(i32),
    I64(i64),
    U8(u8),
    /// End of an ASCII row (a cell's connectivity, a point).
    RowEnd,
}

/// The arrays of the file, in file order.
#[derive(Clone, Copy, PartialEq)]
enum Array {
    Spacing,
    Domain,
    MaterialIds,
    BoundaryRing,
    BoundaryEdge,
    MinAngle,
    MaxAngle,
    RadiusRatio,
    Area,
    Points,
    Connectivity,
    Offsets,
    Types,
}

impl Array {
    fn name(self) -> &'static str {
        match self {
            Array::Spacing => "spacing",
            Array::Domain => "domain",
            Array::MaterialIds => "MaterialIDs",
            Array::BoundaryRing => "boundary_ring",
            Array::BoundaryEdge => "boundary_edge",
            Array::MinAngle => "min_angle",
            Array::MaxAngle => "max_angle",
            Array::RadiusRatio => "radius_ratio",
            Array::Area => "area",
            Array::Points => "Points",
            Array::Connectivity => "connectivity",
            Array::Offsets => "offsets",
            Array::Types => "types",
        }
    }

    /// (VTK type name, bytes per value, components).
    fn layout(self) -> (&'static str, usize, usize) {
        match self {
            Array::Domain | Array::MaterialIds | Array::BoundaryRing | Array::BoundaryEdge => {
                ("Int32", 4, 1)
            }
            Array::Points => ("Float64", 8, 3),
            Array::Connectivity | Array::Offsets => ("Int64", 8, 1),
            Array::Types => ("UInt8", 1, 1),
            _ => ("Float64", 8, 1),
        }
    }
}

/// What is written: the mesh, whether lines and quality arrays are included.
struct Plan<'a> {
    mesh: &'a Mesh,
    lines: usize,
    quality: bool,
}

impl Plan<'_> {
    fn cells(&self) -> usize {
        self.mesh.triangles.len() + self.lines
    }

    /// 6 for an order-2 mesh (its 6-node triangles are written), else 3.
    fn nodes_per_triangle(&self) -> usize {
        if self.mesh.triangles6.is_empty() {
            3
        } else {
            6
        }
    }

    /// Number of scalar values in `array`.
    fn value_count(&self, array: Array) -> usize {
        let (_, _, components) = array.layout();
        match array {
            Array::Spacing | Array::Points => components * self.mesh.nodes.len(),
            Array::Connectivity => {
                self.nodes_per_triangle() * self.mesh.triangles.len() + 2 * self.lines
            }
            _ => self.cells(),
        }
    }

    fn arrays(&self, section: &str) -> Vec<Array> {
        match section {
            "PointData" => vec![Array::Spacing],
            "CellData" => {
                let mut arrays = vec![Array::Domain, Array::MaterialIds];
                if self.lines > 0 {
                    arrays.extend([Array::BoundaryRing, Array::BoundaryEdge]);
                }
                if self.quality {
                    arrays.extend([
                        Array::MinAngle,
                        Array::MaxAngle,
                        Array::RadiusRatio,
                        Array::Area,
                    ]);
                }
                arrays
            }
            "Points" => vec![Array::Points],
            _ => vec![Array::Connectivity, Array::Offsets, Array::Types],
        }
    }

    /// Calls `f` with every value of `array`, with row ends for ASCII layout.
    fn for_each(&self, array: Array, f: &mut dyn FnMut(Value) -> io::Result<()>) -> io::Result<()> {
        let mesh = self.mesh;
        let lines = &mesh.boundary_edges[..self.lines];
        let quality = |t: usize, pick: fn(&crate::quality::TriangleQuality) -> f64| {
            element_quality(mesh, t).map_or(0.0, |q| pick(&q))
        };
        match array {
            Array::Spacing => {
                for &s in &mesh.node_spacing {
                    f(Value::F64(s))?;
                    f(Value::RowEnd)?;
                }
            }
            Array::Domain | Array::MaterialIds => {
                for &d in &mesh.triangle_domain {
                    f(Value::I32(d))?;
                    f(Value::RowEnd)?;
                }
                for e in lines {
                    f(Value::I32(e.domain))?;
                    f(Value::RowEnd)?;
                }
            }
            Array::BoundaryRing | Array::BoundaryEdge => {
                for _ in &mesh.triangles {
                    f(Value::I32(-1))?;
                    f(Value::RowEnd)?;
                }
                for e in lines {
                    let v = if array == Array::BoundaryRing {
                        e.ring
                    } else {
                        e.edge
                    };
                    f(Value::I32(i32::try_from(v).unwrap_or(i32::MAX)))?;
                    f(Value::RowEnd)?;
                }
            }
            Array::MinAngle | Array::MaxAngle | Array::RadiusRatio | Array::Area => {
                let pick: fn(&crate::quality::TriangleQuality) -> f64 = match array {
                    Array::MinAngle => |q| q.min_angle_deg,
                    Array::MaxAngle => |q| q.max_angle_deg,
                    Array::RadiusRatio => |q| q.radius_ratio,
                    _ => |q| q.area,
                };
                for t in 0..mesh.triangles.len() {
                    f(Value::F64(quality(t, pick)))?;
                    f(Value::RowEnd)?;
                }
                for _ in lines {
                    f(Value::F64(0.0))?;
                    f(Value::RowEnd)?;
                }
            }
            Array::Points => {
                for &[x, y] in &mesh.nodes {
                    f(Value::F64(x))?;
                    f(Value::F64(y))?;
                    f(Value::F64(0.0))?;
                    f(Value::RowEnd)?;
                }
            }
            Array::Connectivity => {
                let quadratic = mesh.triangles6.iter().map(|t| &t[..]);
                let linear = mesh.triangles.iter().map(|t| &t[..]);
                let triangles: Box<dyn Iterator<Item = &[u32]>> = if mesh.triangles6.is_empty() {
                    Box::new(linear)
                } else {
                    Box::new(quadratic)
                };
                for t in triangles {
                    for &v in t {
                        f(Value::I64(i64::from(v)))?;
                    }
                    f(Value::RowEnd)?;
                }
                for e in lines {
                    for &v in &e.nodes {
                        f(Value::I64(i64::from(v)))?;
                    }
                    f(Value::RowEnd)?;
                }
            }
            Array::Offsets => {
                let mut offset = 0i64;
                let per_triangle = self.nodes_per_triangle() as i64;
                for _ in &mesh.triangles {
                    offset += per_triangle;
                    f(Value::I64(offset))?;
                    f(Value::RowEnd)?;
                }
                for _ in lines {
                    offset += 2;
                    f(Value::I64(offset))?;
                    f(Value::RowEnd)?;
                }
            }
            Array::Types => {
                let triangle = if mesh.triangles6.is_empty() {
                    VTK_TRIANGLE
                } else {
                    VTK_QUADRATIC_TRIANGLE
                };
                let kinds = std::iter::repeat_n(triangle, mesh.triangles.len())
                    .chain(std::iter::repeat_n(VTK_LINE, self.lines));
                for (i, kind) in kinds.enumerate() {
                    f(Value::U8(kind))?;
                    if (i + 1) % TYPES_PER_LINE == 0 {
                        f(Value::RowEnd)?;
                    }
                }
                if self.cells() % TYPES_PER_LINE != 0 {
                    f(Value::RowEnd)?;
                }
            }
        }
        Ok(())
    }
}

fn write_ascii_values<W: Write>(plan: &Plan<'_>, array: Array, w: &mut W) -> io::Result<()> {
    let mut first_in_row = true;
    plan.for_each(array, &mut |value| {
        if let Value::RowEnd = value {
            first_in_row = true;
            return w.write_all(b"\n");
        }
        if !first_in_row {
            w.write_all(b" ")?;
        }
        first_in_row = false;
        match value {
            Value::F64(x) => write!(w, "{}", Float(x)),
            Value::I32(x) => write!(w, "{x}"),
            Value::I64(x) => write!(w, "{x}"),
            Value::U8(x) => write!(w, "{x}"),
            Value::RowEnd => Ok(()),
        }
    })
}

fn write_binary_values<W: Write>(plan: &Plan<'_>, array: Array, w: &mut W) -> io::Result<()> {
    let (_, size, _) = array.layout();
    let bytes = (plan.value_count(array) * size) as u64;
    w.write_all(&bytes.to_le_bytes())?;
    plan.for_each(array, &mut |value| match value {
        Value::F64(x) => w.write_all(&x.to_le_bytes()),
        Value::I32(x) => w.write_all(&x.to_le_bytes()),
        Value::I64(x) => w.write_all(&x.to_le_bytes()),
        Value::U8(x) => w.write_all(&[x]),
        Value::RowEnd => Ok(()),
    })
}

/// Length of one appended block: the 8-byte size header and the data, raw or in base64.
fn block_length(plan: &Plan<'_>, array: Array, encoding: VtuEncoding) -> usize {
    let (_, size, _) = array.layout();
    let raw = 8 + plan.value_count(array) * size;
    if encoding == VtuEncoding::Base64 {
        raw.div_ceil(3) * 4
    } else {
        raw
    }
}

/// Writes the whole file; `mesh` has passed `check_mesh`.
pub(crate) fn write_checked<W: Write>(
    mesh: &Mesh,
    w: &mut W,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    let encoding = match options.vtu_encoding {
        VtuEncoding::Auto if mesh.triangles.len() > AUTO_BINARY_TRIANGLES => VtuEncoding::Raw,
        VtuEncoding::Auto => VtuEncoding::Ascii,
        other => other,
    };
    let plan = Plan {
        mesh,
        lines: if options.boundary_lines {
            mesh.boundary_edges.len()
        } else {
            0
        },
        quality: options.quality,
    };
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<!-- psmesh {}: 2D triangle mesh, z = 0 -->",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        mesh.nodes.len(),
        plan.cells()
    )?;
    let mut offset = 0usize;
    let mut appended = Vec::new();
    for (section, attributes) in [
        ("PointData", " Scalars=\"spacing\""),
        ("CellData", " Scalars=\"domain\""),
        ("Points", ""),
        ("Cells", ""),
    ] {
        writeln!(w, "      <{section}{attributes}>")?;
        for array in plan.arrays(section) {
            let (kind, _, components) = array.layout();
            let components = if components > 1 {
                format!(" NumberOfComponents=\"{components}\"")
            } else {
                String::new()
            };
            write!(
                w,
                "        <DataArray type=\"{kind}\" Name=\"{}\"{components}",
                array.name()
            )?;
            if encoding == VtuEncoding::Ascii {
                writeln!(w, " format=\"ascii\">")?;
                write_ascii_values(&plan, array, w)?;
                writeln!(w, "        </DataArray>")?;
            } else {
                writeln!(w, " format=\"appended\" offset=\"{offset}\"/>")?;
                offset += block_length(&plan, array, encoding);
                appended.push(array);
            }
        }
        writeln!(w, "      </{section}>")?;
    }
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    if !appended.is_empty() {
        let name = if encoding == VtuEncoding::Raw {
            "raw"
        } else {
            "base64"
        };
        write!(w, "  <AppendedData encoding=\"{name}\">\n   _")?;
        for array in appended {
            if encoding == VtuEncoding::Raw {
                write_binary_values(&plan, array, w)?;
            } else {
                let mut encoder = base64::write::EncoderWriter::new(&mut *w, &BASE64);
                write_binary_values(&plan, array, &mut encoder)?;
                encoder.finish()?;
            }
        }
        // meshio's raw reader cuts the data at the last newline before the closing tag.
        writeln!(w, "\n  </AppendedData>")?;
    }
    writeln!(w, "</VTKFile>")?;
    Ok(())
}

/// Reads a `.vtu` file written by [`write_vtu_with`] (any encoding) back.
pub fn read_vtu_file(path: &Path) -> Result<ReadMesh, ExportError> {
    let bytes = std::fs::read(path).map_err(|source| ExportError::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    read_vtu(&bytes[..])
}

/// The numeric types [`read_vtu`] decodes.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    Float(usize),
    Int(usize),
    UInt(usize),
}

fn kind_of(name: &str) -> Option<Kind> {
    Some(match name {
        "Float64" => Kind::Float(8),
        "Float32" => Kind::Float(4),
        "Int64" => Kind::Int(8),
        "Int32" => Kind::Int(4),
        "Int16" => Kind::Int(2),
        "Int8" => Kind::Int(1),
        "UInt64" => Kind::UInt(8),
        "UInt32" => Kind::UInt(4),
        "UInt16" => Kind::UInt(2),
        "UInt8" => Kind::UInt(1),
        _ => return None,
    })
}

/// Values of one array, as f64 (floats) or i128 (integers: no loss for any VTK type).
enum Values {
    Float(Vec<f64>),
    Int(Vec<i128>),
}

struct Reader<'a> {
    appended: Appended<'a>,
}

impl Reader<'_> {
    fn values(
        &self,
        array: roxmltree::Node<'_, '_>,
        expected: usize,
    ) -> Result<Values, ExportError> {
        let name = array.attribute("Name").unwrap_or("(unnamed)");
        let type_name = array
            .attribute("type")
            .ok_or_else(|| malformed(format!("DataArray {name} has no type")))?;
        let kind = kind_of(type_name)
            .ok_or_else(|| unsupported(format!("DataArray {name} has type {type_name}")))?;
        let format = array.attribute("format").unwrap_or("ascii");
        match format {
            "ascii" => {
                let text = array.text().unwrap_or("");
                let mut count = 0usize;
                let values = match kind {
                    Kind::Float(_) => {
                        let mut out = Vec::with_capacity(expected);
                        for word in text.split_ascii_whitespace() {
                            let value = word.parse::<f64>().map_err(|_| {
                                malformed(format!("{name} value {count} is {word:?}"))
                            })?;
                            out.push(value);
                            count += 1;
                        }
                        Values::Float(out)
                    }
                    _ => {
                        let mut out = Vec::with_capacity(expected);
                        for word in text.split_ascii_whitespace() {
                            let value = word.parse::<i128>().map_err(|_| {
                                malformed(format!("{name} value {count} is {word:?}"))
                            })?;
                            out.push(value);
                            count += 1;
                        }
                        Values::Int(out)
                    }
                };
                if count != expected {
                    return Err(malformed(format!(
                        "{name} has {count} values, the piece declares {expected}"
                    )));
                }
                Ok(values)
            }
            "appended" => {
                let (raw, data) = self.appended.ok_or_else(|| {
                    malformed(format!("{name} is appended but there is no <AppendedData>"))
                })?;
                let offset: usize = array
                    .attribute("offset")
                    .and_then(|o| o.trim().parse().ok())
                    .ok_or_else(|| malformed(format!("{name} has no valid offset")))?;
                let rest = data.get(offset..).ok_or_else(|| {
                    malformed(format!("{name}: offset {offset} is past the data"))
                })?;
                let size = match kind {
                    Kind::Float(s) | Kind::Int(s) | Kind::UInt(s) => s,
                };
                let bytes_wanted = expected
                    .checked_mul(size)
                    .ok_or_else(|| malformed(format!("{name}: size overflows")))?;
                let block: Vec<u8>;
                let payload: &[u8] = if raw {
                    let header = rest
                        .get(..8)
                        .ok_or_else(|| malformed(format!("{name}: block header cut off")))?;
                    let length = u64::from_le_bytes(header.try_into().unwrap_or([0; 8]));
                    if length != bytes_wanted as u64 {
                        return Err(malformed(format!(
                            "{name}: block of {length} bytes, {bytes_wanted} expected"
                        )));
                    }
                    rest.get(8..8 + bytes_wanted)
                        .ok_or_else(|| malformed(format!("{name}: data cut off")))?
                } else {
                    let encoded_length = (8 + bytes_wanted).div_ceil(3) * 4;
                    let encoded = rest
                        .get(..encoded_length)
                        .ok_or_else(|| malformed(format!("{name}: base64 data cut off")))?;
                    block = BASE64
                        .decode(encoded)
                        .map_err(|e| malformed(format!("{name}: bad base64: {e}")))?;
                    let length = u64::from_le_bytes(block[..8].try_into().unwrap_or([0; 8]));
                    if length != bytes_wanted as u64 || block.len() < 8 + bytes_wanted {
                        return Err(malformed(format!(
                            "{name}: block of {length} bytes, {bytes_wanted} expected"
                        )));
                    }
                    &block[8..8 + bytes_wanted]
                };
                Ok(decode_binary(payload, kind))
            }
            other => Err(unsupported(format!(
                "DataArray {name} has format=\"{other}\"; ascii and appended are read"
            ))),
        }
    }
}

fn decode_binary(payload: &[u8], kind: Kind) -> Values {
    match kind {
        Kind::Float(8) => Values::Float(
            payload
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
                .collect(),
        ),
        Kind::Float(_) => Values::Float(
            payload
                .chunks_exact(4)
                .map(|c| f64::from(f32::from_le_bytes(c.try_into().unwrap_or([0; 4]))))
                .collect(),
        ),
        Kind::Int(size) | Kind::UInt(size) => {
            let signed = matches!(kind, Kind::Int(_));
            Values::Int(
                payload
                    .chunks_exact(size)
                    .map(|c| {
                        let mut buf = [0u8; 16];
                        buf[..size].copy_from_slice(c);
                        if signed && c[size - 1] & 0x80 != 0 {
                            buf[size..].fill(0xff);
                        }
                        i128::from_le_bytes(buf)
                    })
                    .collect(),
            )
        }
    }
}

fn as_floats(values: Values) -> Vec<f64> {
    match values {
        Values::Float(v) => v,
        Values::Int(v) => v.into_iter().map(|x| x as f64).collect(),
    }
}

fn as_ints(values: Values, name: &str) -> Result<Vec<i128>, ExportError> {
    match values {
        Values::Int(v) => Ok(v),
        Values::Float(_) => Err(malformed(format!("{name} holds floats, integers expected"))),
    }
}

/// Appended data after the `_` marker: (the encoding is raw, the bytes).
type Appended<'a> = Option<(bool, &'a [u8])>;

/// Splits raw or base64 appended data off the XML: (XML text, appended data).
fn split_appended(bytes: &[u8]) -> Result<(String, Appended<'_>), ExportError> {
    let marker = b"<AppendedData";
    let Some(start) = bytes.windows(marker.len()).position(|w| w == marker) else {
        let text =
            std::str::from_utf8(bytes).map_err(|e| malformed(format!("not UTF-8 text: {e}")))?;
        return Ok((text.to_owned(), None));
    };
    let tag_end = bytes[start..]
        .iter()
        .position(|&b| b == b'>')
        .map(|i| start + i)
        .ok_or_else(|| malformed("<AppendedData> tag not closed"))?;
    let head = std::str::from_utf8(&bytes[..start])
        .map_err(|e| malformed(format!("not UTF-8 text: {e}")))?;
    let tag = std::str::from_utf8(&bytes[start..=tag_end])
        .map_err(|e| malformed(format!("<AppendedData> tag is not UTF-8: {e}")))?;
    let tag_doc = format!("{tag}</AppendedData>");
    let parsed = roxmltree::Document::parse(&tag_doc)
        .map_err(|e| malformed(format!("<AppendedData> tag: {e}")))?;
    let raw = match parsed.root_element().attribute("encoding") {
        Some("raw") => true,
        Some("base64") => false,
        other => {
            return Err(unsupported(format!(
                "AppendedData encoding {other:?}; raw and base64 are read"
            )))
        }
    };
    let after = &bytes[tag_end + 1..];
    let underscore = after
        .iter()
        .position(|&b| !b.is_ascii_whitespace())
        .filter(|&i| after[i] == b'_')
        .ok_or_else(|| malformed("appended data do not start with '_'"))?;
    // The data end at the closing tag, which only `</VTKFile>` may follow.
    let closing = b"</AppendedData>";
    let end = after
        .windows(closing.len())
        .rposition(|w| w == closing)
        .ok_or_else(|| malformed("no closing </AppendedData>"))?;
    let tail = std::str::from_utf8(&after[end + closing.len()..]).unwrap_or("");
    if tail.trim() != "</VTKFile>" {
        return Err(malformed("</AppendedData> is not followed by </VTKFile>"));
    }
    if underscore >= end {
        return Err(malformed("appended data do not start with '_'"));
    }
    Ok((
        format!("{head}</VTKFile>"),
        Some((raw, &after[underscore + 1..end])),
    ))
}

/// The first child element of `node` called `name`.
fn child<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    name: &str,
) -> Option<roxmltree::Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// The `<DataArray Name="name">` of `<section>` in `piece`, if any.
fn named_array<'a, 'input>(
    piece: roxmltree::Node<'a, 'input>,
    section: &str,
    name: &str,
) -> Result<Option<roxmltree::Node<'a, 'input>>, ExportError> {
    let Some(section_node) = child(piece, section) else {
        return Ok(None);
    };
    Ok(section_node.children().find(|c| {
        c.is_element() && c.tag_name().name() == "DataArray" && c.attribute("Name") == Some(name)
    }))
}

/// Reads a `.vtu` file written by psmesh (any [`VtuEncoding`]) back: nodes
/// (z is checked to be 0), triangles, the `domain` cell array (or
/// `MaterialIDs` when there is no `domain`), the `spacing` point array when
/// present, and line cells as boundary edges with their domain, ring and edge.
pub fn read_vtu<R: io::Read>(mut input: R) -> Result<ReadMesh, ExportError> {
    let mut bytes = Vec::new();
    input.read_to_end(&mut bytes)?;
    let (text, appended) = split_appended(&bytes)?;
    let document = roxmltree::Document::parse_with_options(
        &text,
        roxmltree::ParsingOptions {
            allow_dtd: false,
            nodes_limit: u32::MAX,
            ..roxmltree::ParsingOptions::default()
        },
    )
    .map_err(|e| malformed(e.to_string()))?;
    let root = document.root_element();
    if root.tag_name().name() != "VTKFile" {
        return Err(malformed(format!(
            "root element is <{}>, not <VTKFile>",
            root.tag_name().name()
        )));
    }
    if root.attribute("type") != Some("UnstructuredGrid") {
        return Err(unsupported(format!(
            "VTKFile type {:?}; only UnstructuredGrid is read",
            root.attribute("type")
        )));
    }
    if root.attribute("byte_order").unwrap_or("LittleEndian") != "LittleEndian"
        || root.attribute("header_type").unwrap_or("UInt32") != "UInt64" && appended.is_some()
    {
        return Err(unsupported(
            "binary data must be little-endian with header_type UInt64",
        ));
    }
    if root.attribute("compressor").is_some() {
        return Err(unsupported("compressed data"));
    }
    let grid = child(root, "UnstructuredGrid").ok_or_else(|| malformed("no <UnstructuredGrid>"))?;
    let mut pieces = grid
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == "Piece");
    let piece = pieces.next().ok_or_else(|| malformed("no <Piece>"))?;
    if pieces.next().is_some() {
        return Err(unsupported("more than one <Piece>"));
    }
    let count = |name: &str| -> Result<usize, ExportError> {
        let text = piece
            .attribute(name)
            .ok_or_else(|| malformed(format!("<Piece> has no {name}")))?;
        let value: u64 = text
            .trim()
            .parse()
            .map_err(|_| malformed(format!("{name}=\"{text}\" is not a count")))?;
        // A count the file cannot hold: refuse before allocating.
        if value > bytes.len() as u64 {
            return Err(malformed(format!(
                "{name}={value} is too large for the file"
            )));
        }
        Ok(value as usize)
    };
    let node_count = count("NumberOfPoints")?;
    let cell_count = count("NumberOfCells")?;
    let reader = Reader { appended };
    let named = |section: &str, name: &str| named_array(piece, section, name);
    let required = |section: &str, name: &str| {
        named_array(piece, section, name)?
            .ok_or_else(|| malformed(format!("no DataArray named {name} in <{section}>")))
    };

    let points_section = child(piece, "Points").ok_or_else(|| malformed("no <Points>"))?;
    let points = points_section
        .children()
        .find(|c| c.is_element() && c.tag_name().name() == "DataArray")
        .ok_or_else(|| malformed("no DataArray in <Points>"))?;
    if points.attribute("NumberOfComponents") != Some("3") {
        return Err(malformed("Points must have NumberOfComponents=\"3\""));
    }
    let xyz = as_floats(reader.values(points, 3 * node_count)?);
    let mut nodes = Vec::with_capacity(node_count);
    for (i, p) in xyz.chunks_exact(3).enumerate() {
        if p[2] != 0.0 {
            return Err(unsupported(format!(
                "point {i} has z = {}; psmesh meshes are planar (z = 0)",
                p[2]
            )));
        }
        nodes.push([p[0], p[1]]);
    }

    let types = as_ints(
        reader.values(required("Cells", "types")?, cell_count)?,
        "types",
    )?;
    let offsets = as_ints(
        reader.values(required("Cells", "offsets")?, cell_count)?,
        "offsets",
    )?;
    let mut previous = 0i128;
    for (cell, (&kind, &offset)) in types.iter().zip(&offsets).enumerate() {
        let corners = match kind {
            k if k == i128::from(VTK_TRIANGLE) => 3,
            k if k == i128::from(VTK_LINE) => 2,
            k => {
                return Err(unsupported(format!(
                    "cell {cell} has VTK type {k}; triangles ({VTK_TRIANGLE}) and lines ({VTK_LINE}) are read"
                )))
            }
        };
        if offset != previous + corners {
            return Err(malformed(format!(
                "offsets value {cell} is {offset}, expected {}",
                previous + corners
            )));
        }
        previous = offset;
    }
    let connectivity = as_ints(
        reader.values(required("Cells", "connectivity")?, previous as usize)?,
        "connectivity",
    )?;
    let node_index = |cell: usize, v: i128| -> Result<u32, ExportError> {
        if v < 0 || v >= node_count as i128 {
            return Err(malformed(format!(
                "cell {cell} refers to node {v}; there are {node_count} points"
            )));
        }
        Ok(v as u32)
    };

    let int_array = |name: &str| -> Result<Option<Vec<i128>>, ExportError> {
        named("CellData", name)?
            .map(|a| as_ints(reader.values(a, cell_count)?, name))
            .transpose()
    };
    let domains = match int_array("domain")? {
        Some(d) => d,
        None => int_array("MaterialIDs")?
            .ok_or_else(|| malformed("no DataArray named domain (or MaterialIDs) in <CellData>"))?,
    };
    let rings = int_array("boundary_ring")?;
    let edges = int_array("boundary_edge")?;
    let to_i32 = |name: &str, cell: usize, v: i128| {
        i32::try_from(v).map_err(|_| malformed(format!("{name} value {cell} is {v}")))
    };

    let mut mesh = ReadMesh {
        nodes,
        ..ReadMesh::default()
    };
    let mut position = 0usize;
    for (cell, &kind) in types.iter().enumerate() {
        let domain = to_i32("domain", cell, domains[cell])?;
        if kind == i128::from(VTK_TRIANGLE) {
            let mut triangle = [0u32; 3];
            for (slot, &v) in triangle
                .iter_mut()
                .zip(&connectivity[position..position + 3])
            {
                *slot = node_index(cell, v)?;
            }
            position += 3;
            mesh.triangles.push(triangle);
            mesh.triangle_domain.push(domain);
        } else {
            let a = node_index(cell, connectivity[position])?;
            let b = node_index(cell, connectivity[position + 1])?;
            position += 2;
            let pick = |values: &Option<Vec<i128>>, name: &str| -> Result<u32, ExportError> {
                match values {
                    None => Ok(0),
                    Some(v) => u32::try_from(v[cell])
                        .map_err(|_| malformed(format!("{name} value {cell} is {}", v[cell]))),
                }
            };
            mesh.boundary_edges.push(ReadBoundaryEdge {
                nodes: [a, b],
                domain,
                ring: pick(&rings, "boundary_ring")?,
                edge: pick(&edges, "boundary_edge")?,
            });
        }
    }
    if let Some(spacing) = named("PointData", "spacing")? {
        mesh.node_spacing = as_floats(reader.values(spacing, node_count)?);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::BoundaryEdge;

    /// Two triangles of the unit square, with awkward floats and two boundary edges.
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
            boundary_edges: vec![
                BoundaryEdge {
                    nodes: [0, 1],
                    domain: 1,
                    ring: 0,
                    edge: 3,
                },
                BoundaryEdge {
                    nodes: [2, 3],
                    domain: 0,
                    ring: 2,
                    edge: 0,
                },
            ],
            ..Mesh::default()
        }
    }

    fn written(mesh: &Mesh, encoding: VtuEncoding) -> Vec<u8> {
        let mut bytes = Vec::new();
        let options = WriteOptions {
            vtu_encoding: encoding,
            quality: true,
            ..WriteOptions::default()
        };
        write_vtu_with(mesh, &mut bytes, &options).expect("write to memory");
        bytes
    }

    #[test]
    fn round_trip_is_bitwise_in_every_encoding() {
        let mesh = two_triangles();
        for encoding in [VtuEncoding::Ascii, VtuEncoding::Base64, VtuEncoding::Raw] {
            let back = read_vtu(&written(&mesh, encoding)[..]).expect("read back");
            assert_eq!(back.triangles, mesh.triangles, "{encoding:?}");
            assert_eq!(back.triangle_domain, mesh.triangle_domain, "{encoding:?}");
            let bits = |v: &[[f64; 2]]| {
                v.iter()
                    .flat_map(|p| p.map(f64::to_bits))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&back.nodes), bits(&mesh.nodes), "{encoding:?}");
            let sbits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(sbits(&back.node_spacing), sbits(&mesh.node_spacing));
            let edges: Vec<_> = mesh
                .boundary_edges
                .iter()
                .map(|e| ReadBoundaryEdge {
                    nodes: e.nodes,
                    domain: e.domain,
                    ring: e.ring,
                    edge: e.edge,
                })
                .collect();
            assert_eq!(back.boundary_edges, edges, "{encoding:?}");
        }
    }

    #[test]
    fn base64_file_is_well_formed_xml() {
        let bytes = written(&two_triangles(), VtuEncoding::Base64);
        let text = String::from_utf8(bytes).unwrap();
        roxmltree::Document::parse(&text).expect("well-formed");
        assert!(text.contains("MaterialIDs") && text.contains("radius_ratio"));
    }

    #[test]
    fn empty_mesh_round_trips() {
        for encoding in [VtuEncoding::Ascii, VtuEncoding::Raw] {
            let back = read_vtu(&written(&Mesh::default(), encoding)[..]).expect("read back");
            assert_eq!(back, ReadMesh::default());
        }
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
        mesh.nodes[2][1] = f64::NAN;
        let error = write_vtu(&mesh, &mut Vec::new()).unwrap_err();
        assert!(error.to_string().contains("node 2"), "{error}");
    }

    #[test]
    fn every_truncation_is_an_error_not_a_panic() {
        for encoding in [VtuEncoding::Ascii, VtuEncoding::Base64, VtuEncoding::Raw] {
            let bytes = written(&two_triangles(), encoding);
            for length in 0..bytes.len() - "</VTKFile>\n".len() {
                assert!(
                    read_vtu(&bytes[..length]).is_err(),
                    "{encoding:?}: prefix of {length} bytes was accepted"
                );
            }
        }
    }

    fn read_edited(from: &str, to: &str) -> ExportError {
        let text = String::from_utf8(written(&two_triangles(), VtuEncoding::Ascii)).unwrap();
        assert!(text.contains(from), "test edit {from:?} does not apply");
        read_vtu(text.replacen(from, to, 1).as_bytes())
            .expect_err(&format!("edited file was accepted: {from:?} -> {to:?}"))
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
                "NumberOfPoints=\"-1\"",
                "not a count",
            ),
            (
                "NumberOfCells=\"4\"",
                "NumberOfCells=\"18446744073709551615\"",
                "too large",
            ),
            ("\n0 2 3\n", "\n0 2 4\n", "cell 1 refers to node 4"),
            ("\n0.05\n", "\n0.05x\n", "spacing value 0 is \"0.05x\""),
            ("\n6\n", "\n7\n", "offsets value 1 is 7"),
            ("</Cells>", "", "Cells"),
            ("\n1\n-7\n", "\n1\n-7.5\n", "domain value 1"),
        ];
        for &(from, to, expected) in cases {
            let error = read_edited(from, to);
            assert!(
                matches!(error, ExportError::Malformed { .. }),
                "{from} -> {to}: {error}"
            );
            assert!(
                error.to_string().contains(expected),
                "{from} -> {to}: {error}"
            );
        }
    }

    #[test]
    fn domain_falls_back_to_material_ids_and_one_is_required() {
        let text = String::from_utf8(written(&two_triangles(), VtuEncoding::Ascii)).unwrap();
        let renamed = text.replacen("Name=\"domain\"", "Name=\"region\"", 1);
        assert_eq!(
            read_vtu(renamed.as_bytes()).unwrap().triangle_domain,
            vec![1, -7]
        );
        let neither = renamed.replacen("Name=\"MaterialIDs\"", "Name=\"zone\"", 1);
        let error = read_vtu(neither.as_bytes()).unwrap_err();
        assert!(
            error.to_string().contains("domain (or MaterialIDs)"),
            "{error}"
        );
    }

    #[test]
    fn unsupported_content_is_reported() {
        let cases: &[(&str, &str, &str)] = &[
            ("\n5 5 3 3\n", "\n5 9 3 3\n", "cell 1 has VTK type 9"),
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
        ];
        for &(from, to, expected) in cases {
            let error = read_edited(from, to);
            assert!(
                matches!(error, ExportError::Unsupported { .. }),
                "{from} -> {to}: {error}"
            );
            assert!(
                error.to_string().contains(expected),
                "{from} -> {to}: {error}"
            );
        }
    }

    #[test]
    fn file_write_is_atomic_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.vtu");
        write_vtu_file(&two_triangles(), &path).unwrap();
        assert_eq!(read_vtu_file(&path).unwrap().triangles.len(), 2);
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("two.vtu")]);
        // A bad mesh leaves the old file untouched.
        let before = std::fs::read(&path).unwrap();
        let mut bad = two_triangles();
        bad.triangle_domain.clear();
        assert!(write_vtu_file(&bad, &path).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), before);
        // A directory that does not exist is an I/O error naming the path.
        let missing = dir.path().join("missing/x.vtu");
        let error = write_vtu_file(&two_triangles(), &missing).unwrap_err();
        assert!(
            error.is_io() && error.to_string().contains("missing/x.vtu"),
            "{error}"
        );
    }
}
