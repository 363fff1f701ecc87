//! The caller's spacing fields: a background mesh, a function and a raster,
//! each a wanted spacing h(x, y) in the user's coordinates and length unit.
//! The mesher takes, at every point, the minimum of the geometry's own
//! field and every caller field given there, then limits it by the
//! gradation (ARCHITECTURE.md, "The spacing field").
//!
//! Only the input model and its rules live here; the mesher samples the
//! fields on its background triangulation (`crate::spacing`).

use std::fmt;
use std::sync::Arc;

use glam::DVec2;

use super::GeometryError;
use crate::predicates::{orient2d, Orientation};

/// A spacing given on a triangle mesh, linear inside each triangle (the
/// previous mesh of an adaptive loop, with the spacing an error estimator
/// wants at its nodes). Points outside it keep the geometry's field.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BackgroundMesh {
    /// Node coordinates, `[x, y]`.
    pub nodes: Vec<[f64; 2]>,
    /// Triangles, three node indices each, counter-clockwise.
    pub triangles: Vec<[u32; 3]>,
    /// The wanted spacing at every node (positive, finite).
    pub spacing: Vec<f64>,
}

/// A regular grid of spacings, as GIS tools export them: cell (i, j)
/// covers `[x0 + i c, x0 + (i + 1) c] x [y0 + j c, y0 + (j + 1) c]` and its
/// value holds at the cell's centre; `values[j * nx + i]`, row j = 0 the
/// lowest (south) row first (an ESRI ASCII grid lists the north row first:
/// reverse its rows). NaN is "no constraint". Bilinear between the centres
/// of the four cells around a point (the valid ones among them, their
/// weights scaled to sum to one), the nearest centre's row or column
/// beyond the outer centres; no constraint outside the grid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpacingRaster {
    /// Lower-left corner of the grid, `[x0, y0]`.
    pub origin: [f64; 2],
    /// Side of a (square) cell, > 0.
    pub cell_size: f64,
    /// Cells per row.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// `nx * ny` values, row by row from the south; NaN: no constraint.
    pub values: Vec<f64>,
}

impl SpacingRaster {
    /// The raster's spacing at `(x, y)`; `None` outside the grid or where
    /// the four surrounding cells are all NaN.
    pub fn value_at(&self, x: f64, y: f64) -> Option<f64> {
        if self.nx == 0 || self.ny == 0 || !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let c = self.cell_size;
        let (gx, gy) = ((x - self.origin[0]) / c, (y - self.origin[1]) / c);
        if !(0.0..=self.nx as f64).contains(&gx) || !(0.0..=self.ny as f64).contains(&gy) {
            return None;
        }
        // Coordinates in units of cells from the first centre, clamped to
        // the centres' box.
        let fx = (gx - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let fy = (gy - 0.5).clamp(0.0, (self.ny - 1) as f64);
        let i0 = (fx.floor() as usize).min(self.nx.saturating_sub(2));
        let j0 = (fy.floor() as usize).min(self.ny.saturating_sub(2));
        let i1 = (i0 + 1).min(self.nx - 1);
        let j1 = (j0 + 1).min(self.ny - 1);
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let corners = [
            ((1.0 - tx) * (1.0 - ty), self.values[j0 * self.nx + i0]),
            (tx * (1.0 - ty), self.values[j0 * self.nx + i1]),
            ((1.0 - tx) * ty, self.values[j1 * self.nx + i0]),
            (tx * ty, self.values[j1 * self.nx + i1]),
        ];
        if corners.iter().all(|(_, v)| !v.is_nan()) {
            let [(w00, v00), (w10, v10), (w01, v01), (w11, v11)] = corners;
            return Some(w00 * v00 + w10 * v10 + w01 * v01 + w11 * v11);
        }
        let (mut sum, mut weight) = (0.0, 0.0);
        for (w, v) in corners {
            if !v.is_nan() && w > 0.0 {
                sum += w * v;
                weight += w;
            }
        }
        (weight > 0.0).then(|| sum / weight)
    }
}

/// A spacing function h(x, y) of the user's coordinates. psmesh calls it
/// only from the thread that calls the mesher, during the run, at the
/// nodes of its background triangulation (a bounded number of times); a
/// value that is not finite and positive stops the run with an error
/// naming x and y.
#[derive(Clone)]
pub struct SpacingFunction(pub Arc<dyn Fn(f64, f64) -> f64 + Send + Sync>);

impl SpacingFunction {
    /// Wraps a closure.
    pub fn new(f: impl Fn(f64, f64) -> f64 + Send + Sync + 'static) -> Self {
        Self(Arc::new(f))
    }

    /// The function's value at `(x, y)`.
    pub fn value_at(&self, x: f64, y: f64) -> f64 {
        (self.0)(x, y)
    }
}

impl fmt::Debug for SpacingFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("SpacingFunction(..)")
    }
}

