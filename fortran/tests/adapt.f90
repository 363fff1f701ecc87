!> Fortran driver: the adaptive loop with the caller's background mesh. On
!> the unit square, u = tanh((r - 0.5) / 0.01), r the distance to the corner
!> (0, 0): each round meshes, computes the P1 interpolation error of u per
!> element, sets every node's spacing to h (target / error)^(1/2) clamped to
!> [h / 4, 2 h] (the error the largest of its elements') and remeshes with
!> that as the background mesh (psm_set_background_mesh); four rounds. The
!> last round's L2 error is at most a third of a uniform mesh's with the
!> same node count and its node count within 10 % of the round before. Then
!> a bind(C) spacing function passed by c_funloc (with its user data by
!> c_loc), one returning a negative value in a quadrant (an error naming
!> the point), and a raster with no valid cell. Stops with code 1 on any
!> failure.
module adapt_support
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_ptr, c_f_pointer
  implicit none
  private
  public :: u_of, l2_and_max, spacing_function, function_state_t

  real(c_double), parameter :: width = 0.01_c_double

  !> What the spacing function reads through its user pointer.
  type, bind(C) :: function_state_t
     real(c_double) :: bad  !< returned for x > 0.5, y > 0.5 when > -1e300
     integer(c_int32_t) :: calls
  end type function_state_t

contains

  pure real(c_double) function u_of(x, y)
    real(c_double), intent(in) :: x, y
    u_of = tanh((sqrt(x * x + y * y) - 0.5_c_double) / width)
  end function u_of

  !> The L2 norm of u - I u over the mesh and, per element, the largest
  !> |u - I u| at the centroids of a 4 x 4 subdivision.
  subroutine l2_and_max(xy, triangles, l2, max_error)
    real(c_double), intent(in) :: xy(:, :)
    integer(c_int32_t), intent(in) :: triangles(:, :)
    real(c_double), intent(out) :: l2
    real(c_double), intent(out) :: max_error(:)
    integer, parameter :: n = 4
    integer :: t, i, j, k, down, samples
    real(c_double) :: p(2, 3), f(3), area, worst, total, sum, s, r, w0, x, y, e
    total = 0.0_c_double
    do t = 1, size(triangles, 2)
       do k = 1, 3
          p(:, k) = xy(:, triangles(k, t))
          f(k) = u_of(p(1, k), p(2, k))
       end do
       area = 0.5_c_double * ((p(1, 2) - p(1, 1)) * (p(2, 3) - p(2, 1)) - &
            (p(2, 2) - p(2, 1)) * (p(1, 3) - p(1, 1)))
       worst = 0.0_c_double
       sum = 0.0_c_double
       samples = 0
       do i = 0, n - 1
          do j = 0, n - 1 - i
             do down = 0, 1
                if (down == 1 .and. i + j + 1 >= n) cycle
                s = (real(i, c_double) + real(1 + down, c_double) / 3.0_c_double) / n
                r = (real(j, c_double) + real(1 + down, c_double) / 3.0_c_double) / n
                w0 = 1.0_c_double - s - r
                x = w0 * p(1, 1) + s * p(1, 2) + r * p(1, 3)
                y = w0 * p(2, 1) + s * p(2, 2) + r * p(2, 3)
                e = u_of(x, y) - (w0 * f(1) + s * f(2) + r * f(3))
                worst = max(worst, abs(e))
                sum = sum + e * e
                samples = samples + 1
             end do
          end do
       end do
       max_error(t) = worst
       total = total + sum * area / samples
    end do
    l2 = sqrt(total)
  end subroutine l2_and_max

  !> h(x, y) = 0.02 + 0.1 |x - 0.5|, or state%bad in the quadrant
  !> x > 0.5, y > 0.5 when state%bad > -1e300; counts its calls.
  function spacing_function(x, y, user) result(h) bind(C)
    real(c_double), value :: x, y
    type(c_ptr), value :: user
    real(c_double) :: h
    type(function_state_t), pointer :: state
    call c_f_pointer(user, state)
    state%calls = state%calls + 1
    if (state%bad > -1.0e300_c_double .and. x > 0.5_c_double .and. y > 0.5_c_double) then
       h = state%bad
    else
       h = 0.02_c_double + 0.1_c_double * abs(x - 0.5_c_double)
    end if
  end function spacing_function
end module adapt_support

program adapt
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_funloc, c_loc
  use psmesh
  use adapt_support
  implicit none

  integer, parameter :: rounds = 4
  real(c_double), parameter :: initial = 0.02_c_double, corner = 0.1_c_double
  real(c_double), parameter :: target = 2.0e-3_c_double
  type(psm_options_t) :: options
  type(psm_mesh_t) :: mesh
  type(psm_geometry_t) :: geometry
  real(c_double), allocatable :: xy(:, :), spacing(:), max_error(:), node_error(:)
  integer(c_int32_t), allocatable :: triangles(:, :)
  real(c_double), allocatable :: raster(:, :)
  type(function_state_t), target :: state
  real(c_double) :: l2(0:rounds), h, uniform_l2, wanted, e
  integer :: nodes(0:rounds), uniform_nodes, ierr, r, t, k, v, failures
  character(len=:), allocatable :: message

  failures = 0
  call psm_options_create(options, ierr)
  call check(ierr == PSM_OK, 'options')

  do r = 0, rounds
     if (r == 0) then
        call square(geometry, initial)
     else
        ! The background mesh from the mesh of the round before.
        allocate (node_error(size(spacing)))
        node_error = 0.0_c_double
        do t = 1, size(triangles, 2)
           do k = 1, 3
              node_error(triangles(k, t)) = max(node_error(triangles(k, t)), max_error(t))
           end do
        end do
        do v = 1, size(spacing)
           h = spacing(v)
           e = max(node_error(v), 1.0e-300_c_double)
           wanted = h * sqrt(target / e)
           spacing(v) = min(max(wanted, h / 4.0_c_double), 2.0_c_double * h)
        end do
        deallocate (node_error)
        call square(geometry, corner)
        call psm_set_background_mesh(geometry, xy, spacing, int(triangles), ierr)
        call check(ierr == PSM_OK, 'psm_set_background_mesh')
     end if
     call psm_generate(geometry, options, mesh, ierr)
     call check(ierr == PSM_OK, 'psm_generate (round)')
     call psm_geometry_destroy(geometry)
     if (allocated(xy)) deallocate (xy, spacing, triangles, max_error)
     call psm_mesh_nodes(mesh, xy, ierr)
     call psm_mesh_spacing(mesh, spacing, ierr)
     call psm_mesh_triangles(mesh, triangles, ierr)
     call psm_mesh_destroy(mesh)
     allocate (max_error(size(triangles, 2)))
     call l2_and_max(xy, triangles, l2(r), max_error)
     nodes(r) = size(spacing)
  end do

  ! The uniform mesh with the node count of the last round.
  h = sqrt(2.0_c_double / (sqrt(3.0_c_double) * nodes(rounds)))
  do k = 1, 3
     call square(geometry, h)
     call psm_generate(geometry, options, mesh, ierr)
     call check(ierr == PSM_OK, 'psm_generate (uniform)')
     call psm_geometry_destroy(geometry)
     deallocate (xy, spacing, triangles, max_error)
     call psm_mesh_nodes(mesh, xy, ierr)
     call psm_mesh_spacing(mesh, spacing, ierr)
     call psm_mesh_triangles(mesh, triangles, ierr)
     call psm_mesh_destroy(mesh)
     allocate (max_error(size(triangles, 2)))
     call l2_and_max(xy, triangles, uniform_l2, max_error)
     uniform_nodes = size(spacing)
     h = h * sqrt(real(uniform_nodes, c_double) / nodes(rounds))
  end do

  print '(a)', 'round   nodes   L2 error'
  do r = 0, rounds
     print '(i5, 1x, i7, 1x, es10.3)', r, nodes(r), l2(r)
  end do
  print '(a, 1x, i7, 1x, es10.3)', 'uniform', uniform_nodes, uniform_l2
  call check(abs(real(uniform_nodes, c_double) / nodes(rounds) - 1.0_c_double) <= 0.03_c_double, &
       'uniform node count')
  call check(l2(rounds) <= uniform_l2 / 3.0_c_double, 'adapted error at most a third')
  call check(abs(real(nodes(rounds), c_double) / nodes(rounds - 1) - 1.0_c_double) <= 0.1_c_double, &
       'the loop converges')

  ! A bind(C) spacing function with its data through the user pointer.
  state%bad = -huge(1.0_c_double)
  state%calls = 0
  call square(geometry, 0.2_c_double)
  call psm_set_spacing_function(geometry, c_funloc(spacing_function), c_loc(state), ierr)
  call check(ierr == PSM_OK, 'psm_set_spacing_function')
  call psm_generate(geometry, options, mesh, ierr)
  call check(ierr == PSM_OK, 'psm_generate (function)')
  call check(state%calls > 0, 'the function was called')
  call psm_mesh_destroy(mesh)
  ! A negative value in a quadrant: an error naming the point.
  state%bad = -1.0_c_double
  call psm_generate(geometry, options, mesh, ierr)
  call check(ierr == PSM_INVALID_GEOMETRY, 'a negative spacing is refused')
  message = psm_last_error()
  call check(index(message, 'the spacing function returned -1 at (') > 0, message)
  ! A raster with no valid cell.
  allocate (raster(2, 2))
  raster = ieee_nan()
  call psm_set_spacing_raster(geometry, 0.0_c_double, 0.0_c_double, 0.5_c_double, raster, ierr)
  call check(ierr == PSM_INVALID_GEOMETRY, 'a raster of NaN is refused')
  message = psm_last_error()
  call check(index(message, 'no valid cell') > 0, message)
  call psm_geometry_destroy(geometry)
  call psm_options_destroy(options)

  if (failures /= 0) then
     print '(i0, a)', failures, ' check(s) failed'
     stop 1
  end if
  print '(a)', 'adapt: all checks passed'

contains

  subroutine square(g, s)
    type(psm_geometry_t), intent(out) :: g
    real(c_double), intent(in) :: s
    real(c_double) :: corners(2, 4)
    integer :: first, status
    corners = reshape([0.0_c_double, 0.0_c_double, 1.0_c_double, 0.0_c_double, &
         1.0_c_double, 1.0_c_double, 0.0_c_double, 1.0_c_double], [2, 4])
    call psm_geometry_create(g, status)
    call check(status == PSM_OK, 'psm_geometry_create')
    call psm_add_points(g, corners, [s, s, s, s], first, status)
    call psm_add_domain(g, 1, status)
    call psm_add_ring(g, 1, [first, first + 1, first + 2, first + 3], status)
    call check(status == PSM_OK, 'the square')
  end subroutine square

  function ieee_nan() result(x)
    use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
    real(c_double) :: x
    x = ieee_value(x, ieee_quiet_nan)
  end function ieee_nan

  subroutine check(condition, what)
    logical, intent(in) :: condition
    character(len=*), intent(in) :: what
    if (.not. condition) then
       print '(2a)', 'check failed: ', what
       failures = failures + 1
    end if
  end subroutine check
end program adapt
