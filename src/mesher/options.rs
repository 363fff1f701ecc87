//! [`Options`]: every knob of the mesher with its documented default and
//! range, checked once by [`Options::validate`] before any stage runs.

pub use crate::boundary::BoundaryMethod;
use crate::error::MeshError;
pub use crate::fe::Renumber;
use crate::geometry::ValidGeometry;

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
    /// tested against the cavity it would open (the paper expects more
    /// points than the direct method and a smoother density transition).
    /// Smoothing as for `Direct`.
    #[cfg_attr(feature = "serde", serde(rename = "pretest"))]
    PreTest,
    /// psmesh's quality method, the default: an equilateral lattice where
    /// a domain's spacing is uniform, frontal-Delaunay point placement
    /// elsewhere (new points on the bisector of a front edge at the height
    /// of the equilateral triangle of the mean spacing of its three
    /// corners), smoothing that improves the worst triangle of every node's
    /// star, then circumcentre insertion into the triangles still below 30
    /// degrees.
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
    /// Interior point method. Default: [`InteriorMethod::Quality`]
    /// (smallest angles of 30 degrees and more away from sharp corners, mean
    /// radius ratio 0.97 and more on the shared cases, at Triangle's speed
    /// on a uniform disk: BENCHMARKS.md). [`InteriorMethod::Direct`] and
    /// [`InteriorMethod::PreTest`] are the paper's methods, kept so its
    /// results can be reproduced.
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
    /// Upper bound on the number of mesh nodes, in [3, 1073741823]. The
    /// expected node count (the integral of 1/h along the boundary, then of
    /// 1/h^2 over the domains times 2 / sqrt(3), the node density of an
    /// equilateral mesh; within a few per cent of the real count) is
    /// computed before any large allocation: when it exceeds the budget,
    /// meshing fails at once with [`MeshError::LimitReached`], the
    /// prediction in its message. When interior insertion reaches the
    /// budget all the same, insertion stops, the mesh is returned and
    /// [`crate::Report::budget_exhausted`] is set. Default: 50,000,000
    /// nodes, a mesh that peaks at about 7 GB of memory (141 bytes per
    /// node: `psmesh mesh square.json --spacing-factor 0.01` makes 4.84
    /// million nodes at a peak RSS of 684 MB), well within a 24 GB machine.
    pub max_nodes: usize,
    /// How boundary points are placed along each edge. Default:
    /// [`BoundaryMethod::Equidistributed`] (pieces that match the spacing);
    /// [`BoundaryMethod::Halving`] is the paper's recursive midpoint
    /// insertion of eq. (5) and eq. (6).
    pub boundary_method: BoundaryMethod,
    /// Degree of the interpolating B-splines of curved segments (eq. (3),
    /// eq. (4)), in [1, 7]: 3 (cubic) by default. A segment with fewer data
    /// points than the degree needs gets a lower degree (an open segment of
    /// 3 points is a quadratic, of 2 a straight line). Default: 3.
    pub spline_degree: u32,
    /// Curvature refinement, as Gmsh's `MeshSizeFromCurvature`: when N > 0,
    /// the spacing on a curved segment is capped at 2 pi R / N, R the local
    /// radius of curvature, so a full turn gets at least N boundary points.
    /// 0 turns it off; otherwise in [1, 10000]. Default: 0.
    pub min_points_per_turn: f64,
    /// Worker threads for the per-domain stages (interior points, smoothing,
    /// the last flips), the domains in parallel; those the domains leave
    /// over (one domain on two cores) share each domain's smoothing: 0 uses
    /// one per core. The mesh is bitwise the same for any number. In
    /// [0, 1024]. Default: 0.
    pub threads: usize,
    /// The domains to mesh, by id; empty meshes all of them (the default).
    /// The boundary is always discretised for the whole model, so a run over
    /// some domains gives exactly the nodes along every shared edge, and
    /// exactly the triangles of those domains, that the whole-model run
    /// gives: MPI ranks can mesh their own domains without communicating.
    /// With the quality guarantee, whose interface splits are decided from
    /// the meshes of both domains of an interface, the domains up to two
    /// interfaces away are meshed too, as far as those decisions need, and
    /// not output.
    pub domains: Vec<i32>,
    /// Spacing gradation g, a limit of the spacing field
    /// (`crate::spacing`, ARCHITECTURE.md "The spacing field"): the
    /// background's node spacings are lowered to the smallest
    /// `h_j + g * d` over the nodes j, `d` the distance along its edges,
    /// and the background is refined until its linear interpolant carries
    /// that limit, so the spacing grows by about g per unit length
    /// (|grad h| <= g, as JIGSAW's and Gmsh's size-field smoothing) and a
    /// fine well spacing beside a coarse one grows in steps. Only spacings
    /// are lowered; the boundary is placed again where the limit reaches
    /// it. 0 turns it off; otherwise in (0, 10]. Default: 0.2.
    ///
    /// 0.2 because it is what brought every shared case to the quality bar
    /// (30 degrees) with the default method when the limit was applied on
    /// the boundary stage's table alone (`cargo run --release --example
    /// gradation_study` prints the figures of the current field).
    pub gradation: f64,
    /// The smallest angle, degrees, the quality method guarantees
    /// (`interior::guarantee`, the quality method only): every triangle
    /// below it that neither touches an input corner sharper than 60
    /// degrees nor spans its wedge has its free corners moved to their
    /// stars' max-min positions, and where that is not enough gets a
    /// Steiner point (an off-centre, else the circumcentre or, away from a
    /// segment it may not split, the centroid); a point that would
    /// encroach one of the domain's own segments splits the segment
    /// instead, and an interface segment is split in both its domains by
    /// the interface passes (see ARCHITECTURE.md, "The quality
    /// guarantee"). It refines below the
    /// spacing field where the angle needs it, down to 1/1024 of it. 0
    /// turns the guarantee off; otherwise in [20, 34]. Default: 30. Above
    /// 32 the refinement can run out of its work budget (an error, never a
    /// silent stop), as every Delaunay refinement can near 34 degrees: on
    /// 300 random nested geometries, none up to 33 and 2 at 34; and one at
    /// 33 and five at 34 end with triangles left below the bar, counted in
    /// `Report::guarantee_left` (2 at 33; 2 to 15 at 34). While the
    /// centroid was tried beside a segment left unsplit, 1 ran out at 33
    /// and 6 at 34, and 2 left triangles at 33.
    pub min_angle: f64,
    /// How the nodes are numbered once the mesh is made (the same mesh in
    /// any case): [`Renumber::Hilbert`] (the default, the stages' order,
    /// good for cache), [`Renumber::Rcm`] (reverse Cuthill-McKee, for
    /// banded and skyline solvers) or [`Renumber::None`]. The report gives
    /// the bandwidth and profile before and after.
    pub renumber: Renumber,
    /// Element order, 1 (linear triangles, the default) or 2: one mid-edge
    /// node per edge (on the B-spline at the arc-length midpoint for an
    /// edge of a curved boundary or interface, at the chord midpoint
    /// elsewhere), numbered after the corners, and the 6-node triangles in
    /// [`crate::Mesh::triangles6`]. A curved mid-edge node that would give a
    /// triangle a scaled Jacobian below 0.2 is pulled towards the chord
    /// (counted in the report).
    pub element_order: u32,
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
            boundary_method: BoundaryMethod::Equidistributed,
            spline_degree: 3,
            min_points_per_turn: 0.0,
            threads: 0,
            domains: Vec::new(),
            gradation: 0.2,
            min_angle: 30.0,
            renumber: Renumber::Hilbert,
            element_order: 1,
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
        if !(1..=2).contains(&self.element_order) {
            return bad(
                "element_order",
                f64::from(self.element_order),
                "must be 1 or 2",
            );
        }
        if !(1..=7).contains(&self.spline_degree) {
            return bad(
                "spline_degree",
                self.spline_degree as f64,
                "must be in [1, 7]",
            );
        }
        if self.threads > 1024 {
            return bad("threads", self.threads as f64, "must be in [0, 1024]");
        }
        let n = self.min_points_per_turn;
        if !(n == 0.0 || (1.0..=10_000.0).contains(&n)) {
            return bad("min_points_per_turn", n, "must be 0 (off) or in [1, 10000]");
        }
        let g = self.gradation;
        if !(g == 0.0 || (g > 0.0 && g <= 10.0)) {
            return bad("gradation", g, "must be 0 (off) or in (0, 10]");
        }
        let a = self.min_angle;
        if !(a == 0.0 || (20.0..=34.0).contains(&a)) {
            return bad("min_angle", a, "must be 0 (off) or in [20, 34] degrees");
        }
        Ok(())
    }
}

impl Options {
    /// The ids of the domains to mesh, in the geometry's order: all of them,
    /// or those [`Options::domains`] names (each must exist, once).
    pub fn domain_ids(&self, valid: &ValidGeometry) -> Result<Vec<i32>, MeshError> {
        let all: Vec<i32> = valid.domains.iter().map(|d| d.id).collect();
        if self.domains.is_empty() {
            return Ok(all);
        }
        for (k, id) in self.domains.iter().enumerate() {
            if !all.contains(id) || self.domains[..k].contains(id) {
                return Err(MeshError::InvalidOption {
                    name: "domains",
                    value: f64::from(*id),
                    rule: "must name existing domains, each once",
                });
            }
        }
        Ok(all
            .into_iter()
            .filter(|id| self.domains.contains(id))
            .collect())
    }
}
