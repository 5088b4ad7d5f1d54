!> Checkpoints (checkpoint.sphc): everything the next step reads, so that a
!> restart continues bit for bit. Written and read here for both front ends.
!>
!> Layout, in the machine's byte order:
!>   8 bytes    'SPHCHKPT'
!>   int32      format version (format_version)
!>   int64      payload bytes
!>   payload    int32 length + the writing version's text,
!>              int64 length + the settings as canonical key=value text,
!>              int32 step, n (particles stored), n_fluid (the fluid
!>              particles, first), n_series,
!>              float64 x, y, u, v, rho, p, mass, drho, ax, ay (n each),
!>              int32 owner (n: 0 for a fluid particle, else its solid's
!>              id), int32 wraps, wraps_y (n each: the periods
!>              each has crossed along x and y), float64 u_last, v_last (n_fluid: the fluid
!>              at the last snapshot, which steady_tol compares against),
!>              float64 the times of the n_series VTK files written so far,
!>              int64 length + the case's source (its file name),
!>              int32 n_records, n_fields, float64 the snapshot
!>              records so far (n_fields each: record_fields, then each
!>              per-solid measure's count and values; sph_record), int64
!>              length + the run's warnings (JSON strings), and the early
!>              warning's state: int32 decades, warned, float64 crossed(4),
!>              rate, int64 length + its message; int32 the Mach warning
!>              given (1) or not (0); int32 n_solids, float64 each solid's
!>              force (2 each) and torque at the step (kdk's forces come
!>              from the last step's evaluation, which a restart does not
!>              repeat), int32 the rows of forces.csv written so far
!>   int64      CRC-32 of the payload (zlib's), so a corrupted file is refused
!>
!> A restart continues the record from these: the summary holds every
!> snapshot from t = 0, and the files of the series are found beside the
!> checkpoint. The solids themselves are the case's (sph_solids): a
!> restart gives the state its case's solids.
module sph_checkpoint
  use sph_kinds, only: dp
  use sph_particles, only: state_t
  use sph_record, only: snapshot_record_t, record_fields, record_values, record_of
  use sph_stability, only: row_watch_t
  use sph_files, only: output_file_t, open_output, write_bytes, close_output
  use sph_case_input, only: read_file_text
  use sph_text, only: int_text
  use sph_refusals, only: refused_restart
  implicit none
  private
  public :: checkpoint_t, write_checkpoint, read_checkpoint, format_version

  character(len=*), parameter :: magic = 'SPHCHKPT'
  integer, parameter :: format_version = 6

  type :: checkpoint_t
    character(len=:), allocatable :: version   !< sphchannel version that wrote it
    character(len=:), allocatable :: text      !< the settings
    type(state_t) :: state
    real(dp), allocatable :: u_last(:), v_last(:)
    real(dp), allocatable :: series_times(:)
    character(len=:), allocatable :: source    !< the case file it was run from
    type(snapshot_record_t), allocatable :: records(:)   !< every snapshot so far
    character(len=:), allocatable :: warnings  !< JSON strings, comma-separated
    type(row_watch_t) :: watch
    logical :: mach_warned = .false.           !< the Mach watch has warned
    real(dp), allocatable :: forces(:, :), torques(:)   !< on each solid at the step
    integer :: force_rows = 0                  !< rows of forces.csv written so far
  end type checkpoint_t

contains

  subroutine write_checkpoint(path, version, checkpoint, ok, message)
    character(len=*), intent(in) :: path, version
    type(checkpoint_t), intent(in) :: checkpoint
    logical, intent(out) :: ok
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: file
    character(len=:), allocatable :: payload
    integer :: n, k, n_fields

    associate (state => checkpoint%state, watch => checkpoint%watch)
      n = size(state%x)
      payload = i4(len(version)) // version // text8(checkpoint%text) &
        // i4(state%step) // i4(n) // i4(state%n_fluid) &
        // i4(size(checkpoint%series_times)) &
        // r8(state%x) // r8(state%y) // r8(state%u) // r8(state%v) // r8(state%rho) &
        // r8(state%p) // r8(state%mass) // r8(state%drho) // r8(state%ax) &
        // r8(state%ay) // transfer(int(state%owner, 4), repeat(' ', 4 * n)) &
        // transfer(int(state%wraps, 4), repeat(' ', 4 * n)) &
        // transfer(int(state%wraps_y, 4), repeat(' ', 4 * n)) &
        // r8(checkpoint%u_last) // r8(checkpoint%v_last) // r8(checkpoint%series_times) &
        // text8(checkpoint%source)
      n_fields = record_fields
      if (size(checkpoint%records) > 0) n_fields = size(record_values(checkpoint%records(1)))
      payload = payload // i4(size(checkpoint%records)) // i4(n_fields)
      do k = 1, size(checkpoint%records)
        payload = payload // r8(record_values(checkpoint%records(k)))
      end do
      payload = payload // text8(checkpoint%warnings) // i4(watch%decades) &
        // i4(merge(1, 0, watch%warned)) // r8(watch%crossed) // r8([watch%rate])
      if (allocated(watch%message)) then
        payload = payload // text8(watch%message)
      else
        payload = payload // text8('')
      end if
      payload = payload // i4(merge(1, 0, checkpoint%mach_warned)) &
        // i4(size(checkpoint%torques)) // r8(reshape(checkpoint%forces, &
        [size(checkpoint%forces)])) // r8(checkpoint%torques) // i4(checkpoint%force_rows)
    end associate
    call open_output(file, path, .true.)
    call write_bytes(file, magic // i4(format_version) // i8(int(len(payload), 8)) &
      // payload // i8(crc32(payload)))
    call close_output(file, ok, message)
  end subroutine write_checkpoint

  !> Reads and verifies a checkpoint. status 0, or a refusal with a
  !> one-line message: missing or unreadable (refused_file), not a
  !> checkpoint, of a newer format, truncated or corrupted (refused_restart).
  subroutine read_checkpoint(path, checkpoint, status, message)
    character(len=*), intent(in) :: path
    type(checkpoint_t), intent(out) :: checkpoint
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=:), allocatable :: bytes, reason
    integer(8) :: payload_bytes, at, stored_crc
    integer :: version, n, n_fluid, n_series, length

    call read_file_text(path, bytes, status, reason)
    if (status /= 0) then
      message = 'checkpoint ' // path // ' cannot be read (' // reason // ')'
      return
    end if
    status = refused_restart
    if (len(bytes) < 20) then
      call refuse('is not a sphchannel checkpoint')
      return
    end if
    if (bytes(1:8) /= magic) then
      call refuse('is not a sphchannel checkpoint')
      return
    end if
    version = transfer(bytes(9:12), 1_4)
    if (version /= format_version) then
      call refuse('has format version ' // int_text(version) // '; this sphchannel reads' &
        // ' version ' // int_text(format_version) // ' (written by ' &
        // trim(merge('a newer sphchannel ', 'an older sphchannel', version > format_version)) &
        // ': run it with that version, or start again)')
      return
    end if
    payload_bytes = transfer(bytes(13:20), 1_8)
    if (payload_bytes < 0 .or. 20 + payload_bytes + 8 /= len(bytes)) then
      call refuse('is truncated or damaged (its length does not match its header)')
      return
    end if
    stored_crc = transfer(bytes(21 + payload_bytes:28 + payload_bytes), 1_8)
    if (stored_crc /= crc32(bytes(21:20 + payload_bytes))) then
      call refuse('is corrupted (its checksum does not match)')
      return
    end if
    at = 21
    length = get_i4()
    checkpoint%version = take(int(length, 8))
    checkpoint%text = take(get_i8())
    associate (s => checkpoint%state)
      s%step = get_i4()
      n = get_i4()
      n_fluid = get_i4()
      n_series = get_i4()
      if (n < 0 .or. n_fluid < 0 .or. n_series < 0 .or. n_fluid > n .or. &
          at - 1 + (10_8 * 8 + 12) * n + 16_8 * n_fluid + 8_8 * n_series &
          > 20 + payload_bytes) then
        call refuse('is damaged (its particle counts do not match its length)')
        return
      end if
      s%x = get_r8(n); s%y = get_r8(n); s%u = get_r8(n); s%v = get_r8(n)
      s%rho = get_r8(n); s%p = get_r8(n); s%mass = get_r8(n); s%drho = get_r8(n)
      s%ax = get_r8(n); s%ay = get_r8(n)
      s%owner = transfer(take(4_8 * n), [1_4], n)
      s%n_fluid = n_fluid
      if (any(s%owner(:n_fluid) /= 0) .or. any(s%owner(n_fluid + 1:) < 1)) then
        call refuse('is damaged (its particles'' owners do not match its fluid count)')
        return
      end if
      s%wraps = transfer(take(4_8 * n), [1_4], n)
      s%wraps_y = transfer(take(4_8 * n), [1_4], n)
    end associate
    checkpoint%u_last = get_r8(n_fluid)
    checkpoint%v_last = get_r8(n_fluid)
    checkpoint%series_times = get_r8(n_series)
    if (.not. get_text(checkpoint%source)) return
    if (.not. get_records()) return
    if (.not. get_text(checkpoint%warnings)) return
    associate (watch => checkpoint%watch)
      if (at + 8 + 32 - 1 > 20 + payload_bytes) then
        call refuse('is damaged (it ends inside the early warning''s state)')
        return
      end if
      watch%decades = get_i4()
      watch%warned = get_i4() == 1
      watch%crossed = get_r8(4)
      watch%rate = transfer(take(8_8), 1.0_dp)
      if (.not. get_text(watch%message)) return
    end associate
    if (at + 4 - 1 > 20 + payload_bytes) then
      call refuse('is damaged (it ends before the Mach watch''s state)')
      return
    end if
    checkpoint%mach_warned = get_i4() == 1
    if (.not. get_forces()) return
    if (at /= 21 + payload_bytes) then
      call refuse('is damaged (its parts do not add up to its length)')
      return
    end if
    status = 0
    message = ''

  contains

    !> A length-prefixed text; false (and refused) if it runs past the end.
    logical function get_text(text) result(ok)
      character(len=:), allocatable, intent(out) :: text
      integer(8) :: length
      ok = at + 8 - 1 <= 20 + payload_bytes
      if (ok) then
        length = get_i8()
        ok = length >= 0 .and. at + length - 1 <= 20 + payload_bytes
      end if
      if (.not. ok) then
        call refuse('is damaged (a text in it runs past its end)')
        return
      end if
      text = take(length)
    end function get_text

    logical function get_records() result(ok)
      integer :: n_records, n_fields, k
      ok = at + 8 - 1 <= 20 + payload_bytes
      if (ok) then
        n_records = get_i4()
        n_fields = get_i4()
        ok = n_records >= 0 .and. n_fields >= record_fields .and. &
          at - 1 + 8_8 * n_fields * n_records <= 20 + payload_bytes
      end if
      if (ok) then
        allocate (checkpoint%records(n_records))
        do k = 1, n_records
          call record_of(get_r8(n_fields), checkpoint%records(k), ok)
          if (.not. ok) exit
        end do
      end if
      if (.not. ok) call refuse('is damaged (its snapshot records do not match its length)')
    end function get_records

    !> The solids' forces and torques, and the rows of forces.csv.
    logical function get_forces() result(ok)
      integer :: n_solids
      ok = at + 4 - 1 <= 20 + payload_bytes
      if (ok) then
        n_solids = get_i4()
        ok = n_solids >= 0 .and. at - 1 + 24_8 * n_solids + 4 <= 20 + payload_bytes
      end if
      if (.not. ok) then
        call refuse('is damaged (it ends inside the solids'' forces)')
        return
      end if
      checkpoint%forces = reshape(get_r8(2 * n_solids), [2, n_solids])
      checkpoint%torques = get_r8(n_solids)
      checkpoint%force_rows = get_i4()
    end function get_forces

    subroutine refuse(what)
      character(len=*), intent(in) :: what
      status = refused_restart
      message = 'checkpoint ' // path // ' ' // what
    end subroutine refuse

    function take(count) result(piece)
      integer(8), intent(in) :: count
      character(len=:), allocatable :: piece
      piece = bytes(at:at + count - 1)
      at = at + count
    end function take

    integer function get_i4()
      get_i4 = transfer(take(4_8), 1_4)
    end function get_i4

    integer(8) function get_i8()
      get_i8 = transfer(take(8_8), 1_8)
    end function get_i8

    function get_r8(count) result(values)
      integer, intent(in) :: count
      real(dp), allocatable :: values(:)
      allocate (values(count))
      if (count > 0) values = transfer(take(8_8 * count), 1.0_dp, count)
    end function get_r8

  end subroutine read_checkpoint

  function i4(value) result(bytes)
    integer, intent(in) :: value
    character(len=4) :: bytes
    bytes = transfer(int(value, 4), bytes)
  end function i4

  !> A text with its int64 length before it.
  function text8(text) result(bytes)
    character(len=*), intent(in) :: text
    character(len=:), allocatable :: bytes
    bytes = i8(int(len(text), 8)) // text
  end function text8

  function i8(value) result(bytes)
    integer(8), intent(in) :: value
    character(len=8) :: bytes
    bytes = transfer(value, bytes)
  end function i8

  function r8(values) result(bytes)
    real(dp), intent(in) :: values(:)
    character(len=8 * size(values)) :: bytes
    if (size(values) > 0) bytes = transfer(values, bytes)
  end function r8

  !> CRC-32 as zlib computes it (reflected polynomial 0xEDB88320).
  integer(8) function crc32(bytes) result(crc)
    character(len=*), intent(in) :: bytes
    integer(8), save :: table(0:255)
    logical, save :: ready = .false.
    integer(8) :: c
    integer :: k, bit

    if (.not. ready) then
      do k = 0, 255
        c = k
        do bit = 1, 8
          if (iand(c, 1_8) /= 0) then
            c = ieor(3988292384_8, shiftr(c, 1))
          else
            c = shiftr(c, 1)
          end if
        end do
        table(k) = c
      end do
      ready = .true.
    end if
    crc = 4294967295_8
    do k = 1, len(bytes)
      crc = ieor(table(iand(ieor(crc, int(iachar(bytes(k:k)), 8)), 255_8)), shiftr(crc, 8))
    end do
    crc = ieor(crc, 4294967295_8)
  end function crc32

end module sph_checkpoint
