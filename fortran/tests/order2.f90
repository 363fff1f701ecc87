!> Fortran driver for quadratic triangles: meshes the annulus of the first
!> argument at element order 2 (reverse Cuthill-McKee numbering, 1-based),
!> assembles the P2 mass matrix into the CSR pattern of psm_mesh_adjacency
!> (ia, ja), and checks that det J > 0 at every quadrature point, that the
!> sum of the matrix's entries equals the area bounded by the quadratic
!> boundary edges (Green's theorem) to 1e-10, and that against the second
!> argument, the area the B-splines enclose, the error falls by at least
!> 8 x when the spacing halves. Stops with code 1 on any failure.
program order2
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t
  use psmesh
  implicit none
  character(len=4096) :: json, text
  real(c_double) :: exact, coarse, fine
  integer :: failures

  failures = 0
  call get_command_argument(1, json)
  call get_command_argument(2, text)
  read (text, *) exact
  call run(1.0_c_double, coarse)
  call run(0.5_c_double, fine)
  write (*, '(a, es10.3, a, es10.3, a, f6.1)') 'order2: P2 area error ', coarse, ' then ', fine, &
       ', ratio ', coarse / fine
  call expect(coarse >= 8 * fine, 'the P2 area error falls by 8 x when the spacing halves')
  if (failures /= 0) then
     write (*, '(a, i0, a)') 'order2: ', failures, ' checks failed'
     stop 1
  end if
  write (*, '(a)') 'order2: all checks passed'

contains

  subroutine run(factor, error)
    real(c_double), intent(in) :: factor
    real(c_double), intent(out) :: error
    ! 6-point Gauss rule of degree 4 on the reference triangle.
    real(c_double), parameter :: qx(6) = [0.445948490915965_c_double, 0.108103018168070_c_double, &
         0.445948490915965_c_double, 0.091576213509771_c_double, 0.816847572980459_c_double, &
         0.091576213509771_c_double]
    real(c_double), parameter :: qy(6) = [0.445948490915965_c_double, 0.445948490915965_c_double, &
         0.108103018168070_c_double, 0.091576213509771_c_double, 0.091576213509771_c_double, &
         0.816847572980459_c_double]
    real(c_double), parameter :: qw(6) = [0.111690794839005_c_double, 0.111690794839005_c_double, &
         0.111690794839005_c_double, 0.054975871827661_c_double, 0.054975871827661_c_double, &
         0.054975871827661_c_double]
    real(c_double), parameter :: gs(3) = [0.112701665379258_c_double, 0.5_c_double, &
         0.887298334620742_c_double]
    real(c_double), parameter :: gw(3) = [5.0_c_double / 18, 8.0_c_double / 18, 5.0_c_double / 18]
    type(psm_geometry_t) :: geometry
    type(psm_options_t) :: options
    type(psm_mesh_t) :: mesh
    real(c_double), allocatable :: xy(:, :), mass(:)
    integer(c_int32_t), allocatable :: tri(:, :), nb(:, :), ja(:)
    integer(c_int64_t), allocatable :: ia(:)
    real(c_double) :: n(6), dx(6), dy(6), p(2, 6), jac(2, 2), det, total, green, x(2), dxs(2)
    real(c_double) :: fa, fm, fb, ga, gm, gb
    integer :: ierr, order, t, q, a, b, k, s, bad, missing
    integer(c_int64_t) :: at

    call psm_read_json(trim(json), geometry, ierr)
    call expect(ierr == PSM_OK, 'psm_read_json')
    call psm_options_create(options, ierr)
    call psm_set_element_order(options, 2, ierr)
    call expect(ierr == PSM_OK, 'psm_set_element_order')
    call psm_get_element_order(options, order, ierr)
    call expect(order == 2, 'psm_get_element_order reads 2 back')
    call psm_set_renumber(options, PSM_RENUMBER_RCM, ierr)
    call expect(ierr == PSM_OK, 'psm_set_renumber')
    call psm_set_spacing_factor(options, factor, ierr)
    call psm_generate(geometry, options, mesh, ierr)
    call expect(ierr == PSM_OK, 'psm_generate')
    call psm_options_destroy(options)
    call psm_geometry_destroy(geometry)
    call psm_mesh_nodes(mesh, xy, ierr)
    call psm_mesh_triangles6(mesh, tri, ierr)
    call expect(ierr == PSM_OK, 'psm_mesh_triangles6')
    call psm_mesh_neighbors(mesh, nb, ierr)
    call psm_mesh_adjacency(mesh, ia, ja, ierr)
    call expect(ierr == PSM_OK, 'psm_mesh_adjacency')
    call expect(ia(1) == 1 .and. ia(size(ia)) == size(ja) + 1, 'ia is 1-based CSR')
    allocate (mass(size(ja)))
    mass = 0
    bad = 0
    missing = 0
    green = 0
    do t = 1, size(tri, 2)
       p = xy(:, tri(:, t))
       do q = 1, 6
          call shape(qx(q), qy(q), n, dx, dy)
          jac(:, 1) = matmul(p - spread(p(:, 1), 2, 6), dx)
          jac(:, 2) = matmul(p - spread(p(:, 1), 2, 6), dy)
          det = jac(1, 1) * jac(2, 2) - jac(1, 2) * jac(2, 1)
          if (.not. det > 0) bad = bad + 1
          do a = 1, 6
             do b = 1, 6
                at = find(ia, ja, tri(a, t), tri(b, t))
                if (at < 1) then
                   missing = missing + 1
                else
                   mass(at) = mass(at) + qw(q) * det * n(a) * n(b)
                end if
             end do
          end do
       end do
       ! Boundary sides: the side from corner k to k+1 faces corner k+2.
       do k = 1, 3
          if (nb(mod(k + 1, 3) + 1, t) /= PSM_NO_NEIGHBOR) cycle
          do s = 1, 3
             fa = (1 - gs(s)) * (1 - 2 * gs(s))
             fm = 4 * gs(s) * (1 - gs(s))
             fb = gs(s) * (2 * gs(s) - 1)
             ga = 4 * gs(s) - 3
             gm = 4 - 8 * gs(s)
             gb = 4 * gs(s) - 1
             x = fa * p(:, k) + fm * p(:, k + 3) + fb * p(:, mod(k, 3) + 1)
             dxs = ga * p(:, k) + gm * p(:, k + 3) + gb * p(:, mod(k, 3) + 1)
             green = green + 0.5_c_double * gw(s) * (x(1) * dxs(2) - x(2) * dxs(1))
          end do
       end do
    end do
    total = sum(mass)
    call psm_mesh_min_scaled_jacobian(mesh, 0, det, ierr)
    call expect(ierr == PSM_OK .and. det >= 0.2_c_double, 'min scaled Jacobian >= 0.2')
    call expect(bad == 0, 'det J > 0 at every quadrature point')
    call expect(missing == 0, 'every pair of an element''s nodes is in the pattern')
    call expect(abs(total - green) <= 1e-10_c_double * green, 'sum of M = area inside the boundary')
    error = abs(total - exact) / exact
    write (*, '(a, f5.2, a, i0, a, i0, a, f18.15, a, es10.3)') 'order2: spacing factor ', factor, ': ', &
         size(xy, 2), ' nodes, ', size(ja), ' pattern entries, sum of M ', total, ', area error ', error
    call psm_mesh_destroy(mesh)

  end subroutine run

  !> Position of column `column` in row `row` of the 1-based CSR (ia, ja), or 0.
  integer(c_int64_t) function find(ia, ja, row, column)
    integer(c_int64_t), intent(in) :: ia(:)
    integer(c_int32_t), intent(in) :: ja(:)
    integer(c_int32_t), intent(in) :: row, column
    integer(c_int64_t) :: lo, hi, mid
    lo = ia(row)
    hi = ia(row + 1)
    find = 0
    do while (lo < hi)
       mid = lo + (hi - lo) / 2
       if (ja(mid) < column) then
          lo = mid + 1
       else
          hi = mid
       end if
    end do
    if (lo < ia(row + 1)) then
       if (ja(lo) == column) find = lo
    end if
  end function find

  subroutine shape(x, y, n, dx, dy)
    real(c_double), intent(in) :: x, y
    real(c_double), intent(out) :: n(6), dx(6), dy(6)
    real(c_double) :: l
    l = 1 - x - y
    n = [l * (2 * l - 1), x * (2 * x - 1), y * (2 * y - 1), 4 * x * l, 4 * x * y, 4 * y * l]
    dx = [1 - 4 * l, 4 * x - 1, 0.0_c_double, 4 * (l - x), 4 * y, -4 * y]
    dy = [1 - 4 * l, 0.0_c_double, 4 * y - 1, -4 * x, 4 * x, 4 * (l - y)]
  end subroutine shape

  subroutine expect(condition, what)
    logical, intent(in) :: condition
    character(len=*), intent(in) :: what
    if (.not. condition) then
       write (*, '(3a)') 'FAILED: ', what, '; ' // psm_last_error()
       failures = failures + 1
    end if
  end subroutine expect
end program order2
