!> Fortran driver for the mesh quality: reads nested_three.json (first
!> argument), meshes it, checks psm_quality_summary_t has the C layout's size
!> (304 bytes), reads the whole-mesh and per-domain summaries and the
!> per-triangle arrays, and checks they agree: smallest angle and triangle
!> counts, histogram sums, positive Jacobians, and that an unknown domain is
!> refused with the summary left as it was. Stops with code 1 on any failure.
program quality
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t, c_sizeof
  use psmesh
  implicit none
  type(psm_geometry_t) :: geometry
  type(psm_options_t) :: options
  type(psm_mesh_t) :: mesh
  type(psm_quality_summary_t) :: whole, part
  character(len=4096) :: json
  real(c_double), allocatable :: min_angles(:), max_angles(:), ratios(:), jacobians(:)
  integer(c_int32_t), allocatable :: tdomains(:)
  integer(c_int64_t) :: triangles_in_domains
  integer :: ierr, failures, id

  failures = 0
  ! 2 int32, 8 int64 counts, 11 doubles, 2 x 3 percentiles, 12 int64 bins.
  call expect(c_sizeof(whole) == 304, 'c_sizeof(psm_quality_summary_t) is the C size, 304')
  call get_command_argument(1, json)
  call psm_read_json(trim(json), geometry, ierr)
  call expect(ierr == PSM_OK, 'psm_read_json')
  call psm_options_create(options, ierr)
  call expect(ierr == PSM_OK, 'psm_options_create')
  call psm_generate(geometry, options, mesh, ierr)
  call expect(ierr == PSM_OK, 'psm_generate')
  call psm_options_destroy(options)
  call psm_geometry_destroy(geometry)

  call psm_mesh_element_quality(mesh, min_angles, max_angles, ratios, jacobians, ierr)
  call expect(ierr == PSM_OK, 'psm_mesh_element_quality')
  call psm_mesh_domains(mesh, tdomains, ierr)
  call expect(ierr == PSM_OK, 'psm_mesh_domains')
  call psm_mesh_quality_summary(mesh, 0, whole, ierr)
  call expect(ierr == PSM_OK, 'psm_mesh_quality_summary (whole mesh)')
  if (failures /= 0) stop 1

  call expect(whole%domain == 0, 'whole mesh: domain 0')
  call expect(whole%triangles == size(min_angles), 'whole mesh: triangle count')
  call expect(all([size(max_angles), size(ratios), size(jacobians)] == size(min_angles)), &
       'element arrays: one value per triangle')
  call expect(whole%min_angle_deg == minval(min_angles), 'whole mesh: min angle of the elements')
  call expect(whole%max_angle_deg == maxval(max_angles), 'whole mesh: max angle of the elements')
  call expect(whole%min_radius_ratio == minval(ratios), 'whole mesh: min radius ratio')
  call expect(sum(whole%min_angle_histogram) == whole%triangles, 'whole mesh: histogram sum')
  call expect(all(jacobians > 0.0_c_double), 'every Jacobian > 0')
  call expect(abs(0.5_c_double * sum(jacobians) - 64.0_c_double) < 1.0e-9_c_double, &
       'half the Jacobians sum to the area, 64')
  call expect(abs(whole%total_area - 64.0_c_double) < 1.0e-9_c_double, 'whole mesh: total area 64')
  call expect(whole%tau > 0.0_c_double .and. whole%tau <= 1.0_c_double, 'whole mesh: tau in (0, 1]')

  triangles_in_domains = 0
  do id = 1, 3
     call psm_mesh_quality_summary(mesh, id, part, ierr)
     call expect(ierr == PSM_OK, 'psm_mesh_quality_summary (domain)')
     call expect(part%domain == id, 'domain summary: its id')
     call expect(part%triangles == count(tdomains == id), 'domain summary: triangle count')
     call expect(part%min_angle_deg == minval(min_angles, mask=tdomains == id), &
          'domain summary: min angle of its elements')
     call expect(sum(part%min_angle_histogram) == part%triangles, 'domain summary: histogram sum')
     triangles_in_domains = triangles_in_domains + part%triangles
  end do
  call expect(triangles_in_domains == whole%triangles, 'domain triangle counts sum to the whole')

  part = whole
  call psm_mesh_quality_summary(mesh, 4, part, ierr)
  call expect(ierr == PSM_INVALID_INDEX, 'unknown domain 4 refused')
  call expect(index(psm_last_error(), 'domain 4') > 0, 'the message names domain 4')
  call expect(part%triangles == whole%triangles .and. part%domain == 0, 'summary left as it was')

  call psm_mesh_destroy(mesh)
  if (failures /= 0) then
     write (*, '(a, i0, a)') 'quality: ', failures, ' checks failed'
     stop 1
  end if
  write (*, '(a, i0, a, f6.2, a, f6.3)') 'quality: ', whole%triangles, ' triangles, min angle ', &
       whole%min_angle_deg, ' deg, tau ', whole%tau
  write (*, '(a)') 'quality: all checks passed'

contains

  subroutine expect(condition, what)
    logical, intent(in) :: condition
    character(len=*), intent(in) :: what
    if (.not. condition) then
       write (*, '(3a)') 'FAILED: ', what, '; ' // psm_last_error()
       failures = failures + 1
    end if
  end subroutine expect
end program quality
