//! Geometry errors: one variant per broken rule, each naming the place.
//!
//! Places are given as the user gave them: domain ids (not positions), ring
//! positions within their domain (0 = outer), point indices into
//! `Geometry::points`, and edge positions `k` of a ring as given, where edge
//! `k` runs from `points[k]` to `points[(k + 1) % n]`.

/// The broad class of a [`GeometryError`], for callers (the C ABI, the CLI)
/// that map errors to status codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GeometryErrorKind {
    /// A point index out of range or an unknown domain id.
    InvalidIndex,
    /// A geometric or structural rule is broken.
    InvalidGeometry,
    /// A file could not be read.
    Io,
    /// The JSON text is not valid JSON, or not the `psmesh-geometry` format version 1.
    Parse,
}

/// A broken geometry rule, naming the place.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// `add_points` got a coordinate array that is not twice the spacing array.
    #[error("{xy_len} coordinates given for {spacing_len} spacings (need two coordinates, x and y, per point)")]
    PointArrayMismatch {
        /// Length of the interleaved coordinate array.
        xy_len: usize,
        /// Length of the spacing array.
        spacing_len: usize,
    },
    /// A domain id is zero or negative.
    #[error("domain id {id} is not allowed (domain ids must be positive integers)")]
    InvalidDomainId {
        /// The id given.
        id: i32,
    },
    /// Two domains have the same id.
    #[error("domain id {id} is used twice (domain ids must be unique)")]
    DuplicateDomainId {
        /// The repeated id.
        id: i32,
    },
    /// A ring was added to a domain id that does not exist.
    #[error("domain {id} does not exist (add the domain before its rings)")]
    UnknownDomain {
        /// The id asked for.
        id: i32,
    },
    /// A ring refers to a point that does not exist.
    #[error("domain {domain}, ring {ring}: position {position} refers to point {index}, but there are only {point_count} points")]
    RingPointOutOfRange {
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
        /// Position within the ring.
        position: usize,
        /// The bad point index.
        index: u32,
        /// Number of points in the geometry.
        point_count: usize,
    },
    /// An embedded point refers to a point that does not exist.
    #[error("embedded point {position} refers to point {index}, but there are only {point_count} points")]
    EmbeddedPointOutOfRange {
        /// Position within the embedded points.
        position: usize,
        /// The bad point index.
        index: u32,
        /// Number of points in the geometry.
        point_count: usize,
    },
    /// An embedded line refers to a point that does not exist.
    #[error("embedded line {line}: position {position} refers to point {index}, but there are only {point_count} points")]
    EmbeddedLinePointOutOfRange {
        /// Index of the embedded line.
        line: usize,
        /// Position within the line.
        position: usize,
        /// The bad point index.
        index: u32,
        /// Number of points in the geometry.
        point_count: usize,
    },
    /// The curved flags of a ring are not one per edge.
    #[error("domain {domain}, ring {ring}: {flags} curved flags given for {edges} edges (need one flag per edge, or none)")]
    CurvedFlagCount {
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
        /// Number of flags given.
        flags: usize,
        /// Number of edges (= points) of the ring.
        edges: usize,
    },
    /// A curved edge position (JSON `curved`) is not an edge of the ring.
    #[error("domain {domain}, ring {ring}: curved edge {edge} does not exist (the ring has {edges} edges, numbered from 0)")]
    CurvedEdgeOutOfRange {
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
        /// The edge position given.
        edge: u32,
        /// Number of edges of the ring.
        edges: usize,
    },
    /// The geometry has no domain.
    #[error("the geometry has no domain (at least one is needed)")]
    NoDomains,
    /// A domain has no ring.
    #[error("domain {domain} has no ring (a domain needs an outer ring)")]
    DomainWithoutRings {
        /// Domain id.
        domain: i32,
    },
    /// A ring has fewer than three points.
    #[error("domain {domain}, ring {ring}: only {points} points (a ring needs at least 3)")]
    RingTooShort {
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
        /// Number of points given.
        points: usize,
    },
    /// A ring visits the same point twice.
    #[error("domain {domain}, ring {ring}: point {index} appears twice, at positions {first} and {second} (a ring must not visit a point twice)")]
    RepeatedRingPoint {
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
        /// The repeated point index.
        index: u32,
        /// First position of the point in the ring.
        first: usize,
        /// Second position of the point in the ring.
        second: usize,
    },
    /// An embedded line has fewer than two points.
    #[error("embedded line {line}: only {points} points (a line needs at least 2)")]
    EmbeddedLineTooShort {
        /// Index of the embedded line.
        line: usize,
        /// Number of points given.
        points: usize,
    },
    /// An embedded line visits the same point twice.
    #[error("embedded line {line}: point {index} appears twice, at positions {first} and {second} (a line must not visit a point twice)")]
    RepeatedLinePoint {
        /// Index of the embedded line.
        line: usize,
        /// The repeated point index.
        index: u32,
        /// First position.
        first: usize,
        /// Second position.
        second: usize,
    },
    /// A point has a coordinate that is NaN or infinite.
    #[error("point {point}: coordinates ({x}, {y}) are not finite numbers")]
    NonFiniteCoordinate {
        /// Point index.
        point: u32,
        /// x as given.
        x: f64,
        /// y as given.
        y: f64,
    },
    /// The caller's background mesh has arrays that do not fit together.
    #[error("background mesh: {rule}")]
    BackgroundMeshShape {
        /// What does not fit.
        rule: String,
    },
    /// A node of the caller's background mesh breaks a rule.
    #[error("background mesh node {node} at ({x}, {y}) with spacing {spacing}: {rule}")]
    BackgroundMeshNode {
        /// The node's index.
        node: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// Its spacing.
        spacing: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A triangle of the caller's background mesh is inverted, flat or
    /// names a node that does not exist.
    #[error("background mesh triangle {triangle} (nodes {corners:?}): {rule}")]
    BackgroundMeshTriangle {
        /// The triangle's index.
        triangle: usize,
        /// Its three node indices.
        corners: [u32; 3],
        /// The rule it breaks.
        rule: String,
    },
    /// The caller's spacing raster has a shape that does not fit.
    #[error("spacing raster: {rule}")]
    RasterShape {
        /// What does not fit.
        rule: String,
    },
    /// A cell of the caller's spacing raster has a value that is neither
    /// NaN (no constraint) nor a positive finite spacing.
    #[error("spacing raster cell (column {column}, row {row}): value {value} is not allowed (NaN for no constraint, else a positive finite spacing)")]
    RasterValue {
        /// Column i of the cell.
        column: usize,
        /// Row j of the cell (0: the south row).
        row: usize,
        /// The value given.
        value: f64,
    },
    /// Every cell of the caller's spacing raster is NaN.
    #[error("spacing raster of {nx} x {ny} cells has no valid cell (every value is NaN)")]
    RasterNoValidCell {
        /// Cells per row.
        nx: usize,
        /// Rows.
        ny: usize,
    },
    /// A point spacing is not positive or not finite.
    #[error("point {point}: spacing {spacing} is not allowed (the spacing must be a positive finite length)")]
    InvalidSpacing {
        /// Point index.
        point: u32,
        /// The spacing given.
        spacing: f64,
    },
    /// Two different points used by the geometry lie at exactly the same place.
    #[error("points {first} and {second} are at the same place ({x}, {y}) (use one point index for both)")]
    CoincidentPoints {
        /// The lower point index.
        first: u32,
        /// The higher point index.
        second: u32,
        /// Their x.
        x: f64,
        /// Their y.
        y: f64,
    },
    /// All points of a ring lie on one straight line.
    #[error(
        "domain {domain}, ring {ring}: all points lie on one line (a ring must enclose an area)"
    )]
    ZeroAreaRing {
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
    },
    /// Two edges of one ring cross, touch or fold back onto each other.
    #[error("domain {domain}, ring {ring}: edge {first_edge} {meeting} edge {second_edge} (a ring must not cross, touch or overlap itself)")]
    RingSelfIntersection {
        /// How the edges meet.
        meeting: Meeting,
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
        /// The lower edge position.
        first_edge: usize,
        /// The higher edge position.
        second_edge: usize,
    },
    /// Edges of two different rings cross (or, where validation could not
    /// split one at the other's point, touch or overlap) away from shared
    /// points and edges.
    #[error("domain {domain_a}, ring {ring_a}, edge {edge_a} {meeting} domain {domain_b}, ring {ring_b}, edge {edge_b} (rings may only meet at shared points and shared edges)")]
    RingsIntersect {
        /// How the edges meet.
        meeting: Meeting,
        /// Domain id of the first ring.
        domain_a: i32,
        /// Position of the first ring.
        ring_a: usize,
        /// Edge position in the first ring.
        edge_a: usize,
        /// Domain id of the second ring.
        domain_b: i32,
        /// Position of the second ring.
        ring_b: usize,
        /// Edge position in the second ring.
        edge_b: usize,
    },
    /// Two rings pass through a shared point and cross each other there.
    #[error("domain {domain_a}, ring {ring_a} crosses domain {domain_b}, ring {ring_b} at point {point} (rings may touch at a shared point but not cross)")]
    RingsCrossAtPoint {
        /// Domain id of the first ring.
        domain_a: i32,
        /// Position of the first ring.
        ring_a: usize,
        /// Domain id of the second ring.
        domain_b: i32,
        /// Position of the second ring.
        ring_b: usize,
        /// The shared point index.
        point: u32,
    },
    /// An inner ring does not lie inside its domain's outer ring.
    #[error(
        "domain {domain}, ring {ring}: the inner ring does not lie inside the outer ring (ring 0)"
    )]
    InnerRingOutside {
        /// Domain id.
        domain: i32,
        /// Position of the inner ring.
        ring: usize,
    },
    /// An inner ring lies inside (or coincides with) another inner ring of the same domain.
    #[error("domain {domain}: inner ring {inner} overlaps inner ring {outer}: it lies inside it (inner rings of one domain must not lie inside each other)")]
    NestedInnerRings {
        /// Domain id.
        domain: i32,
        /// Position of the enclosing inner ring.
        outer: usize,
        /// Position of the enclosed inner ring.
        inner: usize,
    },
    /// One domain lies inside another domain's region.
    #[error("domain {inner} overlaps domain {outer}: it lies inside domain {outer}'s region (domains must not overlap; give domain {inner}'s outer ring as an inner ring of domain {outer})")]
    DomainInsideDomain {
        /// Id of the enclosed domain.
        inner: i32,
        /// Id of the enclosing domain.
        outer: i32,
    },
    /// Two domains have the same outer ring.
    #[error("domain {first} overlaps domain {second}: they have the same outer ring (domains must not overlap)")]
    IdenticalOuterRings {
        /// Id of the first domain.
        first: i32,
        /// Id of the second domain.
        second: i32,
    },
    /// An edge is run in the same direction by two rings (their regions overlap).
    #[error("domain {domain_a} (ring {ring_a}, edge {edge_a}) overlaps domain {domain_b} (ring {ring_b}, edge {edge_b}) along the edge between points {a} and {b}: both lie on the same side of it (a shared edge must be listed in opposite directions)")]
    EdgeSameDirection {
        /// First end point.
        a: u32,
        /// Second end point.
        b: u32,
        /// Domain id of the first use.
        domain_a: i32,
        /// Ring of the first use.
        ring_a: usize,
        /// Edge position of the first use.
        edge_a: usize,
        /// Domain id of the second use.
        domain_b: i32,
        /// Ring of the second use.
        ring_b: usize,
        /// Edge position of the second use.
        edge_b: usize,
    },
    /// An edge is used by more than two rings.
    #[error("the edge between points {a} and {b} is used by {uses} rings (an edge can border at most two domains)")]
    EdgeUsedTooOften {
        /// First end point.
        a: u32,
        /// Second end point.
        b: u32,
        /// Number of ring uses.
        uses: usize,
    },
    /// An edge has the same domain on both sides.
    #[error("the edge between points {a} and {b} has domain {domain} on both sides (rings {ring_a} and {ring_b}); merge the rings")]
    EdgeSameDomainBothSides {
        /// First end point.
        a: u32,
        /// Second end point.
        b: u32,
        /// Domain id.
        domain: i32,
        /// Ring of the first use.
        ring_a: usize,
        /// Ring of the second use.
        ring_b: usize,
    },
    /// An edge shared by two domains is curved on one side only.
    #[error("the edge between points {a} and {b} is curved in domain {curved_domain} (ring {curved_ring}, edge {curved_edge}) but straight in domain {straight_domain} (ring {straight_ring}, edge {straight_edge}); a shared edge is curved on both sides or on neither")]
    CurvedMismatch {
        /// First end point.
        a: u32,
        /// Second end point.
        b: u32,
        /// Domain id where the edge is curved.
        curved_domain: i32,
        /// Ring where the edge is curved.
        curved_ring: usize,
        /// Edge position where the edge is curved.
        curved_edge: usize,
        /// Domain id where the edge is straight.
        straight_domain: i32,
        /// Ring where the edge is straight.
        straight_ring: usize,
        /// Edge position where the edge is straight.
        straight_edge: usize,
    },
    /// An embedded point is not strictly inside any domain.
    #[error("embedded point {position} (point {point}) is not inside any domain (it is outside, in a hole, or on a boundary)")]
    EmbeddedPointOutside {
        /// Position within the embedded points.
        position: usize,
        /// Point index.
        point: u32,
    },
    /// A vertex or segment of an embedded line is not strictly inside any domain.
    #[error("embedded line {line}, position {position} (point {point}) is not inside any domain (it is outside, in a hole, or on a boundary)")]
    EmbeddedLineOutside {
        /// Index of the embedded line.
        line: usize,
        /// Position of the vertex (or of the segment's first vertex) in the line.
        position: usize,
        /// Point index.
        point: u32,
    },
    /// An embedded line segment runs along a ring edge (or crosses or
    /// touches one where validation could not split them).
    #[error("embedded line {line}, segment {segment} {meeting} domain {domain}, ring {ring}, edge {edge} (a line may cross or end on a ring edge, but not run along it)")]
    EmbeddedLineCrossesRing {
        /// How the segment and the edge meet.
        meeting: Meeting,
        /// Index of the embedded line.
        line: usize,
        /// Segment position within the line.
        segment: usize,
        /// Domain id.
        domain: i32,
        /// Ring position.
        ring: usize,
        /// Edge position.
        edge: usize,
    },
    /// Two embedded line segments overlap (or, within one line, cross or
    /// touch) away from shared points.
    #[error("embedded line {line_a}, segment {segment_a} {meeting} embedded line {line_b}, segment {segment_b} (lines may cross each other, but not run along each other, and a line must not cross or touch itself)")]
    EmbeddedLinesCross {
        /// How the segments meet.
        meeting: Meeting,
        /// First line.
        line_a: usize,
        /// Segment in the first line.
        segment_a: usize,
        /// Second line.
        line_b: usize,
        /// Segment in the second line.
        segment_b: usize,
    },
    /// An embedded line crosses a curved ring edge between the curve's data
    /// points: the crossing node would have to lie on the curve, which
    /// validation knows only by its chord.
    #[error("embedded line {line}, segment {segment} crosses domain {domain}, ring {ring}, edge {edge}, which is curved (a crossing node can be made on straight edges only; add the crossing as a data point of both the curve and the line)")]
    LineCrossesCurve {
        /// Index of the embedded line.
        line: usize,
        /// Segment position within the line.
        segment: usize,
        /// Domain id.
        domain: i32,
        /// Ring position.
        ring: usize,
        /// Edge position.
        edge: usize,
    },
    /// A curved segment, once discretised, crosses or touches itself, another
    /// boundary or an embedded feature: the interpolating B-spline overshoots
    /// between its data points.
    #[error("the curve through points {points:?} {breaks} once discretised (the interpolating B-spline overshoots there; add data points to the curve where it bends, or move it away from what it meets)")]
    CurveCrosses {
        /// The curved segment's data points, in its direction.
        points: Vec<u32>,
        /// What happens, e.g. "crosses domain 2, ring 1, edge 3".
        breaks: String,
    },
    /// The geometry is valid in its own coordinates, but some of its
    /// features are smaller than the resolution of the frame the mesh is
    /// made in (2^-48 of the bounding box, see
    /// [`crate::predicates::LocalFrame`]): points meet, or a ring flattens or
    /// touches, once the coordinates are rounded there.
    #[error("points {points:?} are too close together (or a domain is too thin) for the coordinates' resolution: relative to the bounding box, {detail}; features below 2^-48 (about 3.6e-15) of the bounding box cannot be meshed")]
    BelowResolution {
        /// The input points involved (ends of the edges that meet, or the
        /// points that coincide).
        points: Vec<u32>,
        /// What happens at the frame's resolution (the broken rule).
        detail: String,
    },
    /// A file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid JSON or does not have the expected structure.
    #[error("line {line}, column {column}: {message}")]
    Json {
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The `format` field is missing or is not `psmesh-geometry`.
    #[error("not a psmesh geometry: format is {found} (expected \"psmesh-geometry\")")]
    WrongFormat {
        /// What the file says (JSON text), or `missing`.
        found: String,
    },
    /// The `version` field is missing or not supported.
    #[error("psmesh-geometry version {found} is not supported (this reader knows version 1)")]
    UnsupportedVersion {
        /// What the file says (JSON text), or `missing`.
        found: String,
    },
}

