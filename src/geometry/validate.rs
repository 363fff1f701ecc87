use super::{Geometry, GeometryError, ValidGeometry};
pub(crate) fn validate(_g: &Geometry) -> Result<ValidGeometry, GeometryError> {
    todo!()
}
