!> psmesh: spacing-controlled Delaunay triangular meshes for Fortran programs.
!>
!> Fortran 2008 module over the psmesh C ABI (include/psmesh.h). Builds with
!> `gfortran -std=f2008 -Wall -Werror`; link the program with libpsmesh.a
!> (plus -lpthread -ldl -lm -lgcc_s) or libpsmesh.so.
!>
!> - Handles are derived types around type(c_ptr): psm_geometry_t,
!>   psm_options_t, psm_mesh_t. Create with *_create, release with *_destroy.
!> - Coordinates are real(c_double) :: xy(2, n).
!> - Indices are 1-based: point indices given to psm_add_ring and returned by
!>   psm_add_point(s) always; mesh outputs (triangles, neighbours, boundary
!>   edges) follow the options' index base, which psm_options_create sets to 1.
!>   A missing neighbour is PSM_NO_NEIGHBOR (-1).
!> - Output arrays are allocatable dummies that the wrappers allocate and
!>   fill: the caller owns them (Fortran frees them) and never frees C memory.
!> - Every fallible wrapper has a required integer, intent(out) :: ierr,
!>   0 (PSM_OK) on success, else a PSM_* status; psm_last_error() returns
!>   the details (rule broken and its place) as a Fortran string. Messages
!>   come from the library and count points, rings and edges from 0, as the
!>   JSON format does: "point 98" there is points(99) here. When a wrapper
!>   finds an error itself before calling the library (arrays of mismatched
!>   sizes), it stores its message in the library's per-thread last error
!>   (psm_set_last_error_message), so psm_last_error() always describes the
!>   most recent failure on the calling thread, whoever found it.
!> - Integer arguments are default integers; where the C function takes an
!>   int64_t (the node budget), the wrapper is generic and takes either
!>   integer(c_int32_t) or integer(c_int64_t), so psm_set_max_nodes(o, 100000, ierr)
!>   works with a default-kind literal.
module psmesh
  use, intrinsic :: iso_c_binding, only: c_ptr, c_null_ptr, c_associated, c_loc, &
       c_f_pointer, c_int, c_int32_t, c_int64_t, c_size_t, c_double, c_char, c_null_char, &
       c_funptr
  implicit none
  private

  ! Status codes (psm_status in psmesh.h; the numbers never change).
  integer, parameter, public :: PSM_OK = 0
  integer, parameter, public :: PSM_NULL_ARGUMENT = 1
  integer, parameter, public :: PSM_INVALID_INDEX = 2
  integer, parameter, public :: PSM_INVALID_GEOMETRY = 3
  integer, parameter, public :: PSM_BUFFER_TOO_SMALL = 4
  integer, parameter, public :: PSM_IO = 5
  integer, parameter, public :: PSM_LIMIT_REACHED = 6
  integer, parameter, public :: PSM_INTERNAL = 7
  integer, parameter, public :: PSM_INVALID_ARGUMENT = 8
  integer, parameter, public :: PSM_PARSE = 9
  !> Written by psm_mesh_neighbors across a mesh-boundary edge, for either base.
  integer(c_int32_t), parameter, public :: PSM_NO_NEIGHBOR = -1_c_int32_t
  !> Bins of psm_quality_summary_t%min_angle_histogram (5 degrees each, 0 to 60).
  integer, parameter, public :: PSM_QUALITY_HISTOGRAM_BINS = 12
  !> The direct interior-point method (paper III.F.1, eq. (10)-(11)).
  integer, parameter, public :: PSM_METHOD_DIRECT = 0
  !> The pre-test interior-point method (paper III.F.2, eq. (12)-(13)).
  integer, parameter, public :: PSM_METHOD_PRETEST = 1
  !> psmesh's quality method (frontal-Delaunay placement, worst-element smoothing, clean-up).
  integer, parameter, public :: PSM_METHOD_QUALITY = 2
  !> Node numberings for psm_set_renumber (psmesh.h PSM_RENUMBER_*).
  integer, parameter, public :: PSM_RENUMBER_HILBERT = 0
  integer, parameter, public :: PSM_RENUMBER_RCM = 1
  integer, parameter, public :: PSM_RENUMBER_NONE = 2
  !> psm_mesh_write formats (PSM_FORMAT_* in psmesh.h; the numbers never change).
  integer, parameter, public :: PSM_FORMAT_BY_EXTENSION = 0, PSM_FORMAT_VTU = 1, &
       PSM_FORMAT_MSH41 = 2, PSM_FORMAT_MSH22 = 3, PSM_FORMAT_TRIANGLE = 4, &
       PSM_FORMAT_DISV = 5, PSM_FORMAT_DISV_VORONOI = 6, PSM_FORMAT_SVG = 7
  !> VTU encodings for psm_mesh_write's vtu_encoding (PSM_VTU_* in psmesh.h).
  integer, parameter, public :: PSM_VTU_AUTO = 0, PSM_VTU_ASCII = 1, PSM_VTU_BASE64 = 2, &
       PSM_VTU_RAW = 3
  !> SVG colourings for psm_mesh_write's svg_coloring (PSM_SVG_COLOR_* in psmesh.h).
  integer, parameter, public :: PSM_SVG_COLOR_DOMAIN = 0, PSM_SVG_COLOR_QUALITY = 1

  !> A geometry being built (points with spacing, domains, rings).
  type, public :: psm_geometry_t
     type(c_ptr) :: ptr = c_null_ptr
  end type psm_geometry_t

  !> Meshing options (defaults from psm_options_create).
  type, public :: psm_options_t
     type(c_ptr) :: ptr = c_null_ptr
  end type psm_options_t

  !> A generated mesh.
  type, public :: psm_mesh_t
     type(c_ptr) :: ptr = c_null_ptr
  end type psm_mesh_t

  !> The figures of one meshing run (psm_report in psmesh.h): counts per
  !> stage and stage times in seconds.
  type, bind(C), public :: psm_report_t
     integer(c_int64_t) :: input_points
     integer(c_int64_t) :: boundary_points
     integer(c_int64_t) :: lost_edges
     integer(c_int64_t) :: pseudo_points_added
     integer(c_int64_t) :: pseudo_points_removed
     integer(c_int64_t) :: pseudo_points_left
     integer(c_int64_t) :: interior_points
     integer(c_int64_t) :: interior_rejected_near_boundary
     integer(c_int64_t) :: interior_rejected_too_close
     integer(c_int64_t) :: smoothing_moves
     integer(c_int64_t) :: smoothing_refused
     integer(c_int64_t) :: flips
     integer(c_int64_t) :: curved_segments
     integer(c_int64_t) :: line_splits
     integer(c_int64_t) :: ring_splits
     integer(c_int64_t) :: crossing_nodes
     integer(c_int64_t) :: clipped_pieces
     integer(c_int64_t) :: nodes
     integer(c_int64_t) :: triangles
     integer(c_int64_t) :: bandwidth_before       !< matrix pattern, before renumbering
     integer(c_int64_t) :: profile_before
     integer(c_int64_t) :: bandwidth              !< in the final numbering
     integer(c_int64_t) :: profile
     integer(c_int64_t) :: mid_edge_nodes         !< order 2
     integer(c_int64_t) :: mid_edge_nodes_pulled  !< towards the chord, for valid elements
     integer(c_int64_t) :: guarantee_left         !< below the angle bar, said, not silent
     integer(c_int32_t) :: budget_exhausted
     integer(c_int32_t) :: reserved
     real(c_double) :: time_validation
     real(c_double) :: time_boundary
     real(c_double) :: time_recovery
     real(c_double) :: time_field
     real(c_double) :: time_interior
     real(c_double) :: time_smoothing
     real(c_double) :: time_output
     real(c_double) :: time_total
  end type psm_report_t

  !> The quality summary of a mesh or of one domain (psm_quality_summary in
  !> psmesh.h, 304 bytes), filled by psm_mesh_quality_summary: counts >= 0,
  !> angles in degrees, edge lengths l relative to the wanted spacing s.
  type, bind(C), public :: psm_quality_summary_t
     integer(c_int32_t) :: domain                 !< the domain, 0 for the whole mesh
     integer(c_int32_t) :: reserved               !< always 0 (alignment)
     integer(c_int64_t) :: triangles
     integer(c_int64_t) :: edges                  !< unique edges
     integer(c_int64_t) :: degenerate_triangles   !< zero area
     integer(c_int64_t) :: inverted_triangles     !< clockwise
     integer(c_int64_t) :: degenerate_edges       !< no usable length or spacing
     integer(c_int64_t) :: triangles_below_30_deg !< smallest angle below 30 degrees
     integer(c_int64_t) :: triangles_at_sharp_corners !< touching a corner below 60 degrees
     integer(c_int64_t) :: triangles_below_30_deg_away_from_sharp_corners
     real(c_double) :: min_angle_deg
     real(c_double) :: max_angle_deg
     real(c_double) :: mean_min_angle_deg
     real(c_double) :: min_radius_ratio           !< 2 r_in / R_circ, 1 = equilateral
     real(c_double) :: mean_radius_ratio
     real(c_double) :: tau                        !< spacing efficiency, 1 = every edge s long
     real(c_double) :: min_length_ratio           !< smallest l/s
     real(c_double) :: max_length_ratio           !< largest l/s
     real(c_double) :: edges_within_band          !< share of edges with l/s in [0.7, 1.4]
     real(c_double) :: min_angle_away_from_sharp_corners_deg
     real(c_double) :: total_area
     real(c_double) :: min_angle_percentiles_deg(3) !< percentiles 1, 5, 50
     real(c_double) :: radius_ratio_percentiles(3)  !< percentiles 1, 5, 50
     !> bin k: smallest angle in [5(k-1), 5k) degrees, 60 in the last bin
     integer(c_int64_t) :: min_angle_histogram(PSM_QUALITY_HISTOGRAM_BINS)
  end type psm_quality_summary_t

  public :: psm_geometry_create, psm_geometry_destroy, psm_read_json, psm_validate
  public :: psm_add_point, psm_add_points, psm_add_domain, psm_add_ring, psm_add_curved_ring
  public :: psm_add_embedded_point, psm_add_embedded_line
  public :: psm_options_create, psm_options_destroy
  public :: psm_set_method, psm_set_alpha, psm_set_smoothing_iterations, psm_set_relaxation
  public :: psm_set_spacing_factor, psm_set_max_nodes, psm_set_index_base
  public :: psm_get_method, psm_get_alpha, psm_get_smoothing_iterations, psm_get_relaxation
  public :: psm_get_spacing_factor, psm_get_max_nodes, psm_get_index_base
  public :: psm_set_spline_degree, psm_get_spline_degree
  public :: psm_set_min_points_per_turn, psm_get_min_points_per_turn
  public :: psm_set_gradation, psm_get_gradation
  public :: psm_set_min_angle, psm_get_min_angle, psm_mesh_spacing_at
  public :: psm_generate, psm_mesh_destroy
  public :: psm_mesh_nodes, psm_mesh_spacing, psm_mesh_triangles, psm_mesh_domains
  public :: psm_mesh_neighbors, psm_mesh_boundary_edges, psm_mesh_report, psm_mesh_index_base
  public :: psm_set_threads, psm_get_threads, psm_set_domains, psm_get_domains, psm_mesh_domain
  public :: psm_last_error, psm_status_text, psm_library_version, psm_library_abi_version
  public :: psm_mesh_write
  public :: psm_mesh_quality_summary, psm_mesh_element_quality
  public :: psm_geometry_domains, psm_mesh_domain_builds
  public :: psm_set_domain_meshes_eager, psm_get_domain_meshes_eager
  public :: psm_set_renumber, psm_get_renumber, psm_mesh_adjacency
  public :: psm_set_element_order, psm_get_element_order, psm_mesh_triangles6
  public :: psm_mesh_min_scaled_jacobian
  public :: psm_set_background_mesh, psm_set_spacing_function, psm_set_spacing_raster

  !> Sets the node budget; takes a default (c_int32_t) or a c_int64_t integer.
  interface psm_set_max_nodes
     module procedure psm_set_max_nodes_int32, psm_set_max_nodes_int64
  end interface psm_set_max_nodes

  !> Reads the node budget into a default (c_int32_t) or a c_int64_t integer
  !> (its range, [3, 1073741823], fits either).
  interface psm_get_max_nodes
     module procedure psm_get_max_nodes_int32, psm_get_max_nodes_int64
  end interface psm_get_max_nodes

  interface
     function c_strlen(text) bind(C, name="strlen") result(length)
       import :: c_ptr, c_size_t
       type(c_ptr), value :: text
       integer(c_size_t) :: length
     end function c_strlen

     function c_psm_version() bind(C, name="psm_version") result(text)
       import :: c_ptr
       type(c_ptr) :: text
     end function c_psm_version

     function c_psm_abi_version() bind(C, name="psm_abi_version") result(version)
       import :: c_int32_t
       integer(c_int32_t) :: version
     end function c_psm_abi_version

     function c_psm_status_message(status) bind(C, name="psm_status_message") result(text)
       import :: c_ptr, c_int32_t
       integer(c_int32_t), value :: status
       type(c_ptr) :: text
     end function c_psm_status_message

     function c_psm_last_error_message() bind(C, name="psm_last_error_message") result(text)
       import :: c_ptr
       type(c_ptr) :: text
     end function c_psm_last_error_message

     function c_psm_set_last_error_message(message) &
          bind(C, name="psm_set_last_error_message") result(status)
       import :: c_int, c_char
       character(kind=c_char), intent(in) :: message(*)
       integer(c_int) :: status
     end function c_psm_set_last_error_message

     function c_psm_geometry_new(geometry) bind(C, name="psm_geometry_new") result(status)
       import :: c_ptr, c_int
       type(c_ptr), intent(out) :: geometry
       integer(c_int) :: status
     end function c_psm_geometry_new

     subroutine c_psm_geometry_free(geometry) bind(C, name="psm_geometry_free")
       import :: c_ptr
       type(c_ptr), value :: geometry
     end subroutine c_psm_geometry_free

     function c_psm_geometry_add_point(geometry, x, y, spacing, index) &
          bind(C, name="psm_geometry_add_point") result(status)
       import :: c_ptr, c_int, c_int32_t, c_double
       type(c_ptr), value :: geometry
       real(c_double), value :: x, y, spacing
       integer(c_int32_t), intent(out) :: index
       integer(c_int) :: status
     end function c_psm_geometry_add_point

     function c_psm_geometry_add_points(geometry, xy, spacing, count, first) &
          bind(C, name="psm_geometry_add_points") result(status)
       import :: c_ptr, c_int, c_int32_t, c_double, c_size_t
       type(c_ptr), value :: geometry
       real(c_double), intent(in) :: xy(*), spacing(*)
       integer(c_size_t), value :: count
       integer(c_int32_t), intent(out) :: first
       integer(c_int) :: status
     end function c_psm_geometry_add_points

     function c_psm_geometry_add_domain(geometry, id) &
          bind(C, name="psm_geometry_add_domain") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: geometry
       integer(c_int32_t), value :: id
       integer(c_int) :: status
     end function c_psm_geometry_add_domain

     function c_psm_geometry_add_ring(geometry, domain_id, points, count, curved) &
          bind(C, name="psm_geometry_add_ring") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: geometry
       integer(c_int32_t), value :: domain_id
       integer(c_int32_t), intent(in) :: points(*)
       integer(c_size_t), value :: count
       type(c_ptr), value :: curved
       integer(c_int) :: status
     end function c_psm_geometry_add_ring

     function c_psm_geometry_add_embedded_point(geometry, point) &
          bind(C, name="psm_geometry_add_embedded_point") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: geometry
       integer(c_int32_t), value :: point
       integer(c_int) :: status
     end function c_psm_geometry_add_embedded_point

     function c_psm_geometry_add_embedded_line(geometry, points, count) &
          bind(C, name="psm_geometry_add_embedded_line") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: geometry
       integer(c_int32_t), intent(in) :: points(*)
       integer(c_size_t), value :: count
       integer(c_int) :: status
     end function c_psm_geometry_add_embedded_line

     function c_psm_geometry_validate(geometry) bind(C, name="psm_geometry_validate") result(status)
       import :: c_ptr, c_int
       type(c_ptr), value :: geometry
       integer(c_int) :: status
     end function c_psm_geometry_validate

     function c_psm_geometry_read_json(path, geometry) &
          bind(C, name="psm_geometry_read_json") result(status)
       import :: c_ptr, c_int, c_char
       character(kind=c_char), intent(in) :: path(*)
       type(c_ptr), intent(out) :: geometry
       integer(c_int) :: status
     end function c_psm_geometry_read_json

     function c_psm_options_new(options) bind(C, name="psm_options_new") result(status)
       import :: c_ptr, c_int
       type(c_ptr), intent(out) :: options
       integer(c_int) :: status
     end function c_psm_options_new

     subroutine c_psm_options_free(options) bind(C, name="psm_options_free")
       import :: c_ptr
       type(c_ptr), value :: options
     end subroutine c_psm_options_free

     function c_psm_options_set_method(options, value) &
          bind(C, name="psm_options_set_method") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_method

     function c_psm_options_set_alpha(options, value) &
          bind(C, name="psm_options_set_alpha") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_alpha

     function c_psm_options_set_min_angle(options, value) &
          bind(C, name="psm_options_set_min_angle") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_min_angle

     function c_psm_options_get_min_angle(options, value) &
          bind(C, name="psm_options_get_min_angle") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_min_angle

     function c_psm_mesh_spacing_at(mesh, x, y, value) &
          bind(C, name="psm_mesh_spacing_at") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: mesh
       real(c_double), value :: x, y
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_mesh_spacing_at

     function c_psm_options_set_gradation(options, value) &
          bind(C, name="psm_options_set_gradation") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_gradation

     function c_psm_options_get_gradation(options, value) &
          bind(C, name="psm_options_get_gradation") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_gradation

     function c_psm_options_set_spline_degree(options, value) &
          bind(C, name="psm_options_set_spline_degree") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_spline_degree

     function c_psm_options_get_spline_degree(options, value) &
          bind(C, name="psm_options_get_spline_degree") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_spline_degree

     function c_psm_options_set_min_points_per_turn(options, value) &
          bind(C, name="psm_options_set_min_points_per_turn") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_min_points_per_turn

     function c_psm_options_get_min_points_per_turn(options, value) &
          bind(C, name="psm_options_get_min_points_per_turn") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_min_points_per_turn

     function c_psm_options_set_smoothing_iterations(options, value) &
          bind(C, name="psm_options_set_smoothing_iterations") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_smoothing_iterations

     function c_psm_options_set_relaxation(options, value) &
          bind(C, name="psm_options_set_relaxation") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_relaxation

     function c_psm_options_set_spacing_factor(options, value) &
          bind(C, name="psm_options_set_spacing_factor") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_spacing_factor

     function c_psm_options_set_max_nodes(options, value) &
          bind(C, name="psm_options_set_max_nodes") result(status)
       import :: c_ptr, c_int, c_int64_t
       type(c_ptr), value :: options
       integer(c_int64_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_max_nodes

     function c_psm_options_set_index_base(options, value) &
          bind(C, name="psm_options_set_index_base") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_index_base

     function c_psm_options_get_method(options, value) &
          bind(C, name="psm_options_get_method") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_method

     function c_psm_options_get_alpha(options, value) &
          bind(C, name="psm_options_get_alpha") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_alpha

     function c_psm_options_get_smoothing_iterations(options, value) &
          bind(C, name="psm_options_get_smoothing_iterations") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_smoothing_iterations

     function c_psm_options_get_relaxation(options, value) &
          bind(C, name="psm_options_get_relaxation") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_relaxation

     function c_psm_options_get_spacing_factor(options, value) &
          bind(C, name="psm_options_get_spacing_factor") result(status)
       import :: c_ptr, c_int, c_double
       type(c_ptr), value :: options
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_spacing_factor

     function c_psm_options_get_max_nodes(options, value) &
          bind(C, name="psm_options_get_max_nodes") result(status)
       import :: c_ptr, c_int, c_int64_t
       type(c_ptr), value :: options
       integer(c_int64_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_max_nodes

     function c_psm_options_get_index_base(options, value) &
          bind(C, name="psm_options_get_index_base") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_index_base

     function c_psm_generate(geometry, options, mesh) bind(C, name="psm_generate") result(status)
       import :: c_ptr, c_int
       type(c_ptr), value :: geometry, options
       type(c_ptr), intent(out) :: mesh
       integer(c_int) :: status
     end function c_psm_generate

     subroutine c_psm_mesh_free(mesh) bind(C, name="psm_mesh_free")
       import :: c_ptr
       type(c_ptr), value :: mesh
     end subroutine c_psm_mesh_free

     function c_psm_mesh_node_count(mesh, count) bind(C, name="psm_mesh_node_count") result(status)
       import :: c_ptr, c_int, c_size_t
       type(c_ptr), value :: mesh
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_mesh_node_count

     function c_psm_mesh_triangle_count(mesh, count) &
          bind(C, name="psm_mesh_triangle_count") result(status)
       import :: c_ptr, c_int, c_size_t
       type(c_ptr), value :: mesh
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_mesh_triangle_count

     function c_psm_mesh_boundary_edge_count(mesh, count) &
          bind(C, name="psm_mesh_boundary_edge_count") result(status)
       import :: c_ptr, c_int, c_size_t
       type(c_ptr), value :: mesh
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_mesh_boundary_edge_count

     function c_psm_mesh_node_xy(mesh, values, capacity) bind(C, name="psm_mesh_node_xy") result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: mesh
       real(c_double), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_node_xy

     function c_psm_mesh_node_spacing(mesh, values, capacity) &
          bind(C, name="psm_mesh_node_spacing") result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: mesh
       real(c_double), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_node_spacing

     function c_psm_mesh_triangles(mesh, values, capacity) &
          bind(C, name="psm_mesh_triangles") result(status)
       import :: c_ptr, c_int, c_size_t, c_int32_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_triangles

     function c_psm_mesh_triangle_domains(mesh, values, capacity) &
          bind(C, name="psm_mesh_triangle_domains") result(status)
       import :: c_ptr, c_int, c_size_t, c_int32_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_triangle_domains

     function c_psm_mesh_neighbors(mesh, values, capacity) &
          bind(C, name="psm_mesh_neighbors") result(status)
       import :: c_ptr, c_int, c_size_t, c_int32_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_neighbors

     function c_psm_mesh_boundary_edges(mesh, values, capacity) &
          bind(C, name="psm_mesh_boundary_edges") result(status)
       import :: c_ptr, c_int, c_size_t, c_int32_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_boundary_edges

     function c_psm_mesh_index_base(mesh, base) bind(C, name="psm_mesh_index_base") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), intent(out) :: base
       integer(c_int) :: status
     end function c_psm_mesh_index_base

     function c_psm_mesh_report(mesh, report) bind(C, name="psm_mesh_report") result(status)
       import :: c_ptr, c_int, psm_report_t
       type(c_ptr), value :: mesh
       type(psm_report_t), intent(out) :: report
       integer(c_int) :: status
     end function c_psm_mesh_report

     function c_psm_mesh_quality_summary(mesh, domain, summary) &
          bind(C, name="psm_mesh_quality_summary") result(status)
       import :: c_ptr, c_int, c_int32_t, psm_quality_summary_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), value :: domain
       type(psm_quality_summary_t), intent(inout) :: summary
       integer(c_int) :: status
     end function c_psm_mesh_quality_summary

     function c_psm_mesh_triangle_min_angles(mesh, values, capacity) &
          bind(C, name="psm_mesh_triangle_min_angles") result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: mesh
       real(c_double), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_triangle_min_angles

     function c_psm_mesh_triangle_max_angles(mesh, values, capacity) &
          bind(C, name="psm_mesh_triangle_max_angles") result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: mesh
       real(c_double), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_triangle_max_angles

     function c_psm_mesh_triangle_radius_ratios(mesh, values, capacity) &
          bind(C, name="psm_mesh_triangle_radius_ratios") result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: mesh
       real(c_double), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_triangle_radius_ratios

     function c_psm_mesh_triangle_jacobians(mesh, values, capacity) &
          bind(C, name="psm_mesh_triangle_jacobians") result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: mesh
       real(c_double), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_triangle_jacobians
     function c_psm_options_set_threads(options, value) &
          bind(C, name="psm_options_set_threads") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_threads

     function c_psm_options_get_threads(options, value) &
          bind(C, name="psm_options_get_threads") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_threads

     function c_psm_options_set_domains(options, ids, count) &
          bind(C, name="psm_options_set_domains") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(in) :: ids(*)
       integer(c_size_t), value :: count
       integer(c_int) :: status
     end function c_psm_options_set_domains

     function c_psm_options_domain_count(options, count) &
          bind(C, name="psm_options_domain_count") result(status)
       import :: c_ptr, c_int, c_size_t
       type(c_ptr), value :: options
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_options_domain_count

     function c_psm_options_get_domains(options, ids, capacity) &
          bind(C, name="psm_options_get_domains") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(inout) :: ids(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_options_get_domains

     function c_psm_mesh_domain_node_count(mesh, domain, count) &
          bind(C, name="psm_mesh_domain_node_count") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), value :: domain
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_mesh_domain_node_count

     function c_psm_mesh_domain_triangle_count(mesh, domain, count) &
          bind(C, name="psm_mesh_domain_triangle_count") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), value :: domain
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_mesh_domain_triangle_count

     function c_psm_mesh_domain_node_xy(mesh, domain, values, capacity) &
          bind(C, name="psm_mesh_domain_node_xy") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t, c_double
       type(c_ptr), value :: mesh
       integer(c_int32_t), value :: domain
       real(c_double), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_domain_node_xy

     function c_psm_mesh_domain_triangles(mesh, domain, values, capacity) &
          bind(C, name="psm_mesh_domain_triangles") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), value :: domain
       integer(c_int32_t), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_domain_triangles

     function c_psm_mesh_domain_node_map(mesh, domain, values, capacity) &
          bind(C, name="psm_mesh_domain_node_map") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), value :: domain
       integer(c_int32_t), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_domain_node_map

     function c_psm_mesh_domain_builds(mesh, builds) &
          bind(C, name="psm_mesh_domain_builds") result(status)
       import :: c_ptr, c_int, c_size_t
       type(c_ptr), value :: mesh
       integer(c_size_t), intent(out) :: builds
       integer(c_int) :: status
     end function c_psm_mesh_domain_builds

     function c_psm_geometry_domain_count(geometry, count) &
          bind(C, name="psm_geometry_domain_count") result(status)
       import :: c_ptr, c_int, c_size_t
       type(c_ptr), value :: geometry
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_geometry_domain_count

     function c_psm_geometry_domain_ids(geometry, ids, capacity) &
          bind(C, name="psm_geometry_domain_ids") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t
       type(c_ptr), value :: geometry
       integer(c_int32_t), intent(inout) :: ids(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_geometry_domain_ids

     function c_psm_options_set_domain_meshes_eager(options, eager) &
          bind(C, name="psm_options_set_domain_meshes_eager") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: eager
       integer(c_int) :: status
     end function c_psm_options_set_domain_meshes_eager

     function c_psm_options_get_domain_meshes_eager(options, eager) &
          bind(C, name="psm_options_get_domain_meshes_eager") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: eager
       integer(c_int) :: status
     end function c_psm_options_get_domain_meshes_eager
  end interface

  ! The caller's spacing fields (psmesh.h: psm_geometry_set_background_mesh,
  ! psm_geometry_set_spacing_function, psm_geometry_set_spacing_raster).
  interface
     function c_psm_geometry_set_background_mesh(geometry, xy, spacing, node_count, &
          triangles, triangle_count) &
          bind(C, name="psm_geometry_set_background_mesh") result(status)
       import :: c_ptr, c_int, c_int32_t, c_size_t, c_double
       type(c_ptr), value :: geometry
       real(c_double), intent(in) :: xy(*), spacing(*)
       integer(c_size_t), value :: node_count
       integer(c_int32_t), intent(in) :: triangles(*)
       integer(c_size_t), value :: triangle_count
       integer(c_int) :: status
     end function c_psm_geometry_set_background_mesh

     function c_psm_geometry_set_spacing_function(geometry, function, user) &
          bind(C, name="psm_geometry_set_spacing_function") result(status)
       import :: c_ptr, c_int, c_funptr
       type(c_ptr), value :: geometry
       type(c_funptr), value :: function
       type(c_ptr), value :: user
       integer(c_int) :: status
     end function c_psm_geometry_set_spacing_function

     function c_psm_geometry_set_spacing_raster(geometry, x0, y0, cell_size, nx, ny, values) &
          bind(C, name="psm_geometry_set_spacing_raster") result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: geometry
       real(c_double), value :: x0, y0, cell_size
       integer(c_size_t), value :: nx, ny
       real(c_double), intent(in) :: values(*)
       integer(c_int) :: status
     end function c_psm_geometry_set_spacing_raster
  end interface

  ! The finite-element outputs (psmesh.h: psm_options_set_renumber,
  ! psm_mesh_node_adjacency_count, psm_mesh_node_adjacency_csr).
  interface
     function c_psm_options_set_renumber(options, value) &
          bind(C, name="psm_options_set_renumber") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_renumber

     function c_psm_options_get_renumber(options, value) &
          bind(C, name="psm_options_get_renumber") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_renumber

     function c_psm_mesh_node_adjacency_count(mesh, count) &
          bind(C, name="psm_mesh_node_adjacency_count") result(status)
       import :: c_ptr, c_int, c_size_t
       type(c_ptr), value :: mesh
       integer(c_size_t), intent(out) :: count
       integer(c_int) :: status
     end function c_psm_mesh_node_adjacency_count

     function c_psm_mesh_node_adjacency_csr(mesh, row_start, row_capacity, columns, column_capacity) &
          bind(C, name="psm_mesh_node_adjacency_csr") result(status)
       import :: c_ptr, c_int, c_size_t, c_int32_t, c_int64_t
       type(c_ptr), value :: mesh
       integer(c_int64_t), intent(inout) :: row_start(*)
       integer(c_size_t), value :: row_capacity
       integer(c_int32_t), intent(inout) :: columns(*)
       integer(c_size_t), value :: column_capacity
       integer(c_int) :: status
     end function c_psm_mesh_node_adjacency_csr

     function c_psm_options_set_element_order(options, value) &
          bind(C, name="psm_options_set_element_order") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), value :: value
       integer(c_int) :: status
     end function c_psm_options_set_element_order

     function c_psm_options_get_element_order(options, value) &
          bind(C, name="psm_options_get_element_order") result(status)
       import :: c_ptr, c_int, c_int32_t
       type(c_ptr), value :: options
       integer(c_int32_t), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_options_get_element_order

     function c_psm_mesh_triangles6(mesh, values, capacity) &
          bind(C, name="psm_mesh_triangles6") result(status)
       import :: c_ptr, c_int, c_size_t, c_int32_t
       type(c_ptr), value :: mesh
       integer(c_int32_t), intent(inout) :: values(*)
       integer(c_size_t), value :: capacity
       integer(c_int) :: status
     end function c_psm_mesh_triangles6

     function c_psm_mesh_min_scaled_jacobian(mesh, domain, value) &
          bind(C, name="psm_mesh_min_scaled_jacobian") result(status)
       import :: c_ptr, c_int, c_int32_t, c_double
       type(c_ptr), value :: mesh
       integer(c_int32_t), value :: domain
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_psm_mesh_min_scaled_jacobian
  end interface

