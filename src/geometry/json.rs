//! Reader for the `psmesh-geometry` JSON format, version 1
//! (see `shared/geometries/README.md`).
//!
//! The text is read twice: first only `format` and `version` (so that a file
//! of another format or version gets that message, not a confusing field
//! error), then the whole document. Unknown fields are ignored so that later
//! versions can add optional data. Numbers are read correctly rounded (the
//! nearest double to the decimal text, serde_json's `float_roundtrip`), so a
//! coordinate written with 17 significant digits comes back bit for bit; a
//! UTF-8 byte-order mark before the text is skipped. The geometry is built through the public
//! `add_*` helpers, so index errors read the same as for API users.

use super::{Geometry, GeometryError};
use std::path::PathBuf;

use serde::Deserialize;

use super::SpacingRaster;
use serde_json::Value;

const FORMAT: &str = "psmesh-geometry";
const VERSION: u64 = 1;

#[derive(Deserialize)]
struct Header {
    format: Option<Value>,
    version: Option<Value>,
}

#[derive(Deserialize)]
struct FileV1 {
    #[serde(default)]
    name: String,
    points: Vec<[f64; 3]>,
    domains: Vec<DomainV1>,
    #[serde(default)]
    embedded: Option<EmbeddedV1>,
    #[serde(default)]
    spacing_fields: Option<SpacingFieldsV1>,
}

/// The caller's spacing fields: a background mesh file (a VTU psmesh wrote,
/// with the point array `spacing`) and an inline raster.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpacingFieldsV1 {
    #[serde(default)]
    background_mesh: Option<String>,
    #[serde(default)]
    raster: Option<RasterV1>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RasterV1 {
    origin: [f64; 2],
    cell_size: f64,
    nx: usize,
    ny: usize,
    /// Row by row from the south; `null` for no constraint.
    values: Vec<Option<f64>>,
}

#[derive(Deserialize)]
struct DomainV1 {
    id: i32,
    rings: Vec<RingV1>,
}

#[derive(Deserialize)]
struct RingV1 {
    points: Vec<u32>,
    /// Positions k of the curved edges.
    #[serde(default)]
    curved: Vec<u32>,
}

#[derive(Deserialize)]
struct EmbeddedV1 {
    #[serde(default)]
    points: Vec<u32>,
    #[serde(default)]
    lines: Vec<Vec<u32>>,
}

fn json_error(error: serde_json::Error) -> GeometryError {
    GeometryError::Json {
        line: error.line(),
        column: error.column(),
        message: error.to_string(),
    }
}

/// UTF-8 byte-order mark: some Windows editors start every file with it.
const BYTE_ORDER_MARK: char = '\u{feff}';

pub(crate) fn parse(text: &str) -> Result<Geometry, GeometryError> {
    // JSON (RFC 8259, section 8.1) lets a reader ignore a leading mark; only
    // there is it not part of the text.
    let text = text.strip_prefix(BYTE_ORDER_MARK).unwrap_or(text);
    let header: Header = serde_json::from_str(text).map_err(json_error)?;
    match &header.format {
        Some(Value::String(s)) if s == FORMAT => {}
        Some(other) => {
            return Err(GeometryError::WrongFormat {
                found: other.to_string(),
            })
        }
        None => {
            return Err(GeometryError::WrongFormat {
                found: "missing".into(),
            })
        }
    }
    match &header.version {
        Some(Value::Number(n)) if n.as_u64() == Some(VERSION) => {}
        Some(other) => {
            return Err(GeometryError::UnsupportedVersion {
                found: other.to_string(),
            })
        }
        None => {
            return Err(GeometryError::UnsupportedVersion {
                found: "missing".into(),
            })
        }
    }
    let file: FileV1 = serde_json::from_str(text).map_err(json_error)?;

    let mut geometry = Geometry::new();
    geometry.name = file.name;
    geometry.points.reserve(file.points.len());
    for [x, y, spacing] in file.points {
        geometry.add_point(x, y, spacing);
    }
    for domain in &file.domains {
        geometry.add_domain(domain.id)?;
        for (ring_position, ring) in domain.rings.iter().enumerate() {
            let edges = ring.points.len();
            let mut curved = Vec::new();
            if !ring.curved.is_empty() {
                curved = vec![false; edges];
                for &k in &ring.curved {
                    let flag =
                        curved
                            .get_mut(k as usize)
                            .ok_or(GeometryError::CurvedEdgeOutOfRange {
                                domain: domain.id,
                                ring: ring_position,
                                edge: k,
                                edges,
                            })?;
                    *flag = true;
                }
            }
            let curved = (!curved.is_empty()).then_some(curved.as_slice());
            geometry.add_ring(domain.id, &ring.points, curved)?;
        }
    }
    if let Some(fields) = file.spacing_fields {
        geometry.caller_fields.background_mesh_file = fields.background_mesh.map(PathBuf::from);
        if let Some(r) = fields.raster {
            geometry.set_spacing_raster(SpacingRaster {
                origin: r.origin,
                cell_size: r.cell_size,
                nx: r.nx,
                ny: r.ny,
                values: r.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect(),
            });
        }
    }
    if let Some(embedded) = file.embedded {
        for &point in &embedded.points {
            geometry.add_embedded_point(point)?;
        }
        for line in &embedded.lines {
            geometry.add_embedded_line(line)?;
        }
    }
    Ok(geometry)
}