/// How two edges that must not meet there meet, as the error messages say it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Meeting {
    /// Each passes from one side of the other to its other side, at one
    /// point inside both.
    Crosses,
    /// An end point of one lies on the other, or on it, without crossing.
    Touches,
    /// They run along each other for some length (or are the same edge).
    Overlaps,
}

impl std::fmt::Display for Meeting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Meeting::Crosses => "crosses",
            Meeting::Touches => "touches",
            Meeting::Overlaps => "overlaps",
        })
    }
}

/// An edge a crossing error names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrossingPlace {
    /// Edge `edge` (position as given) of ring `ring` of domain `domain`.
    RingEdge {
        /// Domain id.
        domain: i32,
        /// Ring position within the domain.
        ring: usize,
        /// Edge position within the ring.
        edge: usize,
    },
    /// Segment `segment` of embedded line `line`.
    LineSegment {
        /// Embedded line.
        line: usize,
        /// Segment within the line.
        segment: usize,
    },
}

impl GeometryError {
    /// The two edges a crossing error (two ring edges, a ring edge and an
    /// embedded segment, or two embedded segments) names; `None` for any
    /// other error.
    pub fn crossing_places(&self) -> Option<[CrossingPlace; 2]> {
        use CrossingPlace::{LineSegment, RingEdge};
        match *self {
            GeometryError::RingSelfIntersection {
                domain,
                ring,
                first_edge,
                second_edge,
                ..
            } => Some([
                RingEdge {
                    domain,
                    ring,
                    edge: first_edge,
                },
                RingEdge {
                    domain,
                    ring,
                    edge: second_edge,
                },
            ]),
            GeometryError::RingsIntersect {
                domain_a,
                ring_a,
                edge_a,
                domain_b,
                ring_b,
                edge_b,
                ..
            } => Some([
                RingEdge {
                    domain: domain_a,
                    ring: ring_a,
                    edge: edge_a,
                },
                RingEdge {
                    domain: domain_b,
                    ring: ring_b,
                    edge: edge_b,
                },
            ]),
            GeometryError::EmbeddedLineCrossesRing {
                line,
                segment,
                domain,
                ring,
                edge,
                ..
            } => Some([
                RingEdge { domain, ring, edge },
                LineSegment { line, segment },
            ]),
            GeometryError::LineCrossesCurve {
                line,
                segment,
                domain,
                ring,
                edge,
            } => Some([
                RingEdge { domain, ring, edge },
                LineSegment { line, segment },
            ]),
            GeometryError::EmbeddedLinesCross {
                line_a,
                segment_a,
                line_b,
                segment_b,
                ..
            } => Some([
                LineSegment {
                    line: line_a,
                    segment: segment_a,
                },
                LineSegment {
                    line: line_b,
                    segment: segment_b,
                },
            ]),
            _ => None,
        }
    }

    /// How the two edges of a crossing error meet; `None` for any other
    /// error.
    pub fn meeting(&self) -> Option<Meeting> {
        match *self {
            GeometryError::RingSelfIntersection { meeting, .. }
            | GeometryError::RingsIntersect { meeting, .. }
            | GeometryError::EmbeddedLineCrossesRing { meeting, .. }
            | GeometryError::EmbeddedLinesCross { meeting, .. } => Some(meeting),
            GeometryError::LineCrossesCurve { .. } => Some(Meeting::Crosses),
            _ => None,
        }
    }

    /// The broad class of this error.
    pub fn kind(&self) -> GeometryErrorKind {
        use GeometryError as E;
        match self {
            E::UnknownDomain { .. }
            | E::RingPointOutOfRange { .. }
            | E::EmbeddedPointOutOfRange { .. }
            | E::EmbeddedLinePointOutOfRange { .. } => GeometryErrorKind::InvalidIndex,
            E::Io { .. } => GeometryErrorKind::Io,
            E::Json { .. } | E::WrongFormat { .. } | E::UnsupportedVersion { .. } => {
                GeometryErrorKind::Parse
            }
            _ => GeometryErrorKind::InvalidGeometry,
        }
    }
}
