//! The spacing field of a run (`crate::spacing`): built from the boundary
//! stage's first table, it decides whether the boundary must be placed
//! again (where it is finer than the spacing the boundary points were
//! placed with), and it limits every vertex's spacing.

use std::collections::HashMap;

use crate::boundary::{Boundary, BoundaryMethod, BoundarySettings};
use crate::error::MeshError;
use crate::geometry::{CallerFields, SpacingFunction, SpacingRaster, ValidGeometry};
use crate::mesher::Options;
use crate::predicates::LocalFrame;
use crate::spacing::{build_field, CallerInput, Feature, FieldAtTable, FieldCursor, SpacingField};
use crate::triangulation::{Triangulation, VertexKind, NO_VERTEX, RECTANGLE_VERTICES};
use glam::DVec2;

/// Boundary stages at most: the first, and two placed again with the field
/// of the one before (each can show features too fine for the one before).
pub(super) const BOUNDARY_PASSES: usize = 3;

/// Background nodes the refinement may add, per node of the boundary
/// stage's table, on top of [`EXTRA_BACKGROUND_NODES`].
const BACKGROUND_NODES_PER_TABLE_NODE: usize = 4;

/// Background nodes the refinement may add in any case.
const EXTRA_BACKGROUND_NODES: usize = 1 << 16;

/// Most samples of the caller's fields per build of the field (each
/// build also adds at most as many background nodes).
const MAX_CALLER_SAMPLES: usize = 1 << 22;

/// The caller's fields (`Geometry::caller_fields`) in the local frame and
/// units, spacing factor applied: the minimum of those given at a point.
/// The function is called from the thread that runs the mesher only (the
/// field is built before the domains go to the worker threads).
pub(super) struct CallerSampler<'a> {
    frame: LocalFrame,
    factor: f64,
    /// The background mesh as a field of its own (local frame and units).
    mesh: Option<SpacingField>,
    hint: u32,
    /// How far outside the background mesh a point still takes its value.
    slack: f64,
    function: Option<&'a SpacingFunction>,
    raster: Option<&'a SpacingRaster>,
    /// Where the caller's fields have detail (see `CallerInput::seeds`):
    /// the background mesh's nodes.
    seeds: Vec<DVec2>,
}

impl<'a> CallerSampler<'a> {
    /// The sampler of `fields`, `None` when there are none.
    pub(super) fn new(
        fields: &'a CallerFields,
        frame: &LocalFrame,
        options: &Options,
    ) -> Option<Self> {
        if fields.is_empty() {
            return None;
        }
        let factor = options.spacing_factor;
        let mesh = fields.background_mesh.as_ref().map(|m| {
            let points: Vec<DVec2> = m.nodes.iter().map(|p| frame.to_local(p[0], p[1])).collect();
            let values = m
                .spacing
                .iter()
                .map(|&h| frame.length_to_local(h * factor))
                .collect();
            SpacingField::from_mesh(points, values, m.triangles.clone())
        });
        // A raster is sampled like a function (and gives the same field as
        // the function that interpolates it); its cells are no seeds.
        let seeds: Vec<DVec2> = mesh
            .as_ref()
            .map_or_else(Vec::new, |m| m.node_positions().to_vec());
        Some(Self {
            seeds,
            frame: *frame,
            factor,
            mesh,
            hint: u32::MAX,
            slack: 1e-9,
            function: fields.function.as_ref(),
            raster: fields.raster.as_deref(),
        })
    }

    /// The caller's spacing at `p` (local frame and units).
    fn sample(&mut self, p: DVec2) -> Result<Option<f64>, MeshError> {
        let mut wanted: Option<f64> = None;
        let mut take = |h: f64| wanted = Some(wanted.map_or(h, |w: f64| w.min(h)));
        if let Some(mesh) = &self.mesh {
            if let Some(h) = mesh.value_inside(p, &mut self.hint, self.slack) {
                take(h);
            }
        }
        let [x, y] = self.frame.to_user(p);
        if let Some(raster) = self.raster {
            if let Some(h) = raster.value_at(x, y) {
                take(self.frame.length_to_local(h * self.factor));
            }
        }
        if let Some(function) = self.function {
            let value = function.value_at(x, y);
            if !(value.is_finite() && value > 0.0) {
                return Err(MeshError::InvalidSpacingFunction { x, y, value });
            }
            take(self.frame.length_to_local(value * self.factor));
        }
        Ok(wanted)
    }
}

