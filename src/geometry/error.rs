//! Geometry errors.
/// A broken geometry rule, naming the place.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// Placeholder.
    #[error("todo")]
    Todo,
}
