!> Fortran driver for threads, domain subsets and per-domain meshes: reads
!> nine_domains.json (first argument), meshes it whole with 1 and with 2
!> threads and checks the node coordinates and triangles are bitwise the
!> same; reads back the threads and the domain list; then meshes each domain
!> alone (psm_set_domains with its one id) and checks psm_mesh_domain gives
!> bitwise the whole-model run's mesh of that domain, that the node map of
!> the whole-model run leads back to its nodes, and that an unknown domain
!> is refused. The two-thread runs build every domain's own mesh at once
!> (psm_set_domain_meshes_eager), the one-thread run on first use: one
!> build per domain either way (psm_mesh_domain_builds). Stops with code 1
!> on any failure.
program domains
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t
  use psmesh
  implicit none
  type(psm_geometry_t) :: geometry
  type(psm_mesh_t) :: one, two, alone
  character(len=4096) :: json
  real(c_double), allocatable :: xy1(:, :), xy2(:, :), wxy(:, :), axy(:, :)
  integer(c_int32_t), allocatable :: tri1(:, :), tri2(:, :), wtri(:, :), atri(:, :)
  integer(c_int32_t), allocatable :: wmap(:), amap(:), tdomains(:)
  integer :: ierr, failures, id, l, builds

  failures = 0
  call get_command_argument(1, json)
  call psm_read_json(trim(json), geometry, ierr)
  call expect(ierr == PSM_OK, 'psm_read_json')

  call mesh_with(1, [integer ::], one)
  call mesh_with(2, [integer ::], two)
  call psm_mesh_nodes(one, xy1, ierr)
  call expect(ierr == PSM_OK, 'nodes, 1 thread')
  call psm_mesh_nodes(two, xy2, ierr)
  call expect(ierr == PSM_OK, 'nodes, 2 threads')
  call psm_mesh_triangles(one, tri1, ierr)
  call expect(ierr == PSM_OK, 'triangles, 1 thread')
  call psm_mesh_triangles(two, tri2, ierr)
  call expect(ierr == PSM_OK, 'triangles, 2 threads')
  call psm_mesh_domains(one, tdomains, ierr)
  call expect(ierr == PSM_OK, 'triangle domains')
  call expect(same_bits(xy1, xy2), '1 and 2 threads: node coordinates bitwise the same')
  call expect(all(shape(tri1) == shape(tri2)), '1 and 2 threads: triangle count')
  if (all(shape(tri1) == shape(tri2))) call expect(all(tri1 == tri2), '1 and 2 threads: triangles')

  call psm_mesh_domain(one, 42, wxy, wtri, wmap, ierr)
  call expect(ierr == PSM_INVALID_INDEX, 'unknown domain 42 refused')
  call expect(index(psm_last_error(), 'domain 42') > 0, 'the message names domain 42')
  call expect(.not. allocated(wxy), 'no arrays for an unknown domain')

  do id = 1, 9
     call mesh_with(2, [id], alone)
     call psm_mesh_domain(alone, id, axy, atri, amap, ierr)
     call expect(ierr == PSM_OK, 'psm_mesh_domain (alone)')
     call psm_mesh_domain(one, id, wxy, wtri, wmap, ierr)
     call expect(ierr == PSM_OK, 'psm_mesh_domain (whole)')
     if (allocated(axy) .and. allocated(wxy)) then
        call expect(same_bits(axy, wxy), 'domain alone: node coordinates bitwise the whole run''s')
        call expect(all(shape(atri) == shape(wtri)), 'domain alone: triangle count')
        if (all(shape(atri) == shape(wtri))) call expect(all(atri == wtri), 'domain alone: triangles')
        call expect(size(wtri, 2) == count(tdomains == id), 'triangle count of the domain')
        call expect(minval(wtri) == 1 .and. maxval(wtri) == size(wxy, 2), 'local 1-based triangles')
        do l = 1, size(wmap)
           call expect(same_bits(wxy(:, l:l), xy1(:, wmap(l):wmap(l))), 'node map leads back')
        end do
     end if
     call psm_mesh_destroy(alone)
  end do
  ! each domain of the one-thread mesh read once through psm_mesh_domain's
  ! five getters: one build each
  call psm_mesh_domain_builds(one, builds, ierr)
  call expect(ierr == PSM_OK .and. builds == 9, 'one build per domain (lazy)')

  call psm_mesh_destroy(one)
  call psm_mesh_destroy(two)
  call psm_geometry_destroy(geometry)
  if (failures /= 0) then
     write (*, '(a, i0, a)') 'domains: ', failures, ' checks failed'
     stop 1
  end if
  write (*, '(a)') 'domains: all checks passed'

contains

  !> Meshes the geometry with `threads` workers and the domain list `ids`.
  subroutine mesh_with(threads, ids, mesh)
    integer, intent(in) :: threads, ids(:)
    type(psm_mesh_t), intent(out) :: mesh
    type(psm_options_t) :: options
    integer :: back, builds
    integer, allocatable :: ids_back(:)
    logical :: eager
    call psm_options_create(options, ierr)
    call expect(ierr == PSM_OK, 'psm_options_create')
    call psm_set_threads(options, threads, ierr)
    call expect(ierr == PSM_OK, 'psm_set_threads')
    call psm_get_threads(options, back, ierr)
    call expect(ierr == PSM_OK .and. back == threads, 'psm_get_threads')
    call psm_set_threads(options, -1, ierr)
    call expect(ierr == PSM_INVALID_ARGUMENT, 'psm_set_threads(-1) refused')
    call psm_set_domains(options, ids, ierr)
    call expect(ierr == PSM_OK, 'psm_set_domains')
    call psm_get_domains(options, ids_back, ierr)
    call expect(ierr == PSM_OK, 'psm_get_domains')
    if (allocated(ids_back)) then
       call expect(size(ids_back) == size(ids), 'domain count read back')
       if (size(ids_back) == size(ids)) call expect(all(ids_back == ids), 'domains read back')
    end if
    call psm_set_domain_meshes_eager(options, threads == 2, ierr)
    call expect(ierr == PSM_OK, 'psm_set_domain_meshes_eager')
    call psm_get_domain_meshes_eager(options, eager, ierr)
    call expect(ierr == PSM_OK .and. (eager .eqv. threads == 2), 'psm_get_domain_meshes_eager')
    call psm_generate(geometry, options, mesh, ierr)
    call expect(ierr == PSM_OK, 'psm_generate')
    call psm_mesh_domain_builds(mesh, builds, ierr)
    if (eager) then
       ! every domain of the mesh: all nine, or the one meshed alone
       call expect(ierr == PSM_OK .and. builds == merge(9, size(ids), size(ids) == 0), &
            'eager: every domain built at psm_generate')
    else
       call expect(ierr == PSM_OK .and. builds == 0, 'lazy: nothing built before a query')
    end if
    call psm_options_destroy(options)
  end subroutine mesh_with

  !> Whether two coordinate arrays have the same shape and bit patterns.
  logical function same_bits(a, b)
    real(c_double), intent(in) :: a(:, :), b(:, :)
    same_bits = all(shape(a) == shape(b))
    if (same_bits) same_bits = all(transfer(a, 0_c_int64_t, size(a)) == transfer(b, 0_c_int64_t, size(b)))
  end function same_bits

  subroutine expect(condition, what)
    logical, intent(in) :: condition
    character(len=*), intent(in) :: what
    if (.not. condition) then
       write (*, '(3a)') 'FAILED: ', what, '; ' // psm_last_error()
       failures = failures + 1
    end if
  end subroutine expect
end program domains