contains

  ! ---------------------------------------------------------------- strings

  !> Copies a NUL-terminated C string owned by the library into a Fortran string.
  function from_c_string(text) result(copy)
    type(c_ptr), intent(in) :: text
    character(len=:), allocatable :: copy
    character(kind=c_char), pointer :: chars(:)
    integer :: length, i
    if (.not. c_associated(text)) then
       copy = ''
       return
    end if
    length = int(c_strlen(text))
    call c_f_pointer(text, chars, [length])
    allocate (character(len=length) :: copy)
    do i = 1, length
       copy(i:i) = chars(i)
    end do
  end function from_c_string

  !> The details of the last failure on this thread: the function, the rule
  !> broken and its place (domain, ring, point, edge). Empty before any failure.
  function psm_last_error() result(message)
    character(len=:), allocatable :: message
    message = from_c_string(c_psm_last_error_message())
  end function psm_last_error

  !> Reports an error found by a wrapper itself: ierr = status, and message
  !> (starting with the wrapper's name) becomes the thread's last error, as
  !> for a failure inside the library.
  subroutine wrapper_failure(status, message, ierr)
    integer, intent(in) :: status
    character(len=*), intent(in) :: message
    integer, intent(out) :: ierr
    integer(c_int) :: stored
    stored = c_psm_set_last_error_message(message // c_null_char)
    ! That call fails only for a NULL text, which a Fortran string never is.
    ierr = status
  end subroutine wrapper_failure

  !> Decimal text of an integer, for wrapper messages.
  function decimal(value) result(text)
    integer, intent(in) :: value
    character(len=:), allocatable :: text
    character(len=24) :: buffer
    write (buffer, '(i0)') value
    text = trim(buffer)
  end function decimal

  !> A short description of a status code (ierr).
  function psm_status_text(status) result(message)
    integer, intent(in) :: status
    character(len=:), allocatable :: message
    message = from_c_string(c_psm_status_message(int(status, c_int32_t)))
  end function psm_status_text

  !> The library version, e.g. "0.1.0".
  function psm_library_version() result(version)
    character(len=:), allocatable :: version
    version = from_c_string(c_psm_version())
  end function psm_library_version

  !> The ABI version of the library.
  function psm_library_abi_version() result(version)
    integer :: version
    version = int(c_psm_abi_version())
  end function psm_library_abi_version

  ! ---------------------------------------------------------------- geometry

  !> Creates an empty geometry; release it with psm_geometry_destroy.
  subroutine psm_geometry_create(geometry, ierr)
    type(psm_geometry_t), intent(out) :: geometry
    integer, intent(out) :: ierr
    type(c_ptr) :: handle
    handle = c_null_ptr
    ierr = int(c_psm_geometry_new(handle))
    if (ierr == PSM_OK) geometry%ptr = handle
  end subroutine psm_geometry_create

  !> Releases a geometry (nothing happens for one never created). Meshes made
  !> from it stay valid.
  subroutine psm_geometry_destroy(geometry)
    type(psm_geometry_t), intent(inout) :: geometry
    call c_psm_geometry_free(geometry%ptr)
    geometry%ptr = c_null_ptr
  end subroutine psm_geometry_destroy

  !> Reads a geometry file in the psmesh-geometry JSON format (version 1).
  !> Point indices in the file are 0-based, as the format says.
  subroutine psm_read_json(path, geometry, ierr)
    character(len=*), intent(in) :: path
    type(psm_geometry_t), intent(out) :: geometry
    integer, intent(out) :: ierr
    type(c_ptr) :: handle
    handle = c_null_ptr
    ierr = int(c_psm_geometry_read_json(trim(path) // c_null_char, handle))
    if (ierr == PSM_OK) geometry%ptr = handle
  end subroutine psm_read_json

  !> Checks every rule of the geometry format without meshing.
  subroutine psm_validate(geometry, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    integer, intent(out) :: ierr
    ierr = int(c_psm_geometry_validate(geometry%ptr))
  end subroutine psm_validate

  !> Appends a data point at (x, y) with the wanted point spacing (> 0, unit
  !> of x and y); index is its 1-based index. A coordinate that is not finite
  !> or a spacing that is not positive and finite gives PSM_INVALID_GEOMETRY
  !> at once, and nothing is added.
  subroutine psm_add_point(geometry, x, y, spacing, index, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    real(c_double), intent(in) :: x, y, spacing
    integer, intent(out) :: index
    integer, intent(out) :: ierr
    integer(c_int32_t) :: zero_based
    zero_based = -1
    index = 0
    ierr = int(c_psm_geometry_add_point(geometry%ptr, x, y, spacing, zero_based))
    if (ierr == PSM_OK) index = int(zero_based) + 1
  end subroutine psm_add_point

  !> Appends the points xy(:, k) with spacing(k); first is the 1-based index
  !> of xy(:, 1), the others follow in order. Arrays of mismatched sizes give
  !> PSM_INVALID_ARGUMENT, a non-finite coordinate or a bad spacing
  !> PSM_INVALID_GEOMETRY; either way no point is added.
  subroutine psm_add_points(geometry, xy, spacing, first, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    real(c_double), intent(in) :: xy(:, :)
    real(c_double), intent(in) :: spacing(:)
    integer, intent(out) :: first
    integer, intent(out) :: ierr
    integer(c_int32_t) :: zero_based
    first = 0
    if (size(xy, 1) /= 2 .or. size(xy, 2) /= size(spacing)) then
       call wrapper_failure(PSM_INVALID_ARGUMENT, 'psm_add_points: xy is ' // &
            decimal(size(xy, 1)) // ' x ' // decimal(size(xy, 2)) // ' for ' // &
            decimal(size(spacing)) // ' spacings (need xy(2, n) and spacing(n))', ierr)
       return
    end if
    zero_based = -1
    ierr = int(c_psm_geometry_add_points(geometry%ptr, xy, spacing, &
         int(size(spacing), c_size_t), zero_based))
    if (ierr == PSM_OK) first = int(zero_based) + 1
  end subroutine psm_add_points

  !> Adds an empty sub-domain with this id (> 0, unique).
  subroutine psm_add_domain(geometry, id, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    integer, intent(in) :: id
    integer, intent(out) :: ierr
    ierr = int(c_psm_geometry_add_domain(geometry%ptr, int(id, c_int32_t)))
  end subroutine psm_add_domain

  !> Adds a closed ring of straight edges to domain domain_id; points holds
  !> 1-based point indices (the first ring of a domain is its outer boundary).
  !> Refused at once, with nothing added: an unknown domain or an index out
  !> of range (PSM_INVALID_INDEX), fewer than 3 points or a point listed
  !> twice (PSM_INVALID_GEOMETRY).
  subroutine psm_add_ring(geometry, domain_id, points, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    integer, intent(in) :: domain_id
    integer, intent(in) :: points(:)
    integer, intent(out) :: ierr
    integer(c_int32_t) :: zero_based(size(points))
    zero_based = int(points - 1, c_int32_t)
    ierr = int(c_psm_geometry_add_ring(geometry%ptr, int(domain_id, c_int32_t), zero_based, &
         int(size(points), c_size_t), c_null_ptr))
  end subroutine psm_add_ring

  !> As psm_add_ring, with curved(k) telling whether edge k (from points(k)
  !> to points(k+1), the last back to the first) is curved.
  subroutine psm_add_curved_ring(geometry, domain_id, points, curved, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    integer, intent(in) :: domain_id
    integer, intent(in) :: points(:)
    logical, intent(in) :: curved(:)
    integer, intent(out) :: ierr
    integer(c_int32_t) :: zero_based(size(points))
    integer(c_int32_t), allocatable, target :: flags(:)
    if (size(curved) /= size(points)) then
       call wrapper_failure(PSM_INVALID_ARGUMENT, 'psm_add_curved_ring: domain ' // &
            decimal(domain_id) // ': ' // decimal(size(curved)) // ' curved flags for ' // &
            decimal(size(points)) // ' points (need one flag per edge)', ierr)
       return
    end if
    zero_based = int(points - 1, c_int32_t)
    allocate (flags(size(curved)))
    flags = merge(1_c_int32_t, 0_c_int32_t, curved)
    ierr = int(c_psm_geometry_add_ring(geometry%ptr, int(domain_id, c_int32_t), zero_based, &
         int(size(points), c_size_t), c_loc(flags)))
  end subroutine psm_add_curved_ring

  !> Makes the point with 1-based index point a mesh node (e.g. a well).
  subroutine psm_add_embedded_point(geometry, point, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    integer, intent(in) :: point
    integer, intent(out) :: ierr
    ierr = int(c_psm_geometry_add_embedded_point(geometry%ptr, int(point - 1, c_int32_t)))
  end subroutine psm_add_embedded_point

  !> Makes the open chain through the 1-based point indices points(:) a
  !> chain of mesh edges (e.g. a river or a fault). Refused at once, with
  !> nothing added: an index out of range (PSM_INVALID_INDEX), fewer than 2
  !> points or a point listed twice (PSM_INVALID_GEOMETRY).
  subroutine psm_add_embedded_line(geometry, points, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    integer, intent(in) :: points(:)
    integer, intent(out) :: ierr
    integer(c_int32_t) :: zero_based(size(points))
    zero_based = int(points - 1, c_int32_t)
    ierr = int(c_psm_geometry_add_embedded_line(geometry%ptr, zero_based, &
         int(size(points), c_size_t)))
  end subroutine psm_add_embedded_line

  ! ---------------------------------------------------------------- options

  !> Creates options with the library defaults (alpha 1.3, 4 smoothing
  !> iterations, relaxation 0.8, spacing factor 1.0, 50,000,000 max nodes)
  !> and index base 1; release them with psm_options_destroy.
  subroutine psm_options_create(options, ierr)
    type(psm_options_t), intent(out) :: options
    integer, intent(out) :: ierr
    type(c_ptr) :: handle
    handle = c_null_ptr
    ierr = int(c_psm_options_new(handle))
    if (ierr /= PSM_OK) return
    ierr = int(c_psm_options_set_index_base(handle, 1_c_int32_t))
    if (ierr /= PSM_OK) then
       call c_psm_options_free(handle)
       return
    end if
    options%ptr = handle
  end subroutine psm_options_create

  !> Releases options (nothing happens for options never created).
  subroutine psm_options_destroy(options)
    type(psm_options_t), intent(inout) :: options
    call c_psm_options_free(options%ptr)
    options%ptr = c_null_ptr
  end subroutine psm_options_destroy

  !> Interior-point method: PSM_METHOD_QUALITY (the default), PSM_METHOD_DIRECT or PSM_METHOD_PRETEST.
  subroutine psm_set_method(options, method, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: method
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_method(options%ptr, int(method, c_int32_t)))
  end subroutine psm_set_method

  !> Adjust parameter alpha of eq. (10), in [0.5, 2.0]; default 1.3.
  subroutine psm_set_alpha(options, alpha, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(in) :: alpha
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_alpha(options%ptr, alpha))
  end subroutine psm_set_alpha

  !> Spacing gradation g: the spacing grows by at most g per unit of
  !> distance between neighbouring nodes; 0 turns it off, otherwise g is
  !> in (0, 10]; the default is 0.2. Out of range: PSM_INVALID_ARGUMENT.
  subroutine psm_set_gradation(options, gradation, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(in) :: gradation
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_gradation(options%ptr, gradation))
  end subroutine psm_set_gradation

  !> The spacing gradation g (0: off).
  subroutine psm_get_gradation(options, gradation, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(out) :: gradation
    integer, intent(out) :: ierr
    real(c_double) :: value
    gradation = 0.0_c_double
    ierr = int(c_psm_options_get_gradation(options%ptr, value))
    if (ierr == PSM_OK) gradation = value
  end subroutine psm_get_gradation

  !> Smallest angle, degrees, the quality method guarantees (its last
  !> refinement); 0 turns it off, otherwise in [20, 34]; the default is 30.
  !> Out of range: PSM_INVALID_ARGUMENT.
  subroutine psm_set_min_angle(options, degrees, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(in) :: degrees
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_min_angle(options%ptr, degrees))
  end subroutine psm_set_min_angle

  !> The guaranteed smallest angle, degrees (0: off).
  subroutine psm_get_min_angle(options, degrees, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(out) :: degrees
    integer, intent(out) :: ierr
    real(c_double) :: value
    degrees = 0.0_c_double
    ierr = int(c_psm_options_get_min_angle(options%ptr, value))
    if (ierr == PSM_OK) degrees = value
  end subroutine psm_get_min_angle

  !> The spacing field the mesh was made for at (x, y), in the user's
  !> units (the nodes' spacings are its values at the nodes).
  subroutine psm_mesh_spacing_at(mesh, x, y, spacing, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    real(c_double), intent(in) :: x, y
    real(c_double), intent(out) :: spacing
    integer, intent(out) :: ierr
    real(c_double) :: value
    spacing = 0.0_c_double
    ierr = int(c_psm_mesh_spacing_at(mesh%ptr, x, y, value))
    if (ierr == PSM_OK) spacing = value
  end subroutine psm_mesh_spacing_at

  !> Degree of the interpolating B-splines of curved segments, in [1, 7];
  !> default 3 (cubic). Out of range: PSM_INVALID_ARGUMENT.
  subroutine psm_set_spline_degree(options, degree, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: degree
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_spline_degree(options%ptr, int(degree, c_int32_t)))
  end subroutine psm_set_spline_degree

  !> The B-spline degree of curved segments.
  subroutine psm_get_spline_degree(options, degree, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(out) :: degree
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    degree = -1
    ierr = int(c_psm_options_get_spline_degree(options%ptr, value))
    if (ierr == PSM_OK) degree = int(value)
  end subroutine psm_get_spline_degree

  !> Curvature refinement N: the spacing on a curve is capped at 2 pi R / N
  !> (R the radius of curvature); 0 turns it off (the default), otherwise
  !> N is in [1, 10000]. Out of range: PSM_INVALID_ARGUMENT.
  subroutine psm_set_min_points_per_turn(options, points_per_turn, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(in) :: points_per_turn
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_min_points_per_turn(options%ptr, points_per_turn))
  end subroutine psm_set_min_points_per_turn

  !> The curvature refinement N (0: off).
  subroutine psm_get_min_points_per_turn(options, points_per_turn, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(out) :: points_per_turn
    integer, intent(out) :: ierr
    real(c_double) :: value
    points_per_turn = 0.0_c_double
    ierr = int(c_psm_options_get_min_points_per_turn(options%ptr, value))
    if (ierr == PSM_OK) points_per_turn = value
  end subroutine psm_get_min_points_per_turn

  !> Laplacian smoothing sweeps (eq. (14)), in [0, 1000]; 0 turns smoothing
  !> off; default 4. Out of range: PSM_INVALID_ARGUMENT.
  subroutine psm_set_smoothing_iterations(options, iterations, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: iterations
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_smoothing_iterations(options%ptr, int(iterations, c_int32_t)))
  end subroutine psm_set_smoothing_iterations

  !> Smoothing relaxation factor beta of eq. (14), in (0, 1]; default 0.8.
  subroutine psm_set_relaxation(options, relaxation, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(in) :: relaxation
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_relaxation(options%ptr, relaxation))
  end subroutine psm_set_relaxation

  !> Factor on every input spacing, finite and > 0; default 1.0.
  subroutine psm_set_spacing_factor(options, factor, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(in) :: factor
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_spacing_factor(options%ptr, factor))
  end subroutine psm_set_spacing_factor

  !> Node budget (upper bound on mesh nodes), in [3, 1073741823]; default
  !> 50,000,000; out of range: PSM_INVALID_ARGUMENT. A budget too small for
  !> the boundary alone (input, boundary and pseudo-points) makes psm_generate
  !> FAIL with PSM_LIMIT_REACHED; one that runs out while interior points are
  !> inserted stops that stage, and the mesh's report has budget_exhausted = 1.
  !> Generic name psm_set_max_nodes; this one takes a default integer.
  subroutine psm_set_max_nodes_int32(options, max_nodes, ierr)
    type(psm_options_t), intent(in) :: options
    integer(c_int32_t), intent(in) :: max_nodes
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_max_nodes(options%ptr, int(max_nodes, c_int64_t)))
  end subroutine psm_set_max_nodes_int32

  !> As psm_set_max_nodes_int32, for an integer(c_int64_t) budget.
  subroutine psm_set_max_nodes_int64(options, max_nodes, ierr)
    type(psm_options_t), intent(in) :: options
    integer(c_int64_t), intent(in) :: max_nodes
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_max_nodes(options%ptr, max_nodes))
  end subroutine psm_set_max_nodes_int64

  !> Index base (0 or 1) of the mesh outputs; psm_options_create sets 1.
  subroutine psm_set_index_base(options, base, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: base
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_index_base(options%ptr, int(base, c_int32_t)))
  end subroutine psm_set_index_base

  !> The interior-point method (PSM_METHOD_DIRECT, PSM_METHOD_PRETEST or PSM_METHOD_QUALITY).
  subroutine psm_get_method(options, method, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(out) :: method
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    method = -1
    ierr = int(c_psm_options_get_method(options%ptr, value))
    if (ierr == PSM_OK) method = int(value)
  end subroutine psm_get_method

  !> Alpha, the adjust parameter of eq. (10).
  subroutine psm_get_alpha(options, alpha, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(out) :: alpha
    integer, intent(out) :: ierr
    real(c_double) :: value
    alpha = 0.0_c_double
    ierr = int(c_psm_options_get_alpha(options%ptr, value))
    if (ierr == PSM_OK) alpha = value
  end subroutine psm_get_alpha

  !> The number of smoothing sweeps, in [0, 1000].
  subroutine psm_get_smoothing_iterations(options, iterations, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(out) :: iterations
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    iterations = -1
    ierr = int(c_psm_options_get_smoothing_iterations(options%ptr, value))
    if (ierr == PSM_OK) iterations = int(value)
  end subroutine psm_get_smoothing_iterations

  !> The smoothing relaxation factor beta of eq. (14).
  subroutine psm_get_relaxation(options, relaxation, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(out) :: relaxation
    integer, intent(out) :: ierr
    real(c_double) :: value
    relaxation = 0.0_c_double
    ierr = int(c_psm_options_get_relaxation(options%ptr, value))
    if (ierr == PSM_OK) relaxation = value
  end subroutine psm_get_relaxation

  !> The factor on every input spacing.
  subroutine psm_get_spacing_factor(options, factor, ierr)
    type(psm_options_t), intent(in) :: options
    real(c_double), intent(out) :: factor
    integer, intent(out) :: ierr
    real(c_double) :: value
    factor = 0.0_c_double
    ierr = int(c_psm_options_get_spacing_factor(options%ptr, value))
    if (ierr == PSM_OK) factor = value
  end subroutine psm_get_spacing_factor

  !> The node budget, into a default integer (generic name psm_get_max_nodes).
  subroutine psm_get_max_nodes_int32(options, max_nodes, ierr)
    type(psm_options_t), intent(in) :: options
    integer(c_int32_t), intent(out) :: max_nodes
    integer, intent(out) :: ierr
    integer(c_int64_t) :: value
    max_nodes = 0
    ierr = int(c_psm_options_get_max_nodes(options%ptr, value))
    ! The library keeps the budget in [3, 1073741823], inside c_int32_t.
    if (ierr == PSM_OK) max_nodes = int(value, c_int32_t)
  end subroutine psm_get_max_nodes_int32

  !> The node budget, into an integer(c_int64_t).
  subroutine psm_get_max_nodes_int64(options, max_nodes, ierr)
    type(psm_options_t), intent(in) :: options
    integer(c_int64_t), intent(out) :: max_nodes
    integer, intent(out) :: ierr
    integer(c_int64_t) :: value
    max_nodes = 0
    ierr = int(c_psm_options_get_max_nodes(options%ptr, value))
    if (ierr == PSM_OK) max_nodes = value
  end subroutine psm_get_max_nodes_int64

  !> The index base (0 or 1) of meshes made with these options.
  subroutine psm_get_index_base(options, base, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(out) :: base
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    base = -1
    ierr = int(c_psm_options_get_index_base(options%ptr, value))
    if (ierr == PSM_OK) base = int(value)
  end subroutine psm_get_index_base

  ! ---------------------------------------------------------------- mesh

  !> Meshes the geometry with the options; release the mesh with psm_mesh_destroy.
  !> A node budget (psm_set_max_nodes) too small for the boundary alone gives
  !> ierr = PSM_LIMIT_REACHED and no mesh; one that runs out during interior
  !> points gives a valid, coarser mesh whose report has budget_exhausted = 1.
  subroutine psm_generate(geometry, options, mesh, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    type(psm_options_t), intent(in) :: options
    type(psm_mesh_t), intent(out) :: mesh
    integer, intent(out) :: ierr
    type(c_ptr) :: handle
    handle = c_null_ptr
    ierr = int(c_psm_generate(geometry%ptr, options%ptr, handle))
    if (ierr == PSM_OK) mesh%ptr = handle
  end subroutine psm_generate

  !> Releases a mesh (nothing happens for one never generated).
  subroutine psm_mesh_destroy(mesh)
    type(psm_mesh_t), intent(inout) :: mesh
    call c_psm_mesh_free(mesh%ptr)
    mesh%ptr = c_null_ptr
  end subroutine psm_mesh_destroy

  !> Node coordinates: xy(1:2, k) is node k (in the input's unit and frame).
  subroutine psm_mesh_nodes(mesh, xy, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    real(c_double), allocatable, intent(out) :: xy(:, :)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_node_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (xy(2, count))
    ierr = int(c_psm_mesh_node_xy(mesh%ptr, xy, 2 * count))
    if (ierr /= PSM_OK) deallocate (xy)
  end subroutine psm_mesh_nodes

  !> Point spacing at each node (> 0, unit of x and y).
  subroutine psm_mesh_spacing(mesh, spacing, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    real(c_double), allocatable, intent(out) :: spacing(:)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_node_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (spacing(count))
    ierr = int(c_psm_mesh_node_spacing(mesh%ptr, spacing, count))
    if (ierr /= PSM_OK) deallocate (spacing)
  end subroutine psm_mesh_spacing

  !> Triangles: triangles(1:3, t) are the nodes of triangle t, counter-clockwise,
  !> in the options' index base (1 unless changed).
  subroutine psm_mesh_triangles(mesh, triangles, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer(c_int32_t), allocatable, intent(out) :: triangles(:, :)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_triangle_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (triangles(3, count))
    ierr = int(c_psm_mesh_triangles(mesh%ptr, triangles, 3 * count))
    if (ierr /= PSM_OK) deallocate (triangles)
  end subroutine psm_mesh_triangles

  !> Domain id of each triangle.
  subroutine psm_mesh_domains(mesh, domains, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer(c_int32_t), allocatable, intent(out) :: domains(:)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_triangle_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (domains(count))
    ierr = int(c_psm_mesh_triangle_domains(mesh%ptr, domains, count))
    if (ierr /= PSM_OK) deallocate (domains)
  end subroutine psm_mesh_domains

  !> Neighbours: neighbors(i, t) is the triangle across the edge opposite
  !> corner i of triangle t, or PSM_NO_NEIGHBOR (-1) on the mesh boundary.
  subroutine psm_mesh_neighbors(mesh, neighbors, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer(c_int32_t), allocatable, intent(out) :: neighbors(:, :)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_triangle_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (neighbors(3, count))
    ierr = int(c_psm_mesh_neighbors(mesh%ptr, neighbors, 3 * count))
    if (ierr /= PSM_OK) deallocate (neighbors)
  end subroutine psm_mesh_neighbors

  !> Boundary edges: edges(1:2, e) its nodes (domain on the left), edges(3, e)
  !> the domain id, edges(4, e) the ring and edges(5, e) the edge of that ring
  !> it comes from (ring and edge positions in the options' index base).
  subroutine psm_mesh_boundary_edges(mesh, edges, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer(c_int32_t), allocatable, intent(out) :: edges(:, :)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_boundary_edge_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (edges(5, count))
    ierr = int(c_psm_mesh_boundary_edges(mesh%ptr, edges, 5 * count))
    if (ierr /= PSM_OK) deallocate (edges)
  end subroutine psm_mesh_boundary_edges

  !> The index base (0 or 1) of the mesh's index outputs: the options' base
  !> at psm_generate (1 unless changed with psm_set_index_base).
  subroutine psm_mesh_index_base(mesh, base, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer, intent(out) :: base
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    base = -1
    ierr = int(c_psm_mesh_index_base(mesh%ptr, value))
    if (ierr == PSM_OK) base = int(value)
  end subroutine psm_mesh_index_base

  !> The meshing report: counts per stage and stage times in seconds.
  subroutine psm_mesh_report(mesh, report, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    type(psm_report_t), intent(out) :: report
    integer, intent(out) :: ierr
    ierr = int(c_psm_mesh_report(mesh%ptr, report))
  end subroutine psm_mesh_report

  !> The quality summary of domain `domain` (0: the whole mesh): angles,
  !> radius ratios, tau, edge lengths, percentiles and the 5-degree histogram
  !> of the smallest angles. A domain with no triangles in the mesh gives
  !> ierr = PSM_INVALID_INDEX (psm_last_error() names it) and leaves
  !> `summary` as it was.
  subroutine psm_mesh_quality_summary(mesh, domain, summary, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer, intent(in) :: domain
    type(psm_quality_summary_t), intent(inout) :: summary
    integer, intent(out) :: ierr
    ierr = int(c_psm_mesh_quality_summary(mesh%ptr, int(domain, c_int32_t), summary))
  end subroutine psm_mesh_quality_summary

  !> Quality of each triangle, in triangle order: smallest and largest angle
  !> (degrees), radius ratio 2 r_in / R_circ, and the Jacobian of eq. (7)-(8)
  !> (twice the signed area, > 0 for a counter-clockwise triangle). The
  !> wrapper allocates the arrays (the caller owns them); on failure none is
  !> allocated.
  subroutine psm_mesh_element_quality(mesh, min_angles, max_angles, radius_ratios, jacobians, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    real(c_double), allocatable, intent(out) :: min_angles(:), max_angles(:)
    real(c_double), allocatable, intent(out) :: radius_ratios(:), jacobians(:)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_triangle_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (min_angles(count), max_angles(count), radius_ratios(count), jacobians(count))
    ierr = int(c_psm_mesh_triangle_min_angles(mesh%ptr, min_angles, count))
    if (ierr == PSM_OK) ierr = int(c_psm_mesh_triangle_max_angles(mesh%ptr, max_angles, count))
    if (ierr == PSM_OK) ierr = int(c_psm_mesh_triangle_radius_ratios(mesh%ptr, radius_ratios, count))
    if (ierr == PSM_OK) ierr = int(c_psm_mesh_triangle_jacobians(mesh%ptr, jacobians, count))
    if (ierr /= PSM_OK) deallocate (min_angles, max_angles, radius_ratios, jacobians)
  end subroutine psm_mesh_element_quality

  ! ---------------------------------------------------------------- domains

  !> Worker threads for the per-domain stages, in [0, 1024]; 0 (the default)
  !> uses one per core. The mesh is bitwise the same for every count. Out of
  !> range: PSM_INVALID_ARGUMENT.
  subroutine psm_set_threads(options, threads, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: threads
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_threads(options%ptr, int(threads, c_int32_t)))
  end subroutine psm_set_threads

  !> The number of worker threads (0: one per core).
  subroutine psm_get_threads(options, threads, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(out) :: threads
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    threads = -1
    ierr = int(c_psm_options_get_threads(options%ptr, value))
    if (ierr == PSM_OK) threads = int(value)
  end subroutine psm_get_threads

  !> The domains to mesh, by id (the ids of psm_add_domain); an empty ids
  !> meshes every domain (the default). psm_generate checks the ids: one that
  !> names no domain, or one given twice, gives PSM_INVALID_ARGUMENT naming
  !> `domains`. A subset run has exactly the triangles of its domains, and
  !> the nodes along their rings, that the whole-model run has, so MPI ranks
  !> can each mesh their own domains without communicating.
  subroutine psm_set_domains(options, ids, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: ids(:)
    integer, intent(out) :: ierr
    integer(c_int32_t) :: copy(max(1, size(ids)))
    copy = 0
    copy(1:size(ids)) = int(ids, c_int32_t)
    ierr = int(c_psm_options_set_domains(options%ptr, copy, int(size(ids), c_size_t)))
  end subroutine psm_set_domains

  !> The domain ids set by psm_set_domains, in the order given (size 0: every domain).
  subroutine psm_get_domains(options, ids, ierr)
    type(psm_options_t), intent(in) :: options
    integer, allocatable, intent(out) :: ids(:)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    integer(c_int32_t), allocatable :: values(:)
    ierr = int(c_psm_options_domain_count(options%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (values(max(1_c_size_t, count)))
    ierr = int(c_psm_options_get_domains(options%ptr, values, count))
    if (ierr == PSM_OK) ids = int(values(1:count))
  end subroutine psm_get_domains

  !> The own mesh of one domain: xy(1:2, l) its local node l, triangles(1:3, t)
  !> its triangles in local node indices, node_map(l) the whole mesh's node of
  !> local node l (indices in the mesh's index base, 1 unless changed; local
  !> nodes in the whole mesh's order, triangles too). A domain with no
  !> triangles in the mesh gives ierr = PSM_INVALID_INDEX and no arrays.
  subroutine psm_mesh_domain(mesh, domain, xy, triangles, node_map, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer, intent(in) :: domain
    real(c_double), allocatable, intent(out) :: xy(:, :)
    integer(c_int32_t), allocatable, intent(out) :: triangles(:, :)
    integer(c_int32_t), allocatable, intent(out) :: node_map(:)
    integer, intent(out) :: ierr
    integer(c_size_t) :: nodes, count
    integer(c_int32_t) :: id
    id = int(domain, c_int32_t)
    ierr = int(c_psm_mesh_domain_node_count(mesh%ptr, id, nodes))
    if (ierr == PSM_OK) ierr = int(c_psm_mesh_domain_triangle_count(mesh%ptr, id, count))
    if (ierr /= PSM_OK) return
    allocate (xy(2, nodes), triangles(3, count), node_map(nodes))
    ierr = int(c_psm_mesh_domain_node_xy(mesh%ptr, id, xy, 2 * nodes))
    if (ierr == PSM_OK) ierr = int(c_psm_mesh_domain_triangles(mesh%ptr, id, triangles, 3 * count))
    if (ierr == PSM_OK) ierr = int(c_psm_mesh_domain_node_map(mesh%ptr, id, node_map, nodes))
    if (ierr /= PSM_OK) deallocate (xy, triangles, node_map)
  end subroutine psm_mesh_domain

  !> The geometry's domain ids, in the order the domains were added (the
  !> file's order): the ids psm_set_domains takes, so that MPI ranks can
  !> share them out before meshing.
  subroutine psm_geometry_domains(geometry, ids, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    integer, allocatable, intent(out) :: ids(:)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    integer(c_int32_t), allocatable :: values(:)
    ierr = int(c_psm_geometry_domain_count(geometry%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (values(max(1_c_size_t, count)))
    ierr = int(c_psm_geometry_domain_ids(geometry%ptr, values, count))
    if (ierr == PSM_OK) ids = int(values(1:count))
  end subroutine psm_geometry_domains

  !> A diagnostic: how many per-domain meshes the mesh handle has built so
  !> far (psm_mesh_domain builds a domain's on its first query and keeps it,
  !> so this is at most the number of domains).
  subroutine psm_mesh_domain_builds(mesh, builds, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer, intent(out) :: builds
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    builds = 0
    ierr = int(c_psm_mesh_domain_builds(mesh%ptr, count))
    if (ierr == PSM_OK) builds = int(count)
  end subroutine psm_mesh_domain_builds

  !> eager = .true.: psm_generate builds every domain's own mesh at once;
  !> .false. (the default): each on its first psm_mesh_domain query.
  subroutine psm_set_domain_meshes_eager(options, eager, ierr)
    type(psm_options_t), intent(in) :: options
    logical, intent(in) :: eager
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    value = 0
    if (eager) value = 1
    ierr = int(c_psm_options_set_domain_meshes_eager(options%ptr, value))
  end subroutine psm_set_domain_meshes_eager

  !> Whether psm_generate builds every domain's own mesh at once.
  subroutine psm_get_domain_meshes_eager(options, eager, ierr)
    type(psm_options_t), intent(in) :: options
    logical, intent(out) :: eager
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    eager = .false.
    ierr = int(c_psm_options_get_domain_meshes_eager(options%ptr, value))
    if (ierr == PSM_OK) eager = value == 1
  end subroutine psm_get_domain_meshes_eager

  !> Writes the mesh to the file path in format (PSM_FORMAT_*;
  !> PSM_FORMAT_BY_EXTENSION takes it from the name: .vtu, .msh, .node, .disv,
  !> .svg). Optional: top and botm, the elevations of the DISV layer (both or
  !> neither; defaults 1 and 0), vtu_encoding (PSM_VTU_*), quality (add the
  !> quality cell arrays to a VTU), boundary_lines (.false.: no line cells in
  !> a VTU), index_base (0 or 1, of Triangle files), svg_coloring
  !> (PSM_SVG_COLOR_*).
  !> DISV layers: layer_botm(k), the bottom of layer k top down, with top
  !> and without botm (NLAY = size(layer_botm)); active_domains, the domain
  !> ids whose cells get IDOMAIN 1 (the others 0).
  !> DISV elevations by domain (all three or none): domain_ids(j) gets the
  !> top domain_top(j) and the layer bottoms domain_botm(:, j), top down
  !> (size(domain_botm, 1) = NLAY), instead of top and botm / layer_botm; a
  !> Voronoi cell on an interface takes the lowest domain id's elevations.
  !> The file appears complete or not at all. An unwritable path gives
  !> ierr = PSM_IO and psm_last_error() names the path and the reason.
  subroutine psm_mesh_write(mesh, path, format, ierr, top, botm, vtu_encoding, quality, &
       boundary_lines, index_base, svg_coloring, layer_botm, active_domains, &
       domain_ids, domain_top, domain_botm)
    type(psm_mesh_t), intent(in) :: mesh
    character(len=*), intent(in) :: path
    integer, intent(in) :: format
    integer, intent(out) :: ierr
    real(c_double), intent(in), optional :: top, botm
    integer, intent(in), optional :: vtu_encoding, index_base, svg_coloring
    logical, intent(in), optional :: quality, boundary_lines
    real(c_double), intent(in), optional :: layer_botm(:)
    integer, intent(in), optional :: active_domains(:)
    integer, intent(in), optional :: domain_ids(:)
    real(c_double), intent(in), optional :: domain_top(:), domain_botm(:, :)
    integer :: j
    interface
       function c_psm_write_options_set_domain_layers(options, domain, top, botm, count) &
            bind(C, name="psm_write_options_set_domain_layers") result(status)
         import :: c_ptr, c_int, c_int32_t, c_double, c_size_t
         type(c_ptr), value :: options
         integer(c_int32_t), value :: domain
         real(c_double), value :: top
         real(c_double), intent(in) :: botm(*)
         integer(c_size_t), value :: count
         integer(c_int) :: status
       end function c_psm_write_options_set_domain_layers
       function c_psm_write_options_set_layers(options, top, botm, count) &
            bind(C, name="psm_write_options_set_layers") result(status)
         import :: c_ptr, c_int, c_double, c_size_t
         type(c_ptr), value :: options
         real(c_double), value :: top
         real(c_double), intent(in) :: botm(*)
         integer(c_size_t), value :: count
         integer(c_int) :: status
       end function c_psm_write_options_set_layers
       function c_psm_write_options_set_active_domains(options, ids, count) &
            bind(C, name="psm_write_options_set_active_domains") result(status)
         import :: c_ptr, c_int, c_int32_t, c_size_t
         type(c_ptr), value :: options
         integer(c_int32_t), intent(in) :: ids(*)
         integer(c_size_t), value :: count
         integer(c_int) :: status
       end function c_psm_write_options_set_active_domains
       function c_psm_mesh_write(mesh, path, format, options) &
            bind(C, name="psm_mesh_write") result(status)
         import :: c_ptr, c_int, c_int32_t, c_char
         type(c_ptr), value :: mesh
         character(kind=c_char), intent(in) :: path(*)
         integer(c_int32_t), value :: format
         type(c_ptr), value :: options
         integer(c_int) :: status
       end function c_psm_mesh_write
       function c_psm_write_options_new(options) bind(C, name="psm_write_options_new") result(status)
         import :: c_ptr, c_int
         type(c_ptr), intent(out) :: options
         integer(c_int) :: status
       end function c_psm_write_options_new
       subroutine c_psm_write_options_free(options) bind(C, name="psm_write_options_free")
         import :: c_ptr
         type(c_ptr), value :: options
       end subroutine c_psm_write_options_free
       function c_psm_write_options_set_layer(options, top, botm) &
            bind(C, name="psm_write_options_set_layer") result(status)
         import :: c_ptr, c_int, c_double
         type(c_ptr), value :: options
         real(c_double), value :: top, botm
         integer(c_int) :: status
       end function c_psm_write_options_set_layer
       function c_psm_write_options_set_vtu_encoding(options, value) &
            bind(C, name="psm_write_options_set_vtu_encoding") result(status)
         import :: c_ptr, c_int, c_int32_t
         type(c_ptr), value :: options
         integer(c_int32_t), value :: value
         integer(c_int) :: status
       end function c_psm_write_options_set_vtu_encoding
       function c_psm_write_options_set_vtu_quality(options, value) &
            bind(C, name="psm_write_options_set_vtu_quality") result(status)
         import :: c_ptr, c_int, c_int32_t
         type(c_ptr), value :: options
         integer(c_int32_t), value :: value
         integer(c_int) :: status
       end function c_psm_write_options_set_vtu_quality
       function c_psm_write_options_set_index_base(options, value) &
            bind(C, name="psm_write_options_set_index_base") result(status)
         import :: c_ptr, c_int, c_int32_t
         type(c_ptr), value :: options
         integer(c_int32_t), value :: value
         integer(c_int) :: status
       end function c_psm_write_options_set_index_base
       function c_psm_write_options_set_vtu_boundary_lines(options, value) &
            bind(C, name="psm_write_options_set_vtu_boundary_lines") result(status)
         import :: c_ptr, c_int, c_int32_t
         type(c_ptr), value :: options
         integer(c_int32_t), value :: value
         integer(c_int) :: status
       end function c_psm_write_options_set_vtu_boundary_lines
       function c_psm_write_options_set_svg_coloring(options, value) &
            bind(C, name="psm_write_options_set_svg_coloring") result(status)
         import :: c_ptr, c_int, c_int32_t
         type(c_ptr), value :: options
         integer(c_int32_t), value :: value
         integer(c_int) :: status
       end function c_psm_write_options_set_svg_coloring
    end interface
    type(c_ptr) :: options
    options = c_null_ptr
    if (present(layer_botm)) then
       if (.not. present(top) .or. present(botm)) then
          ierr = PSM_INVALID_ARGUMENT
          return
       end if
    else if (present(top) .neqv. present(botm)) then
       ierr = PSM_INVALID_ARGUMENT
       return
    end if
    if ((present(domain_ids) .neqv. present(domain_top)) &
         .or. (present(domain_ids) .neqv. present(domain_botm))) then
       ierr = PSM_INVALID_ARGUMENT
       return
    end if
    if (present(domain_ids)) then
       if (size(domain_top) /= size(domain_ids) .or. size(domain_botm, 2) /= size(domain_ids)) then
          ierr = PSM_INVALID_ARGUMENT
          return
       end if
    end if
    ierr = PSM_OK
    if (present(top) .or. present(vtu_encoding) .or. present(quality) .or. present(index_base) &
         .or. present(boundary_lines) .or. present(svg_coloring) .or. present(active_domains) &
         .or. present(domain_ids)) then
       ierr = int(c_psm_write_options_new(options))
       if (ierr == PSM_OK .and. present(layer_botm)) then
          ierr = int(c_psm_write_options_set_layers(options, top, layer_botm, &
               int(size(layer_botm), c_size_t)))
       else if (ierr == PSM_OK .and. present(top)) then
          ierr = int(c_psm_write_options_set_layer(options, top, botm))
       end if
       if (ierr == PSM_OK .and. present(active_domains)) then
          ierr = int(c_psm_write_options_set_active_domains(options, &
               int(active_domains, c_int32_t), int(size(active_domains), c_size_t)))
       end if
       if (present(domain_ids)) then
          do j = 1, size(domain_ids)
             if (ierr /= PSM_OK) exit
             ierr = int(c_psm_write_options_set_domain_layers(options, &
                  int(domain_ids(j), c_int32_t), domain_top(j), domain_botm(:, j), &
                  int(size(domain_botm, 1), c_size_t)))
          end do
       end if
       if (ierr == PSM_OK .and. present(vtu_encoding)) &
            ierr = int(c_psm_write_options_set_vtu_encoding(options, int(vtu_encoding, c_int32_t)))
       if (ierr == PSM_OK .and. present(quality)) &
            ierr = int(c_psm_write_options_set_vtu_quality(options, merge(1_c_int32_t, 0_c_int32_t, quality)))
       if (ierr == PSM_OK .and. present(index_base)) &
            ierr = int(c_psm_write_options_set_index_base(options, int(index_base, c_int32_t)))
       if (ierr == PSM_OK .and. present(boundary_lines)) &
            ierr = int(c_psm_write_options_set_vtu_boundary_lines(options, &
            merge(1_c_int32_t, 0_c_int32_t, boundary_lines)))
       if (ierr == PSM_OK .and. present(svg_coloring)) &
            ierr = int(c_psm_write_options_set_svg_coloring(options, int(svg_coloring, c_int32_t)))
    end if
    if (ierr == PSM_OK) ierr = int(c_psm_mesh_write(mesh%ptr, trim(path) // c_null_char, &
         int(format, c_int32_t), options))
    call c_psm_write_options_free(options)
  end subroutine psm_mesh_write

  !> Node numbering once the mesh is made: PSM_RENUMBER_HILBERT (the
  !> default, the stages' order), PSM_RENUMBER_RCM (reverse Cuthill-McKee,
  !> small bandwidth for banded and skyline solvers) or PSM_RENUMBER_NONE.
  !> Other values: PSM_INVALID_ARGUMENT.
  subroutine psm_set_renumber(options, renumber, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: renumber
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_renumber(options%ptr, int(renumber, c_int32_t)))
  end subroutine psm_set_renumber

  !> The node numbering (PSM_RENUMBER_*).
  subroutine psm_get_renumber(options, renumber, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(out) :: renumber
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    ierr = int(c_psm_options_get_renumber(options%ptr, value))
    renumber = int(value)
  end subroutine psm_get_renumber

  !> The matrix pattern in CSR form, in the options' index base (1 unless
  !> changed): row k holds the columns ja(ia(k):ia(k+1)-1) (1-based; with
  !> base 0 shift by one), ascending, the diagonal among them; two nodes are
  !> adjacent when a triangle holds both (its six nodes at order 2).
  !> ia has node count + 1 entries.
  subroutine psm_mesh_adjacency(mesh, ia, ja, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer(c_int64_t), allocatable, intent(out) :: ia(:)
    integer(c_int32_t), allocatable, intent(out) :: ja(:)
    integer, intent(out) :: ierr
    integer(c_size_t) :: nodes, nonzeros
    ierr = int(c_psm_mesh_node_count(mesh%ptr, nodes))
    if (ierr /= PSM_OK) return
    ierr = int(c_psm_mesh_node_adjacency_count(mesh%ptr, nonzeros))
    if (ierr /= PSM_OK) return
    allocate (ia(nodes + 1), ja(nonzeros))
    ierr = int(c_psm_mesh_node_adjacency_csr(mesh%ptr, ia, nodes + 1, ja, nonzeros))
    if (ierr /= PSM_OK) deallocate (ia, ja)
  end subroutine psm_mesh_adjacency

  !> Element order: 1 (linear triangles, the default) or 2 (6-node
  !> triangles, mid-edge nodes on the curves). Other values: PSM_INVALID_ARGUMENT.
  subroutine psm_set_element_order(options, order, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(in) :: order
    integer, intent(out) :: ierr
    ierr = int(c_psm_options_set_element_order(options%ptr, int(order, c_int32_t)))
  end subroutine psm_set_element_order

  !> The element order (1 or 2).
  subroutine psm_get_element_order(options, order, ierr)
    type(psm_options_t), intent(in) :: options
    integer, intent(out) :: order
    integer, intent(out) :: ierr
    integer(c_int32_t) :: value
    ierr = int(c_psm_options_get_element_order(options%ptr, value))
    order = int(value)
  end subroutine psm_get_element_order

  !> 6-node triangles of an order-2 mesh: tri(1:3, t) the corners
  !> counter-clockwise, tri(4:6, t) the mid-edge nodes of the edges 1-2,
  !> 2-3 and 3-1, in the options' index base (1 unless changed). A mesh of
  !> order 1: PSM_INVALID_ARGUMENT.
  subroutine psm_mesh_triangles6(mesh, tri, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer(c_int32_t), allocatable, intent(out) :: tri(:, :)
    integer, intent(out) :: ierr
    integer(c_size_t) :: count
    ierr = int(c_psm_mesh_triangle_count(mesh%ptr, count))
    if (ierr /= PSM_OK) return
    allocate (tri(6, count))
    ierr = int(c_psm_mesh_triangles6(mesh%ptr, tri, 6 * count))
    if (ierr /= PSM_OK) deallocate (tri)
  end subroutine psm_mesh_triangles6

  !> Smallest scaled Jacobian (Bezier bound of min det J / max det J) of the
  !> 6-node triangles of a domain (0: the whole mesh); order 1 or an empty
  !> domain: PSM_INVALID_ARGUMENT.
  subroutine psm_mesh_min_scaled_jacobian(mesh, domain, value, ierr)
    type(psm_mesh_t), intent(in) :: mesh
    integer, intent(in) :: domain
    real(c_double), intent(out) :: value
    integer, intent(out) :: ierr
    ierr = int(c_psm_mesh_min_scaled_jacobian(mesh%ptr, int(domain, c_int32_t), value))
  end subroutine psm_mesh_min_scaled_jacobian

  !> The caller's background mesh (replacing an earlier one): the wanted
  !> spacing(k) at node xy(:, k), linear inside every counter-clockwise
  !> triangle triangles(:, t) (1-based node indices); combined with the data
  !> points' spacings by the minimum, then graded. Points outside it keep
  !> the geometry's spacing. Mismatched sizes give PSM_INVALID_ARGUMENT; an
  !> index out of range, an inverted or flat triangle or a bad node spacing
  !> PSM_INVALID_INDEX or PSM_INVALID_GEOMETRY naming the triangle or node
  !> (counted from 0); the geometry is then unchanged.
  subroutine psm_set_background_mesh(geometry, xy, spacing, triangles, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    real(c_double), intent(in) :: xy(:, :), spacing(:)
    integer, intent(in) :: triangles(:, :)
    integer, intent(out) :: ierr
    integer(c_int32_t), allocatable :: zero_based(:, :)
    if (size(xy, 1) /= 2 .or. size(xy, 2) /= size(spacing) .or. size(triangles, 1) /= 3) then
       call wrapper_failure(PSM_INVALID_ARGUMENT, 'psm_set_background_mesh: xy is ' // &
            decimal(size(xy, 1)) // ' x ' // decimal(size(xy, 2)) // ' for ' // &
            decimal(size(spacing)) // ' spacings and triangles ' // &
            decimal(size(triangles, 1)) // ' x ' // decimal(size(triangles, 2)) // &
            ' (need xy(2, n), spacing(n), triangles(3, m))', ierr)
       return
    end if
    allocate (zero_based(3, size(triangles, 2)))
    zero_based = int(triangles - 1, c_int32_t)
    ierr = int(c_psm_geometry_set_background_mesh(geometry%ptr, xy, spacing, &
         int(size(spacing), c_size_t), zero_based, int(size(triangles, 2), c_size_t)))
  end subroutine psm_set_background_mesh

  !> The caller's spacing function (replacing an earlier one): function is
  !> c_funloc of a function
  !>   real(c_double) function h(x, y, user) bind(C)
  !>     real(c_double), value :: x, y
  !>     type(c_ptr), value :: user
  !> and user is passed to it unchanged (c_null_ptr, or c_loc of the
  !> caller's data). psmesh calls it only from the calling thread, during
  !> psm_generate; a value that is not positive and finite makes that call
  !> fail with PSM_INVALID_GEOMETRY naming x and y.
  subroutine psm_set_spacing_function(geometry, function, user, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    type(c_funptr), intent(in) :: function
    type(c_ptr), intent(in) :: user
    integer, intent(out) :: ierr
    ierr = int(c_psm_geometry_set_spacing_function(geometry%ptr, function, user))
  end subroutine psm_set_spacing_function

  !> The caller's spacing raster (replacing an earlier one): values(i, j) is
  !> the wanted spacing at the centre of cell (i, j), which covers
  !> [x0 + (i-1) c, x0 + i c] x [y0 + (j-1) c, y0 + j c] (c = cell_size, j = 1
  !> the south row); NaN for no constraint; bilinear between the centres.
  !> A bad cell size, a bad value (naming its column and row, from 0) or no
  !> valid cell give PSM_INVALID_GEOMETRY; the geometry is then unchanged.
  subroutine psm_set_spacing_raster(geometry, x0, y0, cell_size, values, ierr)
    type(psm_geometry_t), intent(in) :: geometry
    real(c_double), intent(in) :: x0, y0, cell_size
    real(c_double), intent(in) :: values(:, :)
    integer, intent(out) :: ierr
    ierr = int(c_psm_geometry_set_spacing_raster(geometry%ptr, x0, y0, cell_size, &
         int(size(values, 1), c_size_t), int(size(values, 2), c_size_t), values))
  end subroutine psm_set_spacing_raster

end module psmesh
