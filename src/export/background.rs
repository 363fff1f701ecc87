//! A background mesh for the caller's spacing field read from a mesh file
//! psmesh wrote (its nodes, triangles and the point array `spacing`), so
//! that a mesh, its spacing array edited, goes back in as the field of the
//! next mesh (`psmesh mesh --background MESH.vtu`, a JSON geometry's
//! `spacing_fields.background_mesh`).

use std::path::Path;

use super::{read_file, ExportError};
use crate::geometry::{BackgroundMesh, Geometry, GeometryError};

/// Reads the mesh file at `path` (`.vtu`, `.msh`, `.node`; see
/// [`read_file`]) as a background mesh; a file without a spacing per node
/// is refused, naming the file.
pub fn read_background_mesh(path: &Path) -> Result<BackgroundMesh, GeometryError> {
    let shown = path.display().to_string();
    let mesh = read_file(path).map_err(|e| match e {
        ExportError::Io { source, .. } => GeometryError::Io {
            path: shown.clone(),
            message: source.to_string(),
        },
        other => GeometryError::BackgroundMeshShape {
            rule: format!("{shown}: {other}"),
        },
    })?;
    if mesh.node_spacing.len() != mesh.nodes.len() {
        return Err(GeometryError::BackgroundMeshShape {
            rule: format!("{shown} has no point array `spacing` (one spacing per node)"),
        });
    }
    Ok(BackgroundMesh {
        nodes: mesh.nodes,
        triangles: mesh.triangles,
        spacing: mesh.node_spacing,
    })
}

/// Reads the background mesh file `geometry` names
/// (`CallerFields::background_mesh_file`, from a JSON geometry) into its
/// caller fields; nothing to do when it names none.
pub fn read_background_mesh_file(geometry: &mut Geometry) -> Result<(), GeometryError> {
    if let Some(file) = geometry.caller_fields.background_mesh_file.clone() {
        geometry.set_background_mesh(read_background_mesh(&file)?);
    }
    Ok(())
}
