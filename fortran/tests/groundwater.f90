!> Fortran driver: a groundwater-model domain in UTM coordinates (an
!> irregular aquifer outline of about 4 km by 3 km near x = 5e5, y = 4.2e6
!> with a lake as a hole), meshed through the psmesh module. Checks 1-based
!> connectivity, positive (counter-clockwise) areas adding up to the domain
!> area, neighbours and boundary edges, and that an invalid ring gives a
!> non-zero ierr with a readable message. Stops with code 1 on any failure.
program groundwater
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_sizeof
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
  type(psm_options_t) :: options
  type(psm_mesh_t) :: mesh, no_mesh
  type(psm_report_t) :: report
  real(c_double), allocatable :: xy(:, :), spacing(:)
  integer(c_int32_t), allocatable :: triangles(:, :), neighbors(:, :), domains(:), edges(:, :)
  real(c_double) :: outer_spacing(n_outer), lake_spacing(n_lake)
  real(c_double) :: area, total_area, expected_area
  integer :: ierr, first_outer, first_lake, i, t, k, n, failures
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
  call check(c_sizeof(report) == 15 * 8 + 2 * 4 + 7 * 8, 'psm_report_t has the C layout')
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
