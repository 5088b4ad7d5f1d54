!> Files and folders, without a shell: folders are made with mkdir(2), files
!> are written under a temporary name (`name.part`) and renamed onto their
!> own name only once every write and the close have succeeded, so a full
!> disk or a crash never leaves a half-written file under the final name.
module sph_files
  use, intrinsic :: iso_c_binding, only: c_int, c_char, c_null_char, c_ptr, &
    c_f_pointer, c_associated
  use sph_kinds, only: dp
  use sph_text, only: int_text, long_text
  use sph_refusals, only: refused_output
  implicit none
  private
  public :: output_file_t, open_output, write_line, write_bytes, write_values, &
    close_output, discard_output, make_folders, remove_file, file_exists, copy_lines, &
    folder_of, same_path, rename_file

  !> Raw values into a binary file (native byte order).
  interface write_values
    module procedure write_reals, write_int64s, write_int32s, write_int8s
  end interface write_values

  !> A file being written: every write checks its status; the first failure
  !> is kept in `message` and later writes are skipped. The bytes written
  !> are counted and checked against the file's size once it is closed:
  !> gfortran's formatted writes can lose data to a full disk without an
  !> error status.
  type :: output_file_t
    integer :: unit = -1
    character(len=:), allocatable :: path, part
    logical :: ok = .false.
    logical :: binary = .false.
    character(len=:), allocatable :: message
    integer(8) :: bytes = 0
  end type output_file_t

  interface
    integer(c_int) function c_mkdir(path, mode) bind(c, name='mkdir')
      import :: c_int, c_char
      character(kind=c_char), intent(in) :: path(*)
      integer(c_int), value :: mode
    end function c_mkdir
    integer(c_int) function c_rename(old, new) bind(c, name='rename')
      import :: c_int, c_char
      character(kind=c_char), intent(in) :: old(*), new(*)
    end function c_rename
    integer(c_int) function c_unlink(path) bind(c, name='unlink')
      import :: c_int, c_char
      character(kind=c_char), intent(in) :: path(*)
    end function c_unlink
    type(c_ptr) function c_realpath(path, resolved) bind(c, name='realpath')
      import :: c_ptr, c_char
      character(kind=c_char), intent(in) :: path(*)
      character(kind=c_char), intent(out) :: resolved(*)
    end function c_realpath
    type(c_ptr) function c_errno_location() bind(c, name='__errno_location')
      import :: c_ptr
    end function c_errno_location
    type(c_ptr) function c_strerror(code) bind(c, name='strerror')
      import :: c_ptr, c_int
      integer(c_int), value :: code
    end function c_strerror
  end interface

  integer(c_int), parameter :: errno_exists = 17

