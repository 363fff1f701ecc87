//! [`MeshError`]: why no mesh was made. It sits below every stage, so the
//! stages report failures without knowing the module that orders them.

use crate::geometry::GeometryError;

/// Why no mesh was made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The geometry breaks a rule of the format.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// An option is out of its range.
    #[error("option {name} = {value} is invalid: {rule}")]
    InvalidOption {
        /// Option name, as in [`Options`](crate::Options).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A generated node (boundary point, pseudo-point) fell exactly on an
    /// existing node: the geometry has features closer than floating point
    /// can separate.
    #[error("a node at ({x}, {y}) (local frame) coincides with an existing node: {detail}")]
    CoincidentNodes {
        /// x of the new node, local frame.
        x: f64,
        /// y of the new node, local frame.
        y: f64,
        /// Which node it hit.
        detail: String,
    },
    /// The caller's spacing function gave a value that is not a finite
    /// positive spacing.
    #[error("the spacing function returned {value} at ({x}, {y}) (a spacing must be a positive finite length)")]
    InvalidSpacingFunction {
        /// x of the point, user coordinates.
        x: f64,
        /// y of the point, user coordinates.
        y: f64,
        /// The value returned.
        value: f64,
    },
    /// A bounded loop ran out of work budget before the stage could finish.
    #[error("{stage}: limit reached: {detail}")]
    LimitReached {
        /// Stage name.
        stage: &'static str,
        /// What ran out.
        detail: String,
    },
    /// A mesh invariant was found broken: a bug in psmesh, reported rather than panicking.
    #[error("internal error in {stage}: {detail}")]
    Internal {
        /// Stage name.
        stage: &'static str,
        /// What broke.
        detail: String,
    },
}
