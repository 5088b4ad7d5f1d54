!> The fluid packed around fitted bodies at the start of a run
!> (sph_packing), and the store of packings that lets the same geometry
!> skip it the next time (docs/guide/bodies.md, "Fitted particles").
!>
!> A packing depends on the particles it starts from and on how it packs:
!> its key is a 64-bit hash (two 32-bit FNV-1a) of every particle's place
!> and volume before it, the kernel, h, the support, the cell and the
!> bodies' shapes, and of this build's version and commit. So a sweep over
!> anything else (the force, the viscosity, the sound speed, the time
!> step) packs once, and a build that packs otherwise never reads another
!> build's packings. A build with uncommitted changes (its packing code may
!> be what changed) uses a store only where SPHCHANNEL_PACKINGS names one.
!>
!> The store is the folder SPHCHANNEL_PACKINGS names ('off': none), else
!> $XDG_CACHE_HOME/sphchannel/packings, else ~/.cache/sphchannel/packings;
!> a packing is the file <key>.pack there (the fluid's places, with what
!> the packing did), written under a name of its own process and renamed
!> onto the key, so that the workers of a sweep on one machine may write
!> the same packing at once. Workers on other machines (Dask) pack for
!> themselves unless the folder is shared. A stored file that does not
!> read back whole, or holds other counts, is packed again.
module sph_packing_store
  use iso_fortran_env, only: int8, int64
  use iso_c_binding, only: c_int
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: body_particles_fitted
  use sph_particles, only: state_t
  use sph_packing, only: pack_fluid, packing_t
  use sph_solids, only: first_body
  use sph_shapes, only: shape_t
  use sph_build_info, only: build_version, build_commit
  use sph_files, only: make_folders, file_exists, rename_file, remove_file
  use sph_text, only: int_text, number_text
  implicit none
  private
  public :: pack_around_bodies, packing_store_folder, packing_text

  character(len=*), parameter :: magic = 'sphchannel packing 2'

  interface
    integer(c_int) function c_getpid() bind(c, name='getpid')
      import :: c_int
    end function c_getpid
  end interface

