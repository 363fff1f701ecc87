!> Fortran driver: a groundwater-model domain in UTM coordinates (an
!> irregular aquifer outline of about 4 km by 3 km near x = 5e5, y = 4.2e6
!> with a lake as a hole), meshed through the psmesh module. Checks 1-based
!> connectivity, positive (counter-clockwise) areas adding up to the domain
!> area, neighbours and boundary edges, and that an invalid ring gives a
!> non-zero ierr with a readable message; then the option getters, the
!> generic node-budget setter, the budget's failure mode, add-time ring
!> checks and the wrappers' own error messages. Stops with code 1 on any failure.
program groundwater
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t, c_sizeof
  use psmesh
  implicit none

  integer, parameter :: n_outer = 10, n_lake = 5
  ! The aquifer outline, counter-clockwise (metres, UTM zone coordinates).
  real(c_double), parameter :: outer_xy(2, n_outer) = reshape([ &
       500000.0_c_double, 4200000.0_c_double, &
       501800.0_c_double, 4199650.0_c_double, &
       503900.0_c_double, 4200200.0_c_double, &
       504300.0_c_double, 4201500.0_c_double, &
       503600.0_c_double, 4202900.0_c_double, &
       502400.0_c_double, 4203100.0_c_double, &
       501700.0_c_double, 4202300.0_c_double, &
       500900.0_c_double, 4203000.0_c_double, &
       499700.0_c_double, 4202400.0_c_double, &
       499400.0_c_double, 4201100.0_c_double], [2, n_outer])
  ! The lake, clockwise (a hole in the aquifer).
  real(c_double), parameter :: lake_xy(2, n_lake) = reshape([ &
       501500.0_c_double, 4201000.0_c_double, &
       501450.0_c_double, 4201600.0_c_double, &
       502100.0_c_double, 4201800.0_c_double, &
       502600.0_c_double, 4201400.0_c_double, &
       502200.0_c_double, 4200850.0_c_double], [2, n_lake])

  type(psm_geometry_t) :: geometry, broken, never_created
  type(psm_options_t) :: options, tuned
  type(psm_mesh_t) :: mesh, no_mesh
  type(psm_report_t) :: report
  real(c_double), allocatable :: xy(:, :), spacing(:)
  integer(c_int32_t), allocatable :: triangles(:, :), neighbors(:, :), domains(:), edges(:, :)
  real(c_double) :: outer_spacing(n_outer), lake_spacing(n_lake)
  real(c_double) :: area, total_area, expected_area
  integer :: ierr, first_outer, first_lake, i, t, k, n, failures, value, first_extra
  integer(c_int64_t) :: budget64
  real(c_double) :: real_value
  integer :: outer_ring(n_outer), lake_ring(n_lake)
  character(len=:), allocatable :: message

  failures = 0
  outer_spacing = 180.0_c_double
  outer_spacing(4) = 90.0_c_double ! finer near a pumping area on the east side
  lake_spacing = 70.0_c_double

  call psm_geometry_create(geometry, ierr)
  call expect_ok('psm_geometry_create')
  call psm_add_points(geometry, outer_xy, outer_spacing, first_outer, ierr)
  call expect_ok('psm_add_points')
  call check(first_outer == 1, 'first point index is 1')
  call psm_add_points(geometry, lake_xy, lake_spacing, first_lake, ierr)
  call expect_ok('psm_add_points (lake)')
  call check(first_lake == n_outer + 1, 'lake points follow the outline')
  outer_ring = [(first_outer + i - 1, i = 1, n_outer)]
  lake_ring = [(first_lake + i - 1, i = 1, n_lake)]
  call psm_add_domain(geometry, 1, ierr)
  call expect_ok('psm_add_domain')
  call psm_add_ring(geometry, 1, outer_ring, ierr)
  call expect_ok('psm_add_ring (outline)')
  call psm_add_ring(geometry, 1, lake_ring, ierr)
  call expect_ok('psm_add_ring (lake)')

  call psm_options_create(options, ierr)
  call expect_ok('psm_options_create')
  call psm_set_smoothing_iterations(options, 6, ierr)
  call expect_ok('psm_set_smoothing_iterations')
  call psm_set_alpha(options, 2.5_c_double, ierr)
  call check(ierr == PSM_INVALID_ARGUMENT, 'alpha 2.5 is refused')

  call psm_generate(geometry, options, mesh, ierr)
  call expect_ok('psm_generate')
  if (ierr /= PSM_OK) stop 1

  call psm_mesh_nodes(mesh, xy, ierr)
  call expect_ok('psm_mesh_nodes')
  call psm_mesh_spacing(mesh, spacing, ierr)
  call expect_ok('psm_mesh_spacing')
  call psm_mesh_triangles(mesh, triangles, ierr)
  call expect_ok('psm_mesh_triangles')
  call psm_mesh_neighbors(mesh, neighbors, ierr)
  call expect_ok('psm_mesh_neighbors')
  call psm_mesh_domains(mesh, domains, ierr)
  call expect_ok('psm_mesh_domains')
  call psm_mesh_boundary_edges(mesh, edges, ierr)
  call expect_ok('psm_mesh_boundary_edges')
  call psm_mesh_report(mesh, report, ierr)
  call expect_ok('psm_mesh_report')
  if (failures /= 0) stop 1

  n = size(xy, 2)
  call check(size(spacing) == n, 'one spacing per node')
  call check(all(spacing > 0.0_c_double), 'spacing positive')
  call check(c_sizeof(report) == 26 * 8 + 2 * 4 + 8 * 8, 'psm_report_t has the C layout')
  call check(report%nodes == n, 'report counts nodes')
  call check(report%triangles == size(triangles, 2), 'report counts triangles')
  call check(size(domains) == size(triangles, 2), 'one domain per triangle')
  call check(all(domains == 1), 'domain ids')
  ! 1-based connectivity
  call check(minval(triangles) == 1, 'smallest node index is 1')
  call check(maxval(triangles) == n, 'largest node index is the node count')
  call check(all(neighbors == PSM_NO_NEIGHBOR .or. &
       (neighbors >= 1 .and. neighbors <= size(triangles, 2))), 'neighbours in 1..triangles')

  ! Positive areas (counter-clockwise) that add up to outline minus lake.
  total_area = 0.0_c_double
  do t = 1, size(triangles, 2)
     area = signed_area(xy(:, triangles(1, t)), xy(:, triangles(2, t)), xy(:, triangles(3, t)))
     if (area <= 0.0_c_double) then
        write (*, '(a, i0, a, es12.4)') 'triangle ', t, ' has area ', area
        failures = failures + 1
     end if
     total_area = total_area + area
  end do
  expected_area = polygon_area(outer_xy) + polygon_area(lake_xy) ! the lake is clockwise
  call check(abs(total_area - expected_area) <= 1.0e-9_c_double * expected_area, &
       'triangle areas add up to the aquifer area')

  ! Boundary edges: 1-based nodes, domain 1, ring 1 (outline) or 2 (lake).
  call check(size(edges, 1) == 5 .and. size(edges, 2) >= n_outer + n_lake, 'boundary edges')
  do k = 1, size(edges, 2)
     if (any(edges(1:2, k) < 1) .or. any(edges(1:2, k) > n) .or. edges(3, k) /= 1 .or. &
          edges(4, k) < 1 .or. edges(4, k) > 2 .or. edges(5, k) < 1 .or. &
          (edges(4, k) == 1 .and. edges(5, k) > n_outer) .or. &
          (edges(4, k) == 2 .and. edges(5, k) > n_lake)) then
        write (*, '(a, i0, a, 5(1x, i0))') 'boundary edge ', k, ':', edges(:, k)
        failures = failures + 1
     end if
  end do
  call check(count(neighbors == PSM_NO_NEIGHBOR) == size(edges, 2), &
       'one open triangle side per boundary edge')

  write (*, '(a, i0, a, i0, a, i0, a)') 'groundwater: ', n, ' nodes, ', size(triangles, 2), &
       ' triangles, ', size(edges, 2), ' boundary edges'

  call psm_mesh_index_base(mesh, value, ierr)
  call expect_ok('psm_mesh_index_base')
  call check(value == 1, 'the mesh reports index base 1')

  ! Every option reads back what was set; the node budget takes either kind.
  call psm_options_create(tuned, ierr)
  call expect_ok('psm_options_create (tuned)')
  call psm_get_max_nodes(tuned, value, ierr)
  call expect_ok('psm_get_max_nodes (default)')
  call check(value == 50000000, 'default node budget 50,000,000')
  call psm_set_max_nodes(tuned, 100000, ierr)
  call expect_ok('psm_set_max_nodes (default-kind literal)')
  call psm_get_max_nodes(tuned, budget64, ierr)
  call expect_ok('psm_get_max_nodes (int64)')
  call check(budget64 == 100000_c_int64_t, 'node budget 100000 read back as int64')
  call psm_set_max_nodes(tuned, 1073741823_c_int64_t, ierr)
  call expect_ok('psm_set_max_nodes (int64, the largest)')
  call psm_set_max_nodes(tuned, 1073741824_c_int64_t, ierr)
  call check(ierr == PSM_INVALID_ARGUMENT, 'node budget 2^30 is refused')
  call check(index(psm_last_error(), '1073741823') > 0, 'the message gives the range')
  call psm_get_max_nodes(tuned, value, ierr)
  call check(ierr == PSM_OK .and. value == 1073741823, 'a refused budget leaves the old one')
  call psm_set_alpha(tuned, 0.75_c_double, ierr)
  call psm_get_alpha(tuned, real_value, ierr)
  call check(ierr == PSM_OK .and. real_value == 0.75_c_double, 'alpha read back')
  call psm_set_relaxation(tuned, 0.5_c_double, ierr)
  call psm_get_relaxation(tuned, real_value, ierr)
  call check(ierr == PSM_OK .and. real_value == 0.5_c_double, 'relaxation read back')
  call psm_set_spacing_factor(tuned, 2.0_c_double, ierr)
  call psm_get_spacing_factor(tuned, real_value, ierr)
  call check(ierr == PSM_OK .and. real_value == 2.0_c_double, 'spacing factor read back')
  call psm_set_smoothing_iterations(tuned, 1000, ierr)
  call expect_ok('psm_set_smoothing_iterations (1000)')
  call psm_set_smoothing_iterations(tuned, 1001, ierr)
  call check(ierr == PSM_INVALID_ARGUMENT, '1001 smoothing sweeps are refused')
  call psm_get_smoothing_iterations(tuned, value, ierr)
  call check(ierr == PSM_OK .and. value == 1000, 'smoothing iterations read back')
  call psm_get_method(tuned, value, ierr)
  call check(ierr == PSM_OK .and. value == PSM_METHOD_QUALITY, 'method read back (the default)')
  call psm_get_index_base(tuned, value, ierr)
  call check(ierr == PSM_OK .and. value == 1, 'psm_options_create sets index base 1')
  call psm_set_index_base(tuned, 0, ierr)
  call psm_get_index_base(tuned, value, ierr)
  call check(ierr == PSM_OK .and. value == 0, 'index base read back')

  ! A budget below the boundary's own nodes fails generation.
  call psm_set_max_nodes(tuned, 3, ierr)
  call expect_ok('psm_set_max_nodes (3)')
  call psm_generate(geometry, tuned, no_mesh, ierr)
  call check(ierr == PSM_LIMIT_REACHED, 'a budget of 3 nodes gives PSM_LIMIT_REACHED')
  call psm_options_destroy(tuned)

  ! Errors a wrapper finds itself replace an older library message.
  call psm_set_alpha(options, 9.0_c_double, ierr)
  call check(index(psm_last_error(), 'alpha') > 0, 'the library names alpha')
  call psm_add_points(geometry, outer_xy(:, 1:3), outer_spacing(1:2), first_extra, ierr)
  call check(ierr == PSM_INVALID_ARGUMENT, 'mismatched point arrays give PSM_INVALID_ARGUMENT')
  message = psm_last_error()
  write (*, '(2a)') 'wrapper error: ', message
  call check(index(message, 'psm_add_points') > 0, 'the message names psm_add_points')
  call check(index(message, 'alpha') == 0, 'the older alpha message is gone')
  call psm_add_curved_ring(geometry, 1, outer_ring, [.true.], ierr)
  call check(ierr == PSM_INVALID_ARGUMENT, 'one curved flag for 10 edges is refused')
  call check(index(psm_last_error(), 'psm_add_curved_ring') > 0, &
       'the message names psm_add_curved_ring')

  ! Ring checks at add time, naming the domain and ring; nothing is added.
  call psm_add_ring(geometry, 1, [1, 2], ierr)
  call check(ierr == PSM_INVALID_GEOMETRY, 'a 2-point ring gives PSM_INVALID_GEOMETRY at once')
  call check(index(psm_last_error(), 'domain 1, ring 2') > 0, 'the message names domain and ring')
  call psm_add_ring(geometry, 1, [1, 2, 3, 2], ierr)
  call check(ierr == PSM_INVALID_GEOMETRY, 'a ring visiting point 2 twice is refused at once')
  call psm_add_ring(geometry, 7, [1, 2, 3], ierr)
  call check(ierr == PSM_INVALID_INDEX, 'a ring of an unknown domain is refused')
  call check(index(psm_last_error(), 'domain 7') > 0, 'the message names domain 7')
  call psm_validate(geometry, ierr)
  call expect_ok('psm_validate after the refused rings (geometry unchanged)')

  ! An invalid ring: point 99 does not exist.
  call psm_geometry_create(broken, ierr)
  call expect_ok('psm_geometry_create (broken)')
  call psm_add_points(broken, outer_xy(:, 1:3), outer_spacing(1:3), first_outer, ierr)
  call expect_ok('psm_add_points (broken)')
  call psm_add_domain(broken, 4, ierr)
  call expect_ok('psm_add_domain (broken)')
  call psm_add_ring(broken, 4, [1, 2, 99], ierr)
  call check(ierr == PSM_INVALID_INDEX, 'a ring with point 99 of 3 gives PSM_INVALID_INDEX')
  message = psm_last_error()
  write (*, '(a, i0, 3a)') 'invalid ring: ierr = ', ierr, ' (', psm_status_text(ierr), ')'
  write (*, '(2a)') 'invalid ring: ', message
  call check(len(message) > 0, 'the message is not empty')
  call check(index(message, 'domain 4') > 0, 'the message names the domain')
  call check(index(message, 'point') > 0, 'the message names the point')
  ! Point index 0 is below the 1-based range.
  call psm_add_ring(broken, 4, [0, 1, 2], ierr)
  call check(ierr == PSM_INVALID_INDEX, 'point index 0 gives PSM_INVALID_INDEX')
  ! A handle that was never created is refused, not dereferenced.
  call psm_generate(never_created, options, no_mesh, ierr)
  call check(ierr == PSM_NULL_ARGUMENT, 'an uncreated geometry gives PSM_NULL_ARGUMENT')
  call check(index(psm_last_error(), 'geometry') > 0, 'the message names the argument')

  call curved_island()

  call psm_geometry_destroy(broken)
  call psm_mesh_destroy(mesh)
  call psm_mesh_destroy(no_mesh)
  call psm_options_destroy(options)
  call psm_geometry_destroy(geometry)
  call psm_geometry_destroy(never_created)

  if (failures /= 0) then
     write (*, '(a, i0, a)') 'groundwater: ', failures, ' checks failed'
     stop 1
  end if
  write (*, '(a)') 'groundwater: all checks passed'

