//! Input model: data points with a point spacing each, sub-domains made of
//! rings, embedded points and lines; validation into a [`ValidGeometry`] and
//! the JSON reader for the `psmesh-geometry` format (version 1).
//!
//! CONTRACT (shared by the mesher, the FFI layer and the CLI; keep the public
//! names and meanings stable):
//! - point indices are 0-based `u32` positions in [`Geometry::points`];
//! - ring edge `k` of a ring as given runs from `points[k]` to `points[(k+1) % n]`;
//! - validation normalises orientation (outer rings counter-clockwise, inner
//!   rings clockwise, so every ring has its domain on its left) and builds the
//!   global edge graph in which every geometric edge appears once.

mod caller_field;
mod error;
mod json;
mod segments;
mod validate;

#[cfg(test)]
mod tests;

pub use caller_field::{BackgroundMesh, CallerFields, SpacingFunction, SpacingRaster};
pub use error::{CrossingPlace, GeometryError, GeometryErrorKind, Meeting};
pub use segments::{CurvedSegment, Segmentation};

use std::path::Path;

/// One data point: position and the point spacing wanted there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputPoint {
    /// x coordinate, in the user's length unit.
    pub x: f64,
    /// y coordinate, in the user's length unit.
    pub y: f64,
    /// Wanted distance to neighbouring nodes at this point (> 0, same unit as x and y).
    pub spacing: f64,
}

/// A closed ring of boundary edges, as the user gave it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ring {
    /// Point indices in ring order; the ring closes from the last back to the first.
    pub points: Vec<u32>,
    /// `curved[k]` tells whether edge `k` is curved; empty means all straight.
    pub curved: Vec<bool>,
}

/// A sub-domain: a positive integer id and its rings (first outer, then inner).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Domain {
    /// The id reported for every triangle of this domain (> 0).
    pub id: i32,
    /// Rings: the first is the outer boundary, the others are inner boundaries.
    pub rings: Vec<Ring>,
}

/// Constraints inside domains: nodes (wells) and chains of edges (rivers, faults).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Embedded {
    /// Point indices that must become mesh nodes.
    pub points: Vec<u32>,
    /// Polylines (point indices, open chains) that must become chains of mesh edges.
    pub lines: Vec<Vec<u32>>,
}

/// A geometry being built or read: the input of the mesher.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Geometry {
    /// Free-text name (from the JSON `name`, empty when built through the API).
    pub name: String,
    /// The data points.
    pub points: Vec<InputPoint>,
    /// The sub-domains, in the order they were added.
    pub domains: Vec<Domain>,
    /// Embedded points and lines.
    pub embedded: Embedded,
    /// The caller's spacing fields (a background mesh, a function, a
    /// raster), each combined with the data points' spacings by the minimum.
    pub caller_fields: CallerFields,
}

/// Where an edge of the global edge graph is used by a ring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeUse {
    /// Domain id of the ring.
    pub domain: i32,
    /// Ring position within its domain, as the user gave it (0 = outer).
    pub ring: u32,
    /// Edge position `k` within the ring as the user gave it.
    pub edge: u32,
    /// True when the ring, in canonical orientation, runs the edge from `a` to `b`
    /// (so `domain` lies on the left of a->b); false when it runs b->a.
    pub forward: bool,
}

/// What an edge of the global edge graph is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeKind {
    /// An edge of one or two domain rings.
    Ring,
    /// A segment of embedded line `line`, segment `segment` (from `lines[line][segment]`
    /// to `lines[line][segment + 1]`).
    Embedded {
        /// Index of the line in [`Embedded::lines`].
        line: u32,
        /// Segment position within the line.
        segment: u32,
    },
}