contains

  !> Opens `path`.part for writing: binary (VTK, checkpoints) or text
  !> (formatted stream: lines of any length).
  subroutine open_output(file, path, binary)
    type(output_file_t), intent(out) :: file
    character(len=*), intent(in) :: path
    logical, intent(in) :: binary
    integer :: ios
    character(len=512) :: iomsg

    file%path = path
    file%part = path // '.part'
    file%message = ''
    file%bytes = 0
    file%binary = binary
    if (binary) then
      open (newunit=file%unit, file=file%part, status='replace', action='write', &
        access='stream', form='unformatted', iostat=ios, iomsg=iomsg)
    else
      open (newunit=file%unit, file=file%part, status='replace', action='write', &
        access='stream', form='formatted', iostat=ios, iomsg=iomsg)
    end if
    file%ok = ios == 0
    if (.not. file%ok) then
      file%message = path // ' cannot be written (' // trim(iomsg) // ')'
      file%unit = -1
    end if
  end subroutine open_output

  subroutine write_line(file, text)
    type(output_file_t), intent(inout) :: file
    character(len=*), intent(in) :: text
    integer :: ios
    character(len=512) :: iomsg
    if (.not. file%ok) return
    write (file%unit, '(a)', iostat=ios, iomsg=iomsg) text
    file%bytes = file%bytes + len(text) + 1
    call note_failure(file, ios, iomsg)
  end subroutine write_line

  !> Raw bytes (in a text file, text as it is, newlines included).
  subroutine write_bytes(file, bytes)
    type(output_file_t), intent(inout) :: file
    character(len=*), intent(in) :: bytes
    integer :: ios
    character(len=512) :: iomsg
    if (.not. file%ok .or. len(bytes) == 0) return
    if (file%binary) then
      write (file%unit, iostat=ios, iomsg=iomsg) bytes
    else if (bytes(len(bytes):) == achar(10)) then
      ! Its last newline as the end of a record: a text file whose last
      ! write did not advance gets one more at its close.
      write (file%unit, '(a)', iostat=ios, iomsg=iomsg) bytes(:len(bytes) - 1)
    else
      write (file%unit, '(a)', advance='no', iostat=ios, iomsg=iomsg) bytes
    end if
    file%bytes = file%bytes + len(bytes)
    call note_failure(file, ios, iomsg)
  end subroutine write_bytes

  subroutine write_reals(file, values)
    type(output_file_t), intent(inout) :: file
    real(dp), intent(in) :: values(:)
    integer :: ios
    character(len=512) :: iomsg
    if (.not. file%ok) return
    write (file%unit, iostat=ios, iomsg=iomsg) values
    file%bytes = file%bytes + 8_8 * size(values)
    call note_failure(file, ios, iomsg)
  end subroutine write_reals

  subroutine write_int64s(file, values)
    type(output_file_t), intent(inout) :: file
    integer(8), intent(in) :: values(:)
    integer :: ios
    character(len=512) :: iomsg
    if (.not. file%ok) return
    write (file%unit, iostat=ios, iomsg=iomsg) values
    file%bytes = file%bytes + 8_8 * size(values)
    call note_failure(file, ios, iomsg)
  end subroutine write_int64s

  subroutine write_int32s(file, values)
    type(output_file_t), intent(inout) :: file
    integer(4), intent(in) :: values(:)
    integer :: ios
    character(len=512) :: iomsg
    if (.not. file%ok) return
    write (file%unit, iostat=ios, iomsg=iomsg) values
    file%bytes = file%bytes + 4_8 * size(values)
    call note_failure(file, ios, iomsg)
  end subroutine write_int32s

  subroutine write_int8s(file, values)
    type(output_file_t), intent(inout) :: file
    integer(1), intent(in) :: values(:)
    integer :: ios
    character(len=512) :: iomsg
    if (.not. file%ok) return
    write (file%unit, iostat=ios, iomsg=iomsg) values
    file%bytes = file%bytes + 1_8 * size(values)
    call note_failure(file, ios, iomsg)
  end subroutine write_int8s

  !> Closes the file and, if everything was written, renames it onto its
  !> name. ok and message say how it went; on failure no file is left.
  subroutine close_output(file, ok, message)
    type(output_file_t), intent(inout) :: file
    logical, intent(out) :: ok
    character(len=:), allocatable, intent(out) :: message
    integer :: ios
    integer(8) :: size_on_disk
    character(len=512) :: iomsg

    if (file%unit /= -1) then
      iomsg = ''
      close (file%unit, iostat=ios, iomsg=iomsg)
      file%unit = -1
      call note_failure(file, ios, iomsg)
      if (file%ok) then
        inquire (file=file%part, size=size_on_disk)
        if (size_on_disk /= file%bytes) then
          file%ok = .false.
          file%message = file%path // ' cannot be written (only ' &
            // long_text(max(size_on_disk, 0_8)) // ' of ' // long_text(file%bytes) &
            // ' bytes reached the disk: is it full, or a file size limit set?)'
        end if
      end if
      if (file%ok) then
        if (c_rename(c_text(file%part), c_text(file%path)) /= 0) then
          file%ok = .false.
          file%message = file%path // ' cannot be written (' // last_error() // ')'
        end if
      end if
      if (.not. file%ok) call remove_file(file%part)
    end if
    ok = file%ok
    message = file%message
  end subroutine close_output

  !> Drops a file being written (nothing is left under either name).
  subroutine discard_output(file)
    type(output_file_t), intent(inout) :: file
    integer :: ios
    if (file%unit == -1) return
    close (file%unit, status='delete', iostat=ios)
    file%unit = -1
    file%ok = .false.
  end subroutine discard_output

  subroutine note_failure(file, ios, iomsg)
    type(output_file_t), intent(inout) :: file
    integer, intent(in) :: ios
    character(len=*), intent(in) :: iomsg
    if (ios == 0 .or. .not. file%ok) return
    file%ok = .false.
    file%message = file%path // ' cannot be written (' // trim(iomsg) // ')'
  end subroutine note_failure

  !> Appends the first n_lines lines of the text file `source` (all of it
  !> for n_lines < 0) to `file`, in chunks. copied: the lines copied (fewer
  !> than asked if the source is shorter; -1 if it cannot be read).
  subroutine copy_lines(source, file, n_lines, copied)
    character(len=*), intent(in) :: source
    type(output_file_t), intent(inout) :: file
    integer(8), intent(in) :: n_lines
    integer(8), intent(out) :: copied
    integer, parameter :: chunk = 1048576
    character(len=chunk) :: buffer
    integer(8) :: size_bytes, at, length
    integer :: unit, ios, k, last

    copied = -1
    open (newunit=unit, file=source, access='stream', form='unformatted', status='old', &
      action='read', iostat=ios)
    if (ios /= 0) return
    inquire (unit=unit, size=size_bytes)
    copied = 0
    at = 0
    do while (at < size_bytes .and. (n_lines < 0 .or. copied < n_lines) .and. file%ok)
      length = min(int(chunk, 8), size_bytes - at)
      read (unit, iostat=ios) buffer(:length)
      if (ios /= 0) exit
      last = int(length)
      if (n_lines >= 0) then
        do k = 1, int(length)
          if (buffer(k:k) /= achar(10)) cycle
          copied = copied + 1
          if (copied == n_lines) then
            last = k
            exit
          end if
        end do
      else
        copied = copied + count([(buffer(k:k) == achar(10), k = 1, int(length))])
      end if
      call write_bytes(file, buffer(:last))
      at = at + length
    end do
    close (unit)
  end subroutine copy_lines

  !> The folder part of a path ('.' for a bare name).
  pure function folder_of(path) result(folder)
    character(len=*), intent(in) :: path
    character(len=:), allocatable :: folder
    integer :: slash
    slash = index(path, '/', back=.true.)
    if (slash == 0) then
      folder = '.'
    else if (slash == 1) then
      folder = '/'
    else
      folder = path(:slash - 1)
    end if
  end function folder_of

  !> Whether two paths name the same existing file or folder (the same
  !> after resolving '.', '..' and links; false if either is missing).
  logical function same_path(a, b)
    character(len=*), intent(in) :: a, b
    character(len=:), allocatable :: ra, rb
    ra = resolved_path(a)
    rb = resolved_path(b)
    same_path = len(ra) > 0 .and. ra == rb
  end function same_path

  !> realpath(3) of a path, '' if it cannot be resolved.
  function resolved_path(path) result(resolved)
    character(len=*), intent(in) :: path
    character(len=:), allocatable :: resolved
    character(kind=c_char) :: buffer(4097)
    integer :: k
    resolved = ''
    buffer = c_null_char
    if (.not. c_associated(c_realpath(c_text(path), buffer))) return
    do k = 1, size(buffer)
      if (buffer(k) == c_null_char) exit
      resolved = resolved // buffer(k)
    end do
  end function resolved_path

  !> mkdir -p: makes the folder and any missing parents. status 0, or
  !> refused_output with the reason.
  subroutine make_folders(path, status, message)
    character(len=*), intent(in) :: path
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    integer :: k
    integer(c_int), pointer :: errno

    status = 0
    message = ''
    do k = 2, len(path) + 1
      if (k <= len(path)) then
        if (path(k:k) /= '/') cycle
      end if
      if (c_mkdir(c_text(path(:k - 1)), int(o'777', c_int)) == 0) cycle
      call c_f_pointer(c_errno_location(), errno)
      if (errno == errno_exists) cycle
      status = refused_output
      message = 'output folder ' // path // ' cannot be made (' // path(:k - 1) &
        // ': ' // last_error() // ')'
      return
    end do
  end subroutine make_folders

  !> Renames old onto new (atomic on one file system: a reader sees the
  !> old file or the new one whole).
  subroutine rename_file(old, new, ok)
    character(len=*), intent(in) :: old, new
    logical, intent(out) :: ok
    ok = c_rename(c_text(old), c_text(new)) == 0
  end subroutine rename_file

  subroutine remove_file(path)
    character(len=*), intent(in) :: path
    integer(c_int) :: ignored
    ignored = c_unlink(c_text(path))
  end subroutine remove_file

  logical function file_exists(path)
    character(len=*), intent(in) :: path
    inquire (file=path, exist=file_exists)
  end function file_exists

  !> The C library's text for the current errno.
  function last_error() result(text)
    character(len=:), allocatable :: text
    integer(c_int), pointer :: errno
    type(c_ptr) :: message
    character(kind=c_char), pointer :: chars(:)
    integer :: k

    call c_f_pointer(c_errno_location(), errno)
    text = 'error ' // int_text(int(errno))
    message = c_strerror(errno)
    if (.not. c_associated(message)) return
    call c_f_pointer(message, chars, [256])
    text = ''
    do k = 1, 256
      if (chars(k) == c_null_char) exit
      text = text // chars(k)
    end do
  end function last_error

  pure function c_text(text) result(c)
    character(len=*), intent(in) :: text
    character(kind=c_char, len=len(text) + 1) :: c
    c = text // c_null_char
  end function c_text

end module sph_files
