!> Fortran driver for psm_mesh_write: reads nested_three.json (first
!> argument), meshes it and writes a VTU, an MSH, a DISV with a given layer,
!> a Voronoi DISV, Triangle files (0-based) and an SVG into the scratch
!> directory (second argument); checks each file exists, that a DISV file
!> carries the layer elevations, that a missing directory gives PSM_IO with
!> the path and the reason in the message and leaves no file, and that an
!> unknown format or half a layer is refused. Stops with code 1 on any failure.
program write_mesh
  use, intrinsic :: iso_c_binding, only: c_double
  use psmesh
  implicit none
  type(psm_geometry_t) :: geometry
  type(psm_options_t) :: options
  type(psm_mesh_t) :: mesh
  character(len=4096) :: json, dir
  character(len=256) :: line
  character(len=:), allocatable :: message
  integer :: ierr, failures, unit, status
  logical :: exists, found

  failures = 0
  call get_command_argument(1, json)
  call get_command_argument(2, dir)
  call psm_read_json(trim(json), geometry, ierr)
  call expect(ierr == PSM_OK, 'psm_read_json')
  call psm_options_create(options, ierr)
  call expect(ierr == PSM_OK, 'psm_options_create')
  call psm_generate(geometry, options, mesh, ierr)
  call expect(ierr == PSM_OK, 'psm_generate')

  call psm_mesh_write(mesh, trim(dir) // '/f.vtu', PSM_FORMAT_BY_EXTENSION, ierr)
  call expect(ierr == PSM_OK .and. file_exists('f.vtu'), 'write f.vtu')
  call psm_mesh_write(mesh, trim(dir) // '/f.vtu', PSM_FORMAT_VTU, ierr, &
       vtu_encoding=PSM_VTU_BASE64, quality=.true.)
  call expect(ierr == PSM_OK .and. file_exists('f.vtu'), 'write f.vtu (base64, quality)')
  call psm_mesh_write(mesh, trim(dir) // '/bulk.vtu', PSM_FORMAT_VTU, ierr, boundary_lines=.false.)
  call expect(ierr == PSM_OK .and. file_exists('bulk.vtu'), 'write bulk.vtu (no boundary lines)')
  call psm_mesh_write(mesh, trim(dir) // '/f.msh', PSM_FORMAT_MSH22, ierr)
  call expect(ierr == PSM_OK .and. file_exists('f.msh'), 'write f.msh')
  call psm_mesh_write(mesh, trim(dir) // '/f.disv', PSM_FORMAT_DISV, ierr, &
       top=25.0_c_double, botm=-40.5_c_double)
  call expect(ierr == PSM_OK .and. file_exists('f.disv'), 'write f.disv')
  call psm_mesh_write(mesh, trim(dir) // '/dual.disv', PSM_FORMAT_DISV_VORONOI, ierr)
  call expect(ierr == PSM_OK .and. file_exists('dual.disv'), 'write dual.disv')
  call psm_mesh_write(mesh, trim(dir) // '/f.node', PSM_FORMAT_TRIANGLE, ierr, index_base=0)
  call expect(ierr == PSM_OK .and. file_exists('f.node') .and. file_exists('f.ele'), 'write f.node')
  call psm_mesh_write(mesh, trim(dir) // '/f.svg', PSM_FORMAT_SVG, ierr, svg_coloring=PSM_SVG_COLOR_QUALITY)
  call expect(ierr == PSM_OK .and. file_exists('f.svg'), 'write f.svg')

  ! The layer reached the file: "CONSTANT 25" then "CONSTANT -40.5".
  found = .false.
  open (newunit=unit, file=trim(dir) // '/f.disv', status='old', action='read', iostat=status)
  call expect(status == 0, 'open f.disv')
  do
     read (unit, '(a)', iostat=status) line
     if (status /= 0) exit
     if (index(line, 'CONSTANT -40.5') > 0) found = .true.
  end do
  close (unit)
  call expect(found, 'f.disv has BOTM CONSTANT -40.5')

  ! Three layers, domain 1 active only: NLAY 3 and an IDOMAIN array.
  call psm_mesh_write(mesh, trim(dir) // '/layers.disv', PSM_FORMAT_DISV_VORONOI, ierr, &
       top=0.0_c_double, layer_botm=[-10.0_c_double, -15.0_c_double, -25.0_c_double], &
       active_domains=[1])
  call expect(ierr == PSM_OK .and. file_exists('layers.disv'), 'write layers.disv')
  found = .false.
  exists = .false.
  open (newunit=unit, file=trim(dir) // '/layers.disv', status='old', action='read', iostat=status)
  call expect(status == 0, 'open layers.disv')
  do
     read (unit, '(a)', iostat=status) line
     if (status /= 0) exit
     if (index(line, 'NLAY 3') > 0) found = .true.
     if (index(line, 'IDOMAIN LAYERED') > 0) exists = .true.
  end do
  close (unit)
  call expect(found .and. exists, 'layers.disv has NLAY 3 and IDOMAIN LAYERED')
  ! Domain 1's own elevations: TOP and BOTM written per cell.
  call psm_mesh_write(mesh, trim(dir) // '/domains.disv', PSM_FORMAT_DISV, ierr, &
       top=0.0_c_double, layer_botm=[-10.0_c_double, -15.0_c_double, -25.0_c_double], &
       domain_ids=[1], domain_top=[2.5_c_double], &
       domain_botm=reshape([-8.0_c_double, -15.0_c_double, -30.0_c_double], [3, 1]))
  call expect(ierr == PSM_OK .and. file_exists('domains.disv'), 'write domains.disv')
  found = .false.
  open (newunit=unit, file=trim(dir) // '/domains.disv', status='old', action='read', iostat=status)
  call expect(status == 0, 'open domains.disv')
  do
     read (unit, '(a)', iostat=status) line
     if (status /= 0) exit
     if (index(line, ' 2.5 2.5 ') > 0) found = .true.
  end do
  close (unit)
  call expect(found, 'domains.disv has domain 1''s top 2.5 per cell')
  call psm_mesh_write(mesh, trim(dir) // '/h.disv', PSM_FORMAT_DISV, ierr, &
       top=0.0_c_double, layer_botm=[-10.0_c_double, -15.0_c_double, -25.0_c_double], &
       domain_ids=[1], domain_top=[-9.0_c_double], &
       domain_botm=reshape([-8.0_c_double, -15.0_c_double, -30.0_c_double], [3, 1]))
  call expect(ierr == PSM_INVALID_ARGUMENT .and. index(psm_last_error(), 'domain 1') > 0, &
       'a domain bottom above its top is refused, naming the domain')
  call psm_mesh_write(mesh, trim(dir) // '/h.disv', PSM_FORMAT_DISV, ierr, &
       top=0.0_c_double, layer_botm=[-10.0_c_double, -5.0_c_double])
  call expect(ierr == PSM_INVALID_ARGUMENT, 'a layer bottom above the one over it is refused')
  call psm_mesh_write(mesh, trim(dir) // '/h.disv', PSM_FORMAT_DISV, ierr, &
       top=0.0_c_double, active_domains=[77])
  call expect(ierr == PSM_INVALID_ARGUMENT, 'top without botm or layers is refused')
  call psm_mesh_write(mesh, trim(dir) // '/h.disv', PSM_FORMAT_DISV, ierr, active_domains=[77])
  call expect(ierr == PSM_INVALID_ARGUMENT, 'an active domain that is no domain is refused')
  call expect(.not. file_exists('h.disv'), 'nothing written for refused layers')

  ! Errors.
  call psm_mesh_write(mesh, trim(dir) // '/missing/f.vtu', PSM_FORMAT_VTU, ierr)
  message = psm_last_error()
  call expect(ierr == PSM_IO, 'a missing directory gives PSM_IO')
  call expect(index(message, 'missing/f.vtu') > 0, 'the message names the path: ' // message)
  call expect(index(message, 'No such file or directory') > 0, 'the message gives the reason: ' // message)
  inquire (file=trim(dir) // '/missing/f.vtu', exist=exists)
  call expect(.not. exists, 'no file in a missing directory')
  call psm_mesh_write(mesh, trim(dir) // '/f.vtu', 42, ierr)
  call expect(ierr == PSM_INVALID_ARGUMENT, 'format 42 is refused')
  call psm_mesh_write(mesh, trim(dir) // '/f.xyz', PSM_FORMAT_BY_EXTENSION, ierr)
  call expect(ierr == PSM_INVALID_ARGUMENT, 'extension .xyz is refused')
  call psm_mesh_write(mesh, trim(dir) // '/g.disv', PSM_FORMAT_DISV, ierr, top=1.0_c_double)
  call expect(ierr == PSM_INVALID_ARGUMENT, 'top without botm is refused')
  call psm_mesh_write(mesh, trim(dir) // '/g.disv', PSM_FORMAT_DISV, ierr, &
       top=0.0_c_double, botm=1.0_c_double)
  call expect(ierr == PSM_INVALID_ARGUMENT, 'botm above top is refused')
  call expect(.not. file_exists('g.disv'), 'nothing written for refused options')
  call psm_mesh_write(mesh, trim(dir) // '/g.svg', PSM_FORMAT_SVG, ierr, svg_coloring=7)
  call expect(ierr == PSM_INVALID_ARGUMENT, 'SVG colouring 7 is refused')

  call psm_mesh_destroy(mesh)
  call psm_options_destroy(options)
  call psm_geometry_destroy(geometry)
  if (failures /= 0) then
     write (*, '(i0, a)') failures, ' checks failed'
     stop 1
  end if
  write (*, '(a)') 'write: all checks passed'

contains

  logical function file_exists(name)
    character(len=*), intent(in) :: name
    inquire (file=trim(dir) // '/' // name, exist=file_exists)
  end function file_exists

  subroutine expect(condition, what)
    logical, intent(in) :: condition
    character(len=*), intent(in) :: what
    if (.not. condition) then
       write (*, '(3a)') 'FAILED: ', what, '; ' // psm_last_error()
       failures = failures + 1
    end if
  end subroutine expect
end program write_mesh