contains

  !> A round island aquifer (radius 1000 m, 16 data points) with a round lake
  !> (radius 300 m, 10 data points), every edge curved: the mesh follows the
  !> interpolating B-splines, so its area is the annulus's own, not the
  !> polygons' (1.6 % smaller), and its boundary nodes lie on the circles.
  subroutine curved_island()
    integer, parameter :: n_shore = 16, n_pond = 10
    real(c_double), parameter :: pi = 3.14159265358979323846_c_double
    type(psm_geometry_t) :: island
    type(psm_options_t) :: defaults
    type(psm_mesh_t) :: island_mesh
    type(psm_report_t) :: island_report
    real(c_double) :: shore(2, n_shore), pond(2, n_pond), s_shore(n_shore), s_pond(n_pond)
    real(c_double), allocatable :: nodes(:, :)
    integer(c_int32_t), allocatable :: corners(:, :), rims(:, :)
    real(c_double) :: annulus, mesh_area, radius, worst
    integer :: first_shore, first_pond, j, e
    do j = 1, n_shore
       shore(:, j) = 1000.0_c_double * [cos(2 * pi * (j - 1) / n_shore), sin(2 * pi * (j - 1) / n_shore)]
    end do
    do j = 1, n_pond ! clockwise: a hole
       pond(:, j) = 300.0_c_double * [cos(-2 * pi * (j - 1) / n_pond), sin(-2 * pi * (j - 1) / n_pond)]
    end do
    s_shore = 60.0_c_double
    s_pond = 30.0_c_double
    call psm_geometry_create(island, ierr)
    call expect_ok('psm_geometry_create (island)')
    call psm_add_points(island, shore, s_shore, first_shore, ierr)
    call expect_ok('psm_add_points (shore)')
    call psm_add_points(island, pond, s_pond, first_pond, ierr)
    call expect_ok('psm_add_points (pond)')
    call psm_add_domain(island, 1, ierr)
    call expect_ok('psm_add_domain (island)')
    call psm_add_curved_ring(island, 1, [(first_shore + j - 1, j = 1, n_shore)], &
         [(.true., j = 1, n_shore)], ierr)
    call expect_ok('psm_add_curved_ring (shore)')
    call psm_add_curved_ring(island, 1, [(first_pond + j - 1, j = 1, n_pond)], &
         [(.true., j = 1, n_pond)], ierr)
    call expect_ok('psm_add_curved_ring (pond)')
    call psm_options_create(defaults, ierr)
    call expect_ok('psm_options_create (island)')
    call psm_generate(island, defaults, island_mesh, ierr)
    call expect_ok('psm_generate (island)')
    call psm_mesh_nodes(island_mesh, nodes, ierr)
    call expect_ok('psm_mesh_nodes (island)')
    call psm_mesh_triangles(island_mesh, corners, ierr)
    call expect_ok('psm_mesh_triangles (island)')
    call psm_mesh_boundary_edges(island_mesh, rims, ierr)
    call expect_ok('psm_mesh_boundary_edges (island)')
    call psm_mesh_report(island_mesh, island_report, ierr)
    call expect_ok('psm_mesh_report (island)')
    if (failures == 0) then
       mesh_area = 0.0_c_double
       do j = 1, size(corners, 2)
          mesh_area = mesh_area + signed_area(nodes(:, corners(1, j)), nodes(:, corners(2, j)), &
               nodes(:, corners(3, j)))
       end do
       annulus = pi * (1000.0_c_double**2 - 300.0_c_double**2)
       worst = 0.0_c_double
       do e = 1, size(rims, 2)
          radius = norm2(nodes(:, rims(1, e)))
          worst = max(worst, min(abs(radius - 1000.0_c_double), abs(radius - 300.0_c_double)))
       end do
       write (*, '(a, i0, a, f0.3, a, f0.3, a, es9.2, a)') 'curved island: ', size(corners, 2), &
            ' triangles, area ', mesh_area, ' m2 (annulus ', annulus, '), nodes within ', worst, &
            ' m of the circles'
       call check(island_report%curved_segments == 2, 'two curved segments')
       call check(abs(mesh_area - annulus) <= 2.0e-3_c_double * annulus, &
            'the island mesh has the area of the curves')
       call check(worst <= 1.0_c_double, 'boundary nodes on the circles')
    end if
    call psm_mesh_destroy(island_mesh)
    call psm_options_destroy(defaults)
    call psm_geometry_destroy(island)
  end subroutine curved_island

  subroutine check(condition, what)
    logical, intent(in) :: condition
    character(len=*), intent(in) :: what
    if (.not. condition) then
       write (*, '(2a)') 'check failed: ', what
       failures = failures + 1
    end if
  end subroutine check

  subroutine expect_ok(what)
    character(len=*), intent(in) :: what
    if (ierr /= PSM_OK) then
       write (*, '(2a, i0, 2a)') what, ' gave ierr = ', ierr, ': ', psm_last_error()
       failures = failures + 1
    end if
  end subroutine expect_ok

  !> Twice-halved cross product from differences, so UTM magnitudes cancel first.
  pure function signed_area(a, b, c) result(area)
    real(c_double), intent(in) :: a(2), b(2), c(2)
    real(c_double) :: area
    area = 0.5_c_double * ((b(1) - a(1)) * (c(2) - a(2)) - (b(2) - a(2)) * (c(1) - a(1)))
  end function signed_area

  !> Shoelace area of a closed polygon, relative to its first point.
  pure function polygon_area(points) result(area)
    real(c_double), intent(in) :: points(:, :)
    real(c_double) :: area
    integer :: j
    area = 0.0_c_double
    do j = 2, size(points, 2) - 1
       area = area + signed_area(points(:, 1), points(:, j), points(:, j + 1))
    end do
  end function polygon_area

end program groundwater
