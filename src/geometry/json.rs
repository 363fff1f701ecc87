//! Reader for the `psmesh-geometry` JSON format, version 1
//! (see `shared/geometries/README.md`).
//!
//! The text is read twice: first only `format` and `version` (so that a file
//! of another format or version gets that message, not a confusing field
//! error), then the whole document. Unknown fields are ignored so that later
//! versions can add optional data. The geometry is built through the public
//! `add_*` helpers, so index errors read the same as for API users.

use super::{Geometry, GeometryError};
use serde::Deserialize;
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

pub(crate) fn parse(text: &str) -> Result<Geometry, GeometryError> {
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
    parse(&text)
}