contains

  !> Packs the fluid of a fresh state with fitted bodies, or takes the
  !> stored packing of the same start.
  subroutine pack_around_bodies(case, state)
    type(case_t), intent(in) :: case
    type(state_t), intent(inout) :: state
    character(len=:), allocatable :: folder, path
    type(shape_t), allocatable :: bodies(:)
    integer :: k, nf

    if (case%body_particles_kind /= body_particles_fitted .or. case%n_bodies == 0) return
    nf = state%n_fluid
    bodies = [(state%solids(k)%shape, k = first_body(case), size(state%solids))]
    folder = packing_store_folder()
    path = ''
    if (len(folder) > 0) path = folder // '/' // packing_key(case, state, bodies) // '.pack'
    ! The packed places are the start: no periods crossed, stored or not.
    state%wraps(:nf) = 0
    state%wraps_y(:nf) = 0
    if (len(path) > 0) then
      if (read_packing(path, nf, state%x, state%y, state%packing)) return
    end if
    call pack_fluid(case, state%x, state%y, nf, state%mass / case%rho0, bodies, state%packing)
    if (len(path) > 0) call write_packing(folder, path, nf, state%x, state%y, state%packing)
  end subroutine pack_around_bodies

  !> The store's folder ('' for none: SPHCHANNEL_PACKINGS = 'off'; or, with
  !> SPHCHANNEL_PACKINGS unset, no home or a build with uncommitted changes).
  function packing_store_folder() result(folder)
    character(len=:), allocatable :: folder
    folder = environment('SPHCHANNEL_PACKINGS')
    if (folder == 'off') then
      folder = ''
      return
    end if
    if (len(folder) > 0) return
    if (index(build_commit, 'dirty') > 0 .or. build_commit == 'unknown') return
    folder = environment('XDG_CACHE_HOME')
    if (len(folder) == 0) then
      folder = environment('HOME')
      if (len(folder) == 0) return
      folder = folder // '/.cache'
    end if
    folder = folder // '/sphchannel/packings'
  end function packing_store_folder

  function environment(name) result(value)
    character(len=*), intent(in) :: name
    character(len=:), allocatable :: value
    integer :: length, status
    call get_environment_variable(name, length=length, status=status)
    if (status /= 0 .or. length == 0) then
      value = ''
      return
    end if
    allocate (character(len=length) :: value)
    call get_environment_variable(name, value)
  end function environment

  !> The hash of everything the packing starts from and does (module header).
  function packing_key(case, state, bodies) result(key)
    type(case_t), intent(in) :: case
    type(state_t), intent(in) :: state
    type(shape_t), intent(in) :: bodies(:)
    character(len=16) :: key
    integer(int64) :: low, high
    integer :: k

    low = 2166136261_int64
    high = 84696351_int64
    call add_bytes(transfer(state%x, [0_int8]))
    call add_bytes(transfer(state%y, [0_int8]))
    call add_bytes(transfer(state%mass / case%rho0, [0_int8]))
    call add_bytes(transfer([real(case%kernel_id, dp), case%h, case%cutoff, case%dx, &
      case%period, case%height, merge(1.0_dp, 0.0_dp, case%periodic_y)], [0_int8]))
    do k = 1, size(bodies)
      call add_bytes(transfer([real(bodies(k)%kind, dp), bodies(k)%x_ref, bodies(k)%y_ref, &
        bodies(k)%radius, bodies(k)%semi_x, bodies(k)%semi_y, bodies(k)%corner, &
        bodies(k)%angle], [0_int8]))
      if (allocated(bodies(k)%vertex_x)) then
        call add_bytes(transfer(bodies(k)%vertex_x, [0_int8]))
        call add_bytes(transfer(bodies(k)%vertex_y, [0_int8]))
      end if
    end do
    call add_bytes(transfer(build_version // ' ' // build_commit, [0_int8]))
    write (key, '(2z8.8)') low, high

  contains

    !> FNV-1a, 32 bits each, in 64-bit arithmetic (no overflow: the hash
    !> stays below 2^32 and the prime below 2^25).
    subroutine add_bytes(bytes)
      integer(int8), intent(in) :: bytes(:)
      integer :: i
      integer(int64), parameter :: prime = 16777619_int64, mask = 4294967295_int64
      do i = 1, size(bytes)
        low = iand(ieor(low, iand(int(bytes(i), int64), 255_int64)) * prime, mask)
        high = iand(ieor(high, iand(int(bytes(i), int64) + 101_int64, 255_int64)) * prime, mask)
      end do
    end subroutine add_bytes

  end function packing_key

  !> The stored packing at path, if it reads back whole with these counts.
  logical function read_packing(path, nf, x, y, packing) result(found)
    character(len=*), intent(in) :: path
    integer, intent(in) :: nf
    real(dp), intent(inout) :: x(:), y(:)
    type(packing_t), intent(inout) :: packing
    character(len=len(magic)) :: head
    integer :: unit, ios, n, iterations
    real(dp) :: numbers(5)
    real(dp), allocatable :: px(:), py(:)

    found = .false.
    if (.not. file_exists(path)) return
    open (newunit=unit, file=path, access='stream', form='unformatted', status='old', &
      action='read', iostat=ios)
    if (ios /= 0) return
    read (unit, iostat=ios) head, n, iterations, numbers
    if (ios == 0 .and. head == magic .and. n == nf) then
      allocate (px(nf), py(nf))
      read (unit, iostat=ios) px, py
      if (ios == 0) then
        x(:nf) = px
        y(:nf) = py
        packing%done = .true.
        packing%stored = .true.
        packing%iterations = iterations
        packing%residual_start = numbers(1)
        packing%residual = numbers(2)
        packing%largest_step = numbers(3)
        packing%seconds = numbers(4)
        packing%density_deviation = numbers(5)
        found = .true.
      end if
    end if
    close (unit)
  end function read_packing

  !> Writes the packing under this process's own name and renames it onto
  !> the key; a store that cannot be written is no error (the run goes on).
  subroutine write_packing(folder, path, nf, x, y, packing)
    character(len=*), intent(in) :: folder, path
    integer, intent(in) :: nf
    real(dp), intent(in) :: x(:), y(:)
    type(packing_t), intent(in) :: packing
    character(len=:), allocatable :: part, message
    integer :: unit, ios, status
    logical :: ok

    call make_folders(folder, status, message)
    if (status /= 0) return
    part = path // '.' // int_text(int(c_getpid())) // '.part'
    open (newunit=unit, file=part, access='stream', form='unformatted', status='replace', &
      action='write', iostat=ios)
    if (ios /= 0) return
    write (unit, iostat=ios) magic, nf, packing%iterations, [packing%residual_start, &
      packing%residual, packing%largest_step, packing%seconds, packing%density_deviation], &
      x(:nf), y(:nf)
    close (unit)
    ok = ios == 0
    if (ok) call rename_file(part, path, ok)
    if (.not. ok) call remove_file(part)
  end subroutine write_packing

  !> The packing's words at the end of the run's timing line ('' for none).
  function packing_text(packing) result(text)
    type(packing_t), intent(in) :: packing
    character(len=:), allocatable :: text
    text = ''
    if (.not. packing%done) return
    text = '; the fluid packed around the bodies in ' // number_text(packing%seconds) // ' s, ' &
      // int_text(packing%iterations) // ' iterations, residual ' &
      // number_text(packing%residual_start) // ' -> ' // number_text(packing%residual) &
      // ', density within ' // number_text(packing%density_deviation)
    if (packing%stored) text = text // ' (a stored packing, read from ' &
      // packing_store_folder() // ')'
  end function packing_text

end module sph_packing_store
