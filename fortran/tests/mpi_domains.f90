!> Fortran MPI driver: the ranks mesh the domains of a multi-domain geometry
!> (its JSON file is the first argument) between them. The domain ids come
!> from the geometry (psm_geometry_domains), shared out round-robin over its
!> domain list: the k-th domain (from 1) goes to rank mod(k - 1, ranks).
!> Each rank meshes its own domains (psm_set_domains) and sends rank 0 each
!> domain's own mesh (psm_mesh_domain: node coordinates and local
!> triangles). Rank 0 meshes the whole model and checks every domain arrived
!> once and equals its part of the whole-model run, coordinates bitwise, and
!> that reading each domain of its whole-model mesh built each one once
!> (psm_mesh_domain_builds). Runs on any number of ranks; a rank left
!> without a domain meshes nothing. Rank 0 prints "mpi_domains: all checks
!> passed"; any failure on any rank stops with code 1.
program mpi_domains
  use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t
  use mpi_f08
  use psmesh
  implicit none
  type(psm_geometry_t) :: geometry
  type(psm_mesh_t) :: whole, mine
  type(psm_options_t) :: options
  character(len=4096) :: json
  real(c_double), allocatable :: xy(:, :), wxy(:, :)
  integer(c_int32_t), allocatable :: triangles(:, :), wtri(:, :), map(:)
  integer, allocatable :: all_ids(:), my_ids(:), arrived(:)
  integer :: rank, nranks, ierr, failures, total, id, k, source, counts(2), builds

  failures = 0
  call MPI_Init()
  call MPI_Comm_rank(MPI_COMM_WORLD, rank)
  call MPI_Comm_size(MPI_COMM_WORLD, nranks)
  if (command_argument_count() /= 1) then
     if (rank == 0) write (*, '(a)') 'usage: mpirun -np N mpi_domains path/to/geometry.json'
     call MPI_Abort(MPI_COMM_WORLD, 2)
  end if
  call get_command_argument(1, json)
  call psm_read_json(trim(json), geometry, ierr)
  call expect(ierr == PSM_OK, 'psm_read_json')
  call psm_geometry_domains(geometry, all_ids, ierr)
  call expect(ierr == PSM_OK, 'psm_geometry_domains')
  if (ierr /= PSM_OK) call MPI_Abort(MPI_COMM_WORLD, 1)
  call expect(size(all_ids) > 1, 'a multi-domain geometry')

  my_ids = pack(all_ids, [(mod(k - 1, nranks) == rank, k = 1, size(all_ids))])
  call psm_options_create(options, ierr)
  call expect(ierr == PSM_OK, 'psm_options_create')
  call psm_set_threads(options, 1, ierr)
  call expect(ierr == PSM_OK, 'psm_set_threads')
  if (size(my_ids) > 0) then
     call psm_set_domains(options, my_ids, ierr)
     call expect(ierr == PSM_OK, 'psm_set_domains')
     call psm_generate(geometry, options, mine, ierr)
     call expect(ierr == PSM_OK, 'psm_generate (own domains)')
  end if

  if (rank /= 0) then
     do k = 1, size(my_ids)
        call psm_mesh_domain(mine, my_ids(k), xy, triangles, map, ierr)
        call expect(ierr == PSM_OK, 'psm_mesh_domain')
        if (ierr /= PSM_OK) call MPI_Abort(MPI_COMM_WORLD, 1)
        counts = [size(xy, 2), size(triangles, 2)]
        call MPI_Send(counts, 2, MPI_INTEGER, 0, my_ids(k), MPI_COMM_WORLD)
        call MPI_Send(xy, 2 * counts(1), MPI_DOUBLE_PRECISION, 0, my_ids(k), MPI_COMM_WORLD)
        call MPI_Send(triangles, 3 * counts(2), MPI_INTEGER4, 0, my_ids(k), MPI_COMM_WORLD)
     end do
  else
     call psm_set_domains(options, [integer ::], ierr)
     call expect(ierr == PSM_OK, 'psm_set_domains (all)')
     call psm_generate(geometry, options, whole, ierr)
     call expect(ierr == PSM_OK, 'psm_generate (whole model)')
     allocate (arrived(size(all_ids)))
     arrived = 0
     do k = 1, size(all_ids)
        id = all_ids(k)
        source = mod(k - 1, nranks)
        if (source == 0) then
           call psm_mesh_domain(mine, id, xy, triangles, map, ierr)
           call expect(ierr == PSM_OK, 'psm_mesh_domain (rank 0)')
        else
           call MPI_Recv(counts, 2, MPI_INTEGER, source, id, MPI_COMM_WORLD, MPI_STATUS_IGNORE)
           if (allocated(xy)) deallocate (xy)
           if (allocated(triangles)) deallocate (triangles)
           allocate (xy(2, counts(1)), triangles(3, counts(2)))
           call MPI_Recv(xy, 2 * counts(1), MPI_DOUBLE_PRECISION, source, id, MPI_COMM_WORLD, &
                MPI_STATUS_IGNORE)
           call MPI_Recv(triangles, 3 * counts(2), MPI_INTEGER4, source, id, MPI_COMM_WORLD, &
                MPI_STATUS_IGNORE)
        end if
        arrived(k) = arrived(k) + 1
        call psm_mesh_domain(whole, id, wxy, wtri, map, ierr)
        call expect(ierr == PSM_OK, 'psm_mesh_domain (whole model)')
        call expect(same_bits(xy, wxy), 'domain nodes bitwise the whole-model run''s')
        call expect(all(shape(triangles) == shape(wtri)), 'domain triangle count')
        if (all(shape(triangles) == shape(wtri))) call expect(all(triangles == wtri), 'domain triangles')
     end do
     call expect(all(arrived == 1), 'every domain once')
     call psm_mesh_domain_builds(whole, builds, ierr)
     call expect(ierr == PSM_OK .and. builds == size(all_ids), 'one build per domain')
     write (*, '(a, i0, a, i0, a)') 'mpi_domains: rank 0 read ', size(all_ids), &
          ' domains of the whole model: ', builds, ' builds'
     call psm_mesh_destroy(whole)
  end if
  write (*, '(a, i0, a, i0, a)') 'mpi_domains: rank ', rank, ' meshed ', size(my_ids), ' domains'
  call psm_mesh_destroy(mine)
  call psm_options_destroy(options)
  call psm_geometry_destroy(geometry)

  call MPI_Allreduce(failures, total, 1, MPI_INTEGER, MPI_SUM, MPI_COMM_WORLD)
  call MPI_Finalize()
  if (total /= 0) then
     if (rank == 0) write (*, '(a, i0, a)') 'mpi_domains: ', total, ' checks failed'
     stop 1
  end if
  if (rank == 0) write (*, '(a)') 'mpi_domains: all checks passed'

contains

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
       write (*, '(a, i0, 3a)') 'FAILED on rank ', rank, ': ', what, '; ' // psm_last_error()
       failures = failures + 1
    end if
  end subroutine expect
end program mpi_domains
