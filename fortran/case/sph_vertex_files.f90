!> The polygons' vertex files (body_vertices_file), read as the case is:
!> each file's vertices go into body_vertices as the text
!> 'x1 y1, x2 y2, ...' (the numbers as the file writes them) and the file
!> setting is emptied, so that the case's canonical text holds the polygon
!> itself and a later change to the file changes no case already loaded.
!>
!> A file holds one vertex a line, 'x, y' (or 'x y', tabs as blanks); blank
!> lines and lines starting with '#' are skipped, as is one line that is
!> not two numbers before the first vertex (a header such as 'x,y'), and a
!> UTF-8 byte order mark. Its path is taken relative to the case
!> file's folder (the working folder for a case of overrides only).
module sph_vertex_files
  use sph_settings, only: settings_t
  use sph_values, only: is_real_text, text_item_length
  use sph_case_input, only: read_file_text
  use sph_refusals, only: refused_file, refused_combination
  use sph_text, only: int_text
  implicit none
  private
  public :: read_vertex_files

contains

  subroutine read_vertex_files(case_path, s, status, message)
    character(len=*), intent(in) :: case_path
    type(settings_t), intent(inout) :: s
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=:), allocatable :: path, text, reason, vertices
    integer :: k

    status = 0
    message = ''
    do k = 1, size(s%body_vertices_file)
      if (len_trim(s%body_vertices_file(k)) == 0) cycle
      if (size(s%body_vertices) >= k) then
        if (len_trim(s%body_vertices(k)) > 0) then
          status = refused_combination
          message = 'setting body_vertices_file = ' // trim(s%body_vertices_file(k)) &
            // ' is not accepted: body ' // int_text(k) // ' has body_vertices too (give its' &
            // ' vertices or their file, not both)'
          return
        end if
      end if
      path = trim(s%body_vertices_file(k))
      if (path(1:1) /= '/') path = folder_of(case_path) // path
      call read_file_text(path, text, status, reason)
      if (status /= 0) then
        message = 'setting body_vertices_file = ' // trim(s%body_vertices_file(k)) // &
          ' (body ' // int_text(k) // '): ' // path // ' cannot be read (' // reason // ')'
        return
      end if
      call vertices_of(text, vertices, reason)
      if (len(reason) > 0) then
        status = refused_file
        message = 'setting body_vertices_file = ' // trim(s%body_vertices_file(k)) // &
          ' (body ' // int_text(k) // '): ' // reason
        return
      end if
      if (len(vertices) > text_item_length) then
        status = refused_file
        message = 'setting body_vertices_file = ' // trim(s%body_vertices_file(k)) // &
          ' (body ' // int_text(k) // '): its vertices take ' // int_text(len(vertices)) // &
          ' characters, more than the ' // int_text(text_item_length) // ' a list item holds'
        return
      end if
      if (size(s%body_vertices) < size(s%body_vertices_file)) call grow(s%body_vertices)
      s%body_vertices(k) = vertices
      s%body_vertices_file(k) = ''
    end do
    if (all(len_trim(s%body_vertices_file) == 0)) then
      deallocate (s%body_vertices_file)
      allocate (s%body_vertices_file(0))
    end if

  contains

    !> body_vertices as long as body_vertices_file, '' for the bodies it
    !> did not list.
    subroutine grow(list)
      character(len=text_item_length), allocatable, intent(inout) :: list(:)
      character(len=text_item_length), allocatable :: longer(:)
      allocate (longer(size(s%body_vertices_file)))
      longer = ''
      longer(:size(list)) = list
      call move_alloc(longer, list)
    end subroutine grow

  end subroutine read_vertex_files

  !> The folder of a path, with its final '/' ('' for a bare name).
  function folder_of(path) result(folder)
    character(len=*), intent(in) :: path
    character(len=:), allocatable :: folder
    folder = path(:index(path, '/', back=.true.))
  end function folder_of

  !> The file's vertices as 'x1 y1, x2 y2, ...', or why it has none.
  subroutine vertices_of(text, vertices, reason)
    character(len=*), intent(in) :: text
    character(len=:), allocatable, intent(out) :: vertices, reason
    character(len=:), allocatable :: line, x, y
    integer :: first, last, line_number, count, cut, k
    logical :: header_passed

    vertices = ''
    reason = ''
    count = 0
    line_number = 0
    header_passed = .false.
    first = 1
    ! A UTF-8 byte order mark (as some spreadsheets write) is no text.
    if (len(text) >= 3) then
      if (text(1:3) == achar(239) // achar(187) // achar(191)) first = 4
    end if
    do while (first <= len(text))
      last = index(text(first:), achar(10))
      if (last == 0) then
        last = len(text) + 1
      else
        last = first + last - 1
      end if
      line = text(first:last - 1)
      do k = 1, len(line)   ! tabs separate as blanks do
        if (line(k:k) == achar(9)) line(k:k) = ' '
      end do
      line = trim(adjustl(line))
      first = last + 1
      line_number = line_number + 1
      if (len(line) > 0) then
        if (line(len(line):) == achar(13)) line = trim(line(:len(line) - 1))
      end if
      if (len(line) == 0) cycle
      if (line(1:1) == '#') cycle
      cut = scan(line, ', ')
      x = ''
      y = ''
      if (cut > 1) then
        x = trim(line(:cut - 1))
        y = trim(adjustl(line(cut + 1:)))
        if (len(y) > 0) then
          if (y(1:1) == ',') y = trim(adjustl(y(2:)))
        end if
      end if
      if (.not. (is_real_text(x) .and. is_real_text(y))) then
        if (count == 0 .and. .not. header_passed) then   ! a header, before the vertices
          header_passed = .true.
          cycle
        end if
        reason = 'line ' // int_text(line_number) // ' is not two numbers x, y: "' // line // '"'
        return
      end if
      if (count > 0) vertices = vertices // ', '
      vertices = vertices // x // ' ' // y
      count = count + 1
    end do
    if (count == 0) reason = 'it holds no vertex'
  end subroutine vertices_of

end module sph_vertex_files