/// One geometric edge of the global edge graph, discretised once by the mesher.
#[derive(Debug, Clone, PartialEq)]
pub struct GraphEdge {
    /// First end point (input point index).
    pub a: u32,
    /// Second end point (input point index).
    pub b: u32,
    /// Domain on the left of a->b, if any.
    pub left_domain: Option<i32>,
    /// Domain on the right of a->b, if any.
    pub right_domain: Option<i32>,
    /// Curved flag (equal on both sides for a shared edge).
    pub curved: bool,
    /// What kind of edge this is.
    pub kind: EdgeKind,
    /// The ring uses of this edge (one, or two for an edge shared by two domains;
    /// empty for an embedded line segment).
    pub uses: Vec<EdgeUse>,
}

/// A ring after validation, in canonical orientation (its domain on its left).
#[derive(Debug, Clone, PartialEq)]
pub struct ValidRing {
    /// Ring position within its domain, as the user gave it.
    pub input_ring: u32,
    /// True when the ring was given the other way round and has been reversed.
    /// Then `points` is the input list reversed, and canonical edge `j` is input
    /// edge `(2n - 2 - j) % n` run backwards (the graph's [`EdgeUse::edge`]
    /// always gives the input position).
    pub reversed: bool,
    /// Point indices in canonical order.
    pub points: Vec<u32>,
    /// For canonical edge `j` (`points[j] -> points[(j + 1) % n]`): the graph edge
    /// index and whether the ring runs it forward (a->b).
    pub edges: Vec<(u32, bool)>,
}

/// A domain after validation.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidDomain {
    /// Domain id.
    pub id: i32,
    /// Rings in canonical orientation; `rings[0]` is the outer one.
    pub rings: Vec<ValidRing>,
}

/// A point found exactly inside a segment of an embedded line that did not
/// list it; validation splits the line there (a well on a river).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct LineSplit {
    /// The embedded line.
    pub line: u32,
    /// The segment's first point, as the user gave the line.
    pub from: u32,
    /// The segment's second point.
    pub to: u32,
    /// The point on it, now a point of the line.
    pub point: u32,
}

/// A point found exactly inside a ring edge that did not list it (a ring
/// point of another ring: a T-junction; an embedded point; a point of an
/// embedded line); validation splits the edge there in every ring that
/// holds it, so that both sides of a shared edge stay the same.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct RingSplit {
    /// The edge's lower end point index.
    pub a: u32,
    /// The edge's higher end point index.
    pub b: u32,
    /// The point on it, now a point of every ring holding the edge (of
    /// the edge's curve too, when the edge is curved).
    pub point: u32,
}

/// A node where an embedded line crosses another embedded line or a ring
/// edge at a point inside both: the crossing, computed and rounded to the
/// nearest `f64`, becomes a new point (appended after the input points) of
/// both, so that they meet at a node. A crossing within 2^-40 of the
/// model's size of a point already there (an input point, another crossing
/// node) is that point instead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineCrossing {
    /// Index of the new point in [`ValidGeometry::points`] (at or past the
    /// input's point count), or of the point it snapped to.
    pub point: u32,
    /// Its coordinates.
    pub x: f64,
    /// Its coordinates.
    pub y: f64,
    /// The embedded line segment that crosses (places as the geometry
    /// stood when the crossing was found: positions count earlier splits).
    pub line: CrossingPlace,
    /// What it crosses: another embedded line's segment or a ring edge.
    pub other: CrossingPlace,
}

/// A piece of an embedded line outside every domain, dropped by
/// validation (the line is clipped at the boundary it leaves through).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ClippedPiece {
    /// The embedded line, as the user numbered it.
    pub line: u32,
    /// The piece's points, in the line's order (the end points that lie on
    /// the boundary stay points of the kept line).
    pub points: Vec<u32>,
}