pub(crate) fn read_file(path: &std::path::Path) -> Result<Geometry, GeometryError> {
    let text = std::fs::read_to_string(path).map_err(|e| GeometryError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let mut geometry = parse(&text)?;
    // A background mesh file is named relative to the geometry file.
    if let Some(file) = &mut geometry.caller_fields.background_mesh_file {
        if file.is_relative() {
            if let Some(dir) = path.parent() {
                *file = dir.join(&*file);
            }
        }
    }
    Ok(geometry)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-square geometry whose first two points have x given as text.
    fn square_with_x(first_x: &str, second_x: &str) -> String {
        format!(
            r#"{{"format": "psmesh-geometry", "version": 1,
                "points": [[{first_x}, 0.5, 1.0], [{second_x}, 2.5, 1.0],
                           [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0]],
                "domains": [{{"id": 1, "rings": [{{"points": [2, 3, 4]}}]}}]}}"#
        )
    }

    #[test]
    fn numbers_one_ulp_apart_stay_apart_and_correctly_rounded() {
        let (a, b) = ("-10846.774642989145", "-10846.774642989143");
        let expected: [f64; 2] = [a.parse().unwrap(), b.parse().unwrap()];
        assert_eq!(
            expected[0].to_bits().abs_diff(expected[1].to_bits()),
            1,
            "the two texts are neighbouring doubles"
        );
        let geometry = parse(&square_with_x(a, b)).expect("valid JSON");
        assert_eq!(geometry.points[0].x.to_bits(), expected[0].to_bits(), "{a}");
        assert_eq!(geometry.points[1].x.to_bits(), expected[1].to_bits(), "{b}");
    }

    #[test]
    fn hard_decimal_texts_read_as_the_nearest_double() {
        // Texts near halfway cases and at the ends of the range, where a fast
        // but inexact reader is off by one unit in the last place.
        let texts = [
            "-10846.774642989145",
            "9007199254740993",
            "2.2250738585072011e-308",
            "2.2250738585072012e-308",
            "1.7976931348623157e308",
            "0.30000000000000004",
            "4.9406564584124654e-324",
            "123456789012345.67890123456789",
            "0.1000000000000000055511151231257827021181583404541015625",
            "1e23",
            "8.41e21",
            "5.0e-324",
            "4503599627370496.5",
            "4503599627370497.5",
            "1.00000000000000011102230246251565404236316680908203125",
            "1.00000000000000011102230246251565404236316680908203124",
            "7.3177701707893310e+15",
            "-1.7693604452723277e-300",
        ];
        for text in texts {
            let expected: f64 = text.parse().unwrap();
            let geometry = parse(&square_with_x(text, "3.0")).expect("valid JSON");
            assert_eq!(
                geometry.points[0].x.to_bits(),
                expected.to_bits(),
                "{text} read as {:e}, the nearest double is {expected:e}",
                geometry.points[0].x
            );
        }
    }

    #[test]
    fn a_utf8_byte_order_mark_is_accepted() {
        let text = square_with_x("0.25", "0.75");
        let with_mark = format!("\u{feff}{text}");
        assert_eq!(
            parse(&with_mark).expect("a leading byte-order mark is skipped"),
            parse(&text).expect("valid JSON")
        );
        // Only at the very start: elsewhere it is an error in the text.
        let inside = text.replacen('{', "{\u{feff}", 1);
        assert!(matches!(parse(&inside), Err(GeometryError::Json { .. })));
        // Through a file too, where the mark arrives as the bytes EF BB BF.
        let path = std::env::temp_dir().join(format!("psmesh-bom-{}.json", std::process::id()));
        std::fs::write(&path, [&[0xEF, 0xBB, 0xBF][..], text.as_bytes()].concat())
            .expect("write the scratch file");
        let read = read_file(&path);
        let _ = std::fs::remove_file(&path);
        assert_eq!(read.expect("file with a BOM"), parse(&text).unwrap());
    }
}
