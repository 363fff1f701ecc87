//! The spacing field of a run (`crate::spacing`): built from the boundary
//! stage's first table, it decides whether the boundary must be placed
//! again (where it is finer than the spacing the boundary points were
//! placed with), and it limits every vertex's spacing.

use std::collections::HashMap;

use crate::boundary::{Boundary, BoundaryMethod, BoundarySettings};
use crate::error::MeshError;
use crate::geometry::ValidGeometry;
use crate::mesher::Options;
use crate::predicates::LocalFrame;
use crate::spacing::{build_field, Feature, FieldCursor, SpacingField};
use crate::triangulation::{Triangulation, VertexKind, NO_VERTEX, RECTANGLE_VERTICES};

/// Boundary stages at most: the first, and two placed again with the field
/// of the one before (each can show features too fine for the one before).
pub(super) const BOUNDARY_PASSES: usize = 3;

/// Background nodes the refinement may add, per node of the boundary
/// stage's table, on top of [`EXTRA_BACKGROUND_NODES`].
const BACKGROUND_NODES_PER_TABLE_NODE: usize = 4;

/// Background nodes the refinement may add in any case.
const EXTRA_BACKGROUND_NODES: usize = 1 << 16;

/// The field of the recovered table `tri` (see `crate::spacing`), with the
/// frame and the input spacings for queries in user units.
pub(super) fn build(
    tri: &Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
    frame: &LocalFrame,
    options: &Options,
) -> Result<SpacingField, MeshError> {
    let mut features = vec![Feature::None; tri.vertex_count()];
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        if v != NO_VERTEX {
            features[v as usize] = Feature::Point(i as u32);
        }
    }
    let mut segments = HashMap::new();
    for chain in &boundary.chains {
        let edge = &valid.edges[chain.edge as usize];
        let feature = Feature::Edge {
            edge: chain.edge,
            ends: [edge.a, edge.b],
        };
        for &v in &chain.vertices {
            if features[v as usize] == Feature::None {
                features[v as usize] = feature;
            }
        }
        for w in chain.vertices.windows(2) {
            segments.insert((w[0].min(w[1]), w[0].max(w[1])), feature);
        }
    }
    let max_new = BACKGROUND_NODES_PER_TABLE_NODE
        .saturating_mul(tri.vertex_count())
        .saturating_add(EXTRA_BACKGROUND_NODES)
        .min(options.max_nodes);
    let mut field = build_field(tri, &features, &segments, options.gradation, max_new)?;
    field.set_frame(
        *frame,
        valid
            .points
            .iter()
            .map(|p| p.spacing * options.spacing_factor),
    );
    Ok(field)
}

/// True when the boundary must be placed again: the field is finer than
/// the spacing some boundary-stage vertex of `tri` was placed with (a
/// feature-size or gradation limit reached the boundary). With the paper's
/// recursive halving (`BoundaryMethod::Halving`) the boundary keeps eq.
/// (5)'s points, and the field applies inside only.
pub(super) fn caps_boundary(
    tri: &Triangulation,
    field: &SpacingField,
    settings: &BoundarySettings,
) -> bool {
    if settings.method == BoundaryMethod::Halving || field.constant_value().is_some() {
        return false;
    }
    let mut cursor = FieldCursor::new(field);
    (RECTANGLE_VERTICES..tri.vertex_count() as u32).any(|v| {
        !matches!(tri.kind(v), VertexKind::Removed | VertexKind::Rectangle)
            && cursor.at(tri.point(v)) < tri.spacing(v)
    })
}

/// Every vertex's spacing becomes the field's at its position (the
/// boundary points were placed with at most that, see `caps_boundary`).
pub(super) fn limit_spacings(tri: &mut Triangulation, field: &SpacingField) {
    let mut cursor = FieldCursor::new(field);
    for v in RECTANGLE_VERTICES..tri.vertex_count() as u32 {
        if matches!(tri.kind(v), VertexKind::Removed | VertexKind::Rectangle) {
            continue;
        }
        let h = cursor.at(tri.point(v));
        tri.set_spacing(v, h);
    }
}