/// A geometry that passed every rule: what the mesher consumes.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidGeometry {
    /// The data points, same indexing as the input.
    pub points: Vec<InputPoint>,
    /// The global edge graph: every ring edge and embedded segment once.
    pub edges: Vec<GraphEdge>,
    /// The domains, in input order.
    pub domains: Vec<ValidDomain>,
    /// Embedded points (input point indices) that must become nodes.
    pub embedded_points: Vec<u32>,
    /// Number of input edges marked curved (an edge shared by two rings
    /// counts once per ring).
    pub curved_edges: usize,
    /// The boundary cut into segments at special corner points (III.C).
    pub segmentation: Segmentation,
    /// Embedded lines split at points lying on them (segment positions of a
    /// split line count the new points).
    pub line_splits: Vec<LineSplit>,
    /// Ring edges split at points lying on them.
    pub ring_splits: Vec<RingSplit>,
    /// Nodes added where embedded lines cross each other or ring edges.
    pub crossings: Vec<LineCrossing>,
    /// Pieces of embedded lines outside every domain, dropped. When a line
    /// leaves and enters the domains again, its first kept piece keeps the
    /// line's index and each further one is appended as a new line, after
    /// the input's lines.
    pub clipped_pieces: Vec<ClippedPiece>,
    /// The geometry as repaired, when a repair changed it (`None`: the
    /// input as given). Its numbering of points, ring edges and line
    /// segments is the one [`ValidGeometry`] and the mesh's boundary edges
    /// use.
    pub repaired: Option<Geometry>,
    /// Lower-left corner of the bounding box of all referenced points.
    pub min: [f64; 2],
    /// Upper-right corner of the bounding box of all referenced points.
    pub max: [f64; 2],
    /// The caller's spacing fields, checked (shared with the geometry).
    pub caller_fields: CallerFields,
}

impl ValidGeometry {
    /// The positions of the nodes added at crossings, each once, in the
    /// order of [`ValidGeometry::crossings`] (nearly concurrent lines share
    /// one node, which several crossings then name).
    pub fn crossing_node_positions(&self) -> Vec<[f64; 2]> {
        let mut seen = std::collections::HashSet::new();
        self.crossings
            .iter()
            .filter(|c| seen.insert(c.point))
            .map(|c| [c.x, c.y])
            .collect()
    }
}

impl Geometry {
    /// An empty geometry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a point and returns its index. Values are checked by [`Geometry::validate`].
    pub fn add_point(&mut self, x: f64, y: f64, spacing: f64) -> u32 {
        self.points.push(InputPoint { x, y, spacing });
        (self.points.len() - 1) as u32
    }

    /// Appends `spacing.len()` points from interleaved `xy` (x0, y0, x1, y1, ...)
    /// and returns the index of the first. Fails when `xy.len() != 2 * spacing.len()`.
    pub fn add_points(&mut self, xy: &[f64], spacing: &[f64]) -> Result<u32, GeometryError> {
        if xy.len() != 2 * spacing.len() {
            return Err(GeometryError::PointArrayMismatch {
                xy_len: xy.len(),
                spacing_len: spacing.len(),
            });
        }
        let first = self.points.len() as u32;
        self.points.extend(
            xy.chunks_exact(2)
                .zip(spacing)
                .map(|(p, &spacing)| InputPoint {
                    x: p[0],
                    y: p[1],
                    spacing,
                }),
        );
        Ok(first)
    }

    /// Adds an empty domain with this id (> 0, unique).
    pub fn add_domain(&mut self, id: i32) -> Result<(), GeometryError> {
        if id <= 0 {
            return Err(GeometryError::InvalidDomainId { id });
        }
        if self.domains.iter().any(|d| d.id == id) {
            return Err(GeometryError::DuplicateDomainId { id });
        }
        self.domains.push(Domain {
            id,
            rings: Vec::new(),
        });
        Ok(())
    }

