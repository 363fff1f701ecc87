use super::{Geometry, GeometryError};
pub(crate) fn parse(_text: &str) -> Result<Geometry, GeometryError> {
    todo!()
}
pub(crate) fn read_file(_path: &std::path::Path) -> Result<Geometry, GeometryError> {
    todo!()
}