/// The field of the recovered table `tri` (see `crate::spacing`), with the
/// frame and the input spacings for queries in user units; the caller's
/// fields join it through `caller`. With it, what the build knows of the
/// field at `tri`'s vertices and along its segments (`FieldAtTable`).
pub(super) fn build(
    tri: &Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
    frame: &LocalFrame,
    options: &Options,
    caller: Option<&mut CallerSampler<'_>>,
) -> Result<(SpacingField, FieldAtTable), MeshError> {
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
    let max_samples = MAX_CALLER_SAMPLES.min(options.max_nodes);
    let (mut field, known) = match caller {
        None => build_field(tri, &features, &segments, options.gradation, max_new, None)?,
        Some(caller) => {
            let seeds = std::mem::take(&mut caller.seeds);
            let mut sample = |p: DVec2| caller.sample(p);
            let input = CallerInput {
                spacing: &mut sample,
                seeds: &seeds,
                max_samples,
            };
            let field = build_field(
                tri,
                &features,
                &segments,
                options.gradation,
                max_new,
                Some(input),
            );
            caller.seeds = seeds;
            field?
        }
    };
    field.set_frame(
        *frame,
        valid
            .points
            .iter()
            .map(|p| p.spacing * options.spacing_factor),
    );
    Ok((field, known))
}

/// The field at vertex `v` of the table it was built from: its value at
/// the node (`known`, see `build`), else the field queried there.
fn at_vertex(
    tri: &Triangulation,
    known: &FieldAtTable,
    cursor: &mut FieldCursor<'_>,
    v: u32,
) -> f64 {
    match known.at_vertex.get(v as usize) {
        Some(&h) if !h.is_nan() => h,
        _ => cursor.at(tri.point(v)),
    }
}

/// The field must be finer than a boundary vertex's spacing by more than
/// this part of it for [`caps_boundary`]. A boundary placed again with the
/// field as its cap gets the field's values up to rounding, and the next
/// field, built on that boundary, is below them at some vertices by 1e-16
/// to 1e-14 of the spacing; the deficits a placement is for are 1e-6 of it
/// and more. On 120 random stars (`benches/random_stars.py`, seeds 7 and
/// 8) the test after the second placement found rounding alone on 62,
/// which were placed a third time for nothing.
const CAP_ROUNDING: f64 = 1e-9;

/// True when the boundary must be placed again: the field is finer than
/// the spacing some boundary-stage vertex of `tri` was placed with (a
/// feature-size or gradation limit reached the boundary), by more than
/// [`CAP_ROUNDING`] of it. With the paper's
/// recursive halving (`BoundaryMethod::Halving`) the boundary keeps eq.
/// (5)'s points, and the field applies inside only.
pub(super) fn caps_boundary(
    tri: &Triangulation,
    field: &SpacingField,
    known: &FieldAtTable,
    settings: &BoundarySettings,
) -> bool {
    if settings.method == BoundaryMethod::Halving || field.constant_value().is_some() {
        return false;
    }
    let mut cursor = FieldCursor::new(field);
    (RECTANGLE_VERTICES..tri.vertex_count() as u32).any(|v| {
        !matches!(tri.kind(v), VertexKind::Removed | VertexKind::Rectangle)
            && at_vertex(tri, known, &mut cursor, v) < tri.spacing(v) * (1.0 - CAP_ROUNDING)
    })
}

/// Every vertex's spacing becomes the field's at its position (the
/// boundary points were placed with at most that, see `caps_boundary`).
pub(super) fn limit_spacings(tri: &mut Triangulation, field: &SpacingField, known: &FieldAtTable) {
    let mut cursor = FieldCursor::new(field);
    for v in RECTANGLE_VERTICES..tri.vertex_count() as u32 {
        if matches!(tri.kind(v), VertexKind::Removed | VertexKind::Rectangle) {
            continue;
        }
        let h = at_vertex(tri, known, &mut cursor, v);
        tri.set_spacing(v, h);
    }
}