    /// Adds a ring to domain `domain_id` and returns its position in the domain
    /// (0 = outer). Every index must refer to a point already added; `curved`,
    /// when given, has one flag per edge (`points.len()` flags).
    pub fn add_ring(
        &mut self,
        domain_id: i32,
        points: &[u32],
        curved: Option<&[bool]>,
    ) -> Result<usize, GeometryError> {
        let point_count = self.points.len();
        let domain = self
            .domains
            .iter_mut()
            .find(|d| d.id == domain_id)
            .ok_or(GeometryError::UnknownDomain { id: domain_id })?;
        let ring = domain.rings.len();
        if let Some((position, &index)) = points
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= point_count)
        {
            return Err(GeometryError::RingPointOutOfRange {
                domain: domain_id,
                ring,
                position,
                index,
                point_count,
            });
        }
        let curved = curved.unwrap_or(&[]);
        if !curved.is_empty() && curved.len() != points.len() {
            return Err(GeometryError::CurvedFlagCount {
                domain: domain_id,
                ring,
                flags: curved.len(),
                edges: points.len(),
            });
        }
        domain.rings.push(Ring {
            points: points.to_vec(),
            curved: curved.to_vec(),
        });
        Ok(ring)
    }

    /// Adds an embedded point (a point that must become a mesh node, e.g. a well).
    /// The index must refer to a point already added.
    pub fn add_embedded_point(&mut self, point: u32) -> Result<(), GeometryError> {
        if point as usize >= self.points.len() {
            return Err(GeometryError::EmbeddedPointOutOfRange {
                position: self.embedded.points.len(),
                index: point,
                point_count: self.points.len(),
            });
        }
        self.embedded.points.push(point);
        Ok(())
    }

    /// Adds an embedded line (an open chain of at least two points that must
    /// become a chain of mesh edges, e.g. a river) and returns its index. Every
    /// index must refer to a point already added.
    pub fn add_embedded_line(&mut self, points: &[u32]) -> Result<usize, GeometryError> {
        let line = self.embedded.lines.len();
        validate::check_embedded_line_shape(line, points, self.points.len())?;
        self.embedded.lines.push(points.to_vec());
        Ok(line)
    }

    /// Reads a geometry in the `psmesh-geometry` JSON format, version 1.
    pub fn from_json_str(text: &str) -> Result<Self, GeometryError> {
        json::parse(text)
    }

    /// Reads a geometry file in the `psmesh-geometry` JSON format, version 1.
    pub fn from_json_file(path: &Path) -> Result<Self, GeometryError> {
        json::read_file(path)
    }

    /// Sets the caller's background mesh: the spacing `spacing[k]` at
    /// `nodes[k]`, linear inside each counter-clockwise triangle; replaces
    /// an earlier one. Checked by [`Geometry::validate`].
    pub fn set_background_mesh(&mut self, mesh: BackgroundMesh) {
        self.caller_fields.background_mesh = Some(std::sync::Arc::new(mesh));
    }

    /// Sets the caller's spacing function h(x, y) (see
    /// [`SpacingFunction`]); replaces an earlier one.
    pub fn set_spacing_function(&mut self, f: impl Fn(f64, f64) -> f64 + Send + Sync + 'static) {
        self.caller_fields.function = Some(SpacingFunction::new(f));
    }

    /// Sets the caller's spacing raster (see [`SpacingRaster`]); replaces
    /// an earlier one. Checked by [`Geometry::validate`].
    pub fn set_spacing_raster(&mut self, raster: SpacingRaster) {
        self.caller_fields.raster = Some(std::sync::Arc::new(raster));
    }

    /// Checks every rule of the geometry format and returns the normalised
    /// form. Topology that users draw is repaired first, exactly, and
    /// reported in the result: a point lying inside an embedded segment or
    /// a ring edge that does not list it splits the segment or edge there
    /// ([`ValidGeometry::line_splits`], [`ValidGeometry::ring_splits`]); an
    /// embedded line crossing another line or a ring edge gets a node at the
    /// crossing, in both ([`ValidGeometry::crossings`]); the pieces of an
    /// embedded line outside every domain are dropped
    /// ([`ValidGeometry::clipped_pieces`]). Places in errors found after a
    /// repair count the points it added.
    pub fn validate(&self) -> Result<ValidGeometry, GeometryError> {
        validate::validate(self)
    }

    /// [`Geometry::validate`] without the repairs: every rule as given
    /// (the curve check's synthetic geometry, whose every meeting is a fault).
    pub(crate) fn validate_as_given(&self) -> Result<ValidGeometry, GeometryError> {
        validate::validate_as_given(self)
    }
}