impl PartialEq for SpacingFunction {
    /// The same closure (not merely one with the same values).
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// The caller's spacing fields of a geometry, at most one of each kind;
/// every one given applies (the minimum of all, and of the geometry's own
/// field). Large arrays are shared, not copied, by validation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CallerFields {
    /// A spacing on a triangle mesh.
    pub background_mesh: Option<Arc<BackgroundMesh>>,
    /// A spacing function.
    pub function: Option<SpacingFunction>,
    /// A raster of spacings.
    pub raster: Option<Arc<SpacingRaster>>,
    /// The background mesh file a JSON geometry names (`spacing_fields`,
    /// relative to the geometry file when read from one): read into
    /// `background_mesh` by `psmesh::export::read_background_mesh_file`
    /// (the CLI and `psm_geometry_read_json` do), refused by validation
    /// until then.
    pub background_mesh_file: Option<std::path::PathBuf>,
}

impl CallerFields {
    /// True when no caller field is given.
    pub fn is_empty(&self) -> bool {
        self.background_mesh.is_none() && self.function.is_none() && self.raster.is_none()
    }

    /// Every rule of the caller fields, each error naming the place.
    pub(crate) fn check(&self) -> Result<(), GeometryError> {
        if let (Some(file), None) = (&self.background_mesh_file, &self.background_mesh) {
            return Err(GeometryError::BackgroundMeshShape {
                rule: format!(
                    "the file {} is named but not read (read it with \
                     psmesh::export::read_background_mesh_file)",
                    file.display()
                ),
            });
        }
        if let Some(mesh) = &self.background_mesh {
            check_background_mesh(mesh)?;
        }
        if let Some(raster) = &self.raster {
            check_raster(raster)?;
        }
        Ok(())
    }
}

fn check_background_mesh(mesh: &BackgroundMesh) -> Result<(), GeometryError> {
    if mesh.spacing.len() != mesh.nodes.len() {
        return Err(GeometryError::BackgroundMeshShape {
            rule: format!(
                "{} spacings given for {} nodes (one spacing per node)",
                mesh.spacing.len(),
                mesh.nodes.len()
            ),
        });
    }
    if mesh.triangles.is_empty() {
        return Err(GeometryError::BackgroundMeshShape {
            rule: "it has no triangle".to_string(),
        });
    }
    for (node, (p, &h)) in mesh.nodes.iter().zip(&mesh.spacing).enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(GeometryError::BackgroundMeshNode {
                node,
                x: p[0],
                y: p[1],
                spacing: h,
                rule: "its coordinates must be finite",
            });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(GeometryError::BackgroundMeshNode {
                node,
                x: p[0],
                y: p[1],
                spacing: h,
                rule: "its spacing must be a positive finite length",
            });
        }
    }
    let n = mesh.nodes.len();
    for (triangle, t) in mesh.triangles.iter().enumerate() {
        if let Some(&bad) = t.iter().find(|&&v| v as usize >= n) {
            return Err(GeometryError::BackgroundMeshTriangle {
                triangle,
                corners: *t,
                rule: format!("node {bad} does not exist (there are {n} nodes)"),
            });
        }
        let [a, b, c] = t.map(|v| DVec2::from(mesh.nodes[v as usize]));
        match orient2d(a, b, c) {
            Orientation::CounterClockwise => {}
            Orientation::Clockwise => {
                return Err(GeometryError::BackgroundMeshTriangle {
                    triangle,
                    corners: *t,
                    rule: "it is inverted (its corners run clockwise)".to_string(),
                })
            }
            Orientation::Collinear => {
                return Err(GeometryError::BackgroundMeshTriangle {
                    triangle,
                    corners: *t,
                    rule: "it is flat (its corners are collinear)".to_string(),
                })
            }
        }
    }
    Ok(())
}

fn check_raster(raster: &SpacingRaster) -> Result<(), GeometryError> {
    let shape = |rule: String| Err(GeometryError::RasterShape { rule });
    if !(raster.origin[0].is_finite() && raster.origin[1].is_finite()) {
        return shape(format!(
            "origin ({}, {}) is not finite",
            raster.origin[0], raster.origin[1]
        ));
    }
    if !(raster.cell_size.is_finite() && raster.cell_size > 0.0) {
        return shape(format!(
            "cell size {} is not a positive finite length",
            raster.cell_size
        ));
    }
    if raster.nx == 0 || raster.ny == 0 || raster.nx.checked_mul(raster.ny).is_none() {
        return shape(format!("{} x {} cells", raster.nx, raster.ny));
    }
    if raster.values.len() != raster.nx * raster.ny {
        return shape(format!(
            "{} values given for {} x {} cells",
            raster.values.len(),
            raster.nx,
            raster.ny
        ));
    }
    let mut valid = 0usize;
    for (k, &v) in raster.values.iter().enumerate() {
        if v.is_nan() {
            continue;
        }
        if !(v.is_finite() && v > 0.0) {
            return Err(GeometryError::RasterValue {
                column: k % raster.nx,
                row: k / raster.nx,
                value: v,
            });
        }
        valid += 1;
    }
    if valid == 0 {
        return Err(GeometryError::RasterNoValidCell {
            nx: raster.nx,
            ny: raster.ny,
        });
    }
    Ok(())
}
