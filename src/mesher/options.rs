//! [`Options`]: every knob of the mesher with its documented default and
//! range, checked once by [`Options::validate`] before any stage runs.

use crate::error::MeshError;

/// How interior points are generated (paper III.F).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum InteriorMethod {
    /// The direct method (III.F.1, eq. (10) and eq. (11)): the centroid of a triangle is
    /// accepted when its practical spacing exceeds the smallest corner spacing.
    /// Smoothing is the paper's Laplacian step (eq. (14)).
    Direct,
    /// The pre-test method (III.F.2, eq. (12) and eq. (13)): the centroid is
    /// tested against the cavity it would open; more points than the direct
    /// method and a smoother density transition. Smoothing as for `Direct`.
    #[cfg_attr(feature = "serde", serde(rename = "pretest"))]
    PreTest,
    /// psmesh's quality method: frontal-Delaunay point placement (new points
    /// on the bisector of a front edge at the height of the equilateral
    /// triangle of the local spacing), smoothing that improves the worst
    /// triangle of every node's star, then circumcentre insertion into the
    /// triangles still below 30 degrees.
    #[default]
    Quality,
}

impl InteriorMethod {
    /// The method's name on the command line and in JSON: `direct`,
    /// `pretest` or `quality`.
    pub fn name(self) -> &'static str {
        match self {
            InteriorMethod::Direct => "direct",
            InteriorMethod::PreTest => "pretest",
            InteriorMethod::Quality => "quality",
        }
    }
}

/// Every knob of the mesher, each with a documented default.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Options {
    /// Interior point method. Default: [`InteriorMethod::Quality`]; the
    /// paper's pipeline is [`InteriorMethod::Direct`] or [`InteriorMethod::PreTest`].
    pub method: InteriorMethod,
    /// The adjust parameter alpha of eq. (10), in [0.5, 2.0]. Default: 1.3.
    ///
    /// The paper gives alpha a range of 0.5 to 1.0. With alpha <= 1 the
    /// direct method stops refining a triangle once the mean distance from
    /// its centroid to its corners reaches the spacing, which leaves edges
    /// of 1.2 to 1.7 times the spacing: on the unit square with spacing 0.05
    /// alpha = 1.0 gives 606 triangles and a spacing efficiency tau of 0.79,
    /// alpha = 1.3 gives 940 triangles (an equilateral mesh has 924) and
    /// tau = 0.87, the best of the range; larger values over-refine (tau
    /// 0.85 at 1.5). psmesh therefore accepts alpha up to 2.0 and defaults
    /// to 1.3; values in [0.5, 1.0] reproduce the paper. The table comes from
    /// `cargo run --release --example alpha_study`.
    pub alpha: f64,
    /// Laplacian smoothing sweeps (eq. (14)); 0 turns smoothing off. Default: 4.
    pub smoothing_iterations: u32,
    /// Relaxation factor beta of eq. (14), in (0, 1]. Default: 0.8.
    pub relaxation: f64,
    /// Multiplies every input spacing (as Gmsh's -clscale), > 0. Default: 1.0.
    pub spacing_factor: f64,
    /// Upper bound on the number of mesh nodes; reaching it stops point
    /// insertion and sets [`Report::budget_exhausted`]. Default: 50,000,000.
    pub max_nodes: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            method: InteriorMethod::Quality,
            alpha: 1.3,
            smoothing_iterations: 4,
            relaxation: 0.8,
            spacing_factor: 1.0,
            max_nodes: 50_000_000,
        }
    }
}

impl Options {
    /// Checks every option against its documented range.
    pub fn validate(&self) -> Result<(), MeshError> {
        let bad = |name, value, rule| Err(MeshError::InvalidOption { name, value, rule });
        if !(0.5..=2.0).contains(&self.alpha) {
            return bad("alpha", self.alpha, "must be in [0.5, 2.0] (eq. (10))");
        }
        if !(self.relaxation > 0.0 && self.relaxation <= 1.0) {
            return bad(
                "relaxation",
                self.relaxation,
                "must be in (0, 1] (eq. (14))",
            );
        }
        if !(self.spacing_factor.is_finite() && self.spacing_factor > 0.0) {
            return bad(
                "spacing_factor",
                self.spacing_factor,
                "must be finite and > 0",
            );
        }
        if self.max_nodes < 3 || self.max_nodes > u32::MAX as usize / 4 {
            return bad(
                "max_nodes",
                self.max_nodes as f64,
                "must be in [3, 1073741823]",
            );
        }
        if self.smoothing_iterations > 1000 {
            return bad(
                "smoothing_iterations",
                self.smoothing_iterations as f64,
                "must be at most 1000",
            );
        }
        Ok(())
    }
}
