!> Settings from a namelist case file and from key=value overrides.
!>
!> The file is read whole and parsed by sph_namelist; every name is looked
!> up in the table of settings (sph_settings), so that a misspelt name, a
!> setting in the wrong group or a value of the wrong type is reported with
!> its line. Overrides are `key=value` lines; a text may be given bare
!> (`output_dir=run 1`) or quoted (`output_dir='it''s'`). The canonical text
!> of a case (settings_text) is itself a list of overrides.
module sph_case_input
  use sph_settings, only: settings_t, assign_setting, setting_count, &
    setting_names, setting_groups, setting_types, group_names
  use sph_namelist, only: assignment_t, read_namelist_text, split_value
  use sph_values, only: value_t
  use sph_text, only: int_text, lower
  use sph_refusals, only: refused_file, refused_syntax, refused_name, refused_value
  implicit none
  private
  public :: read_case_file, apply_overrides, read_file_text, setting_index

contains

  !> Applies the namelist file `path` to s. status 0, or the refusal's kind
  !> (sph_refusals) with a message that names the file and the line.
  subroutine read_case_file(path, s, status, message)
    character(len=*), intent(in) :: path
    type(settings_t), intent(inout) :: s
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=:), allocatable :: text, what, where
    type(assignment_t), allocatable :: assignments(:)
    character(len=32), allocatable :: groups(:)
    integer, allocatable :: group_lines(:)
    integer :: line, g, a, k
    logical :: ok

    call read_file_text(path, text, status, what)
    if (status /= 0) then
      message = 'case file ' // path // ': cannot be opened (' // what // ')'
      return
    end if
    call read_namelist_text(text, assignments, groups, group_lines, status, what, line)
    if (status /= 0) then
      status = refused_syntax
      message = 'case file ' // path // ' line ' // int_text(line) // ': ' // what
      return
    end if
    do g = 1, size(groups)
      if (.not. any(group_names == groups(g))) then
        status = refused_name
        message = 'case file ' // path // ' line ' // int_text(group_lines(g)) &
          // ': unknown group &' // trim(groups(g)) // ' (accepted: ' &
          // group_list() // ')'
        return
      end if
    end do
    do a = 1, size(assignments)
      associate (as => assignments(a))
        where = 'case file ' // path // ' line ' // int_text(as%line) // ': '
        k = setting_index(as%name)
        status = refused_name
        if (k == 0) then
          message = where // 'unknown setting "' // as%name // '" in &' // as%group &
            // suggestion(as%name) // ' (accepted in &' // as%group // ': ' &
            // members(as%group) // ')'
          return
        end if
        if (trim(setting_groups(k)) /= as%group) then
          message = where // 'setting ' // as%name // ' belongs in &' &
            // trim(setting_groups(k)) // ', not in &' // as%group
          return
        end if
        status = refused_value
        if (size(as%items) == 0 .and. setting_types(k) /= 'reals' &
            .and. setting_types(k) /= 'texts') then
          message = where // 'setting ' // as%name // ' has no value (expected ' &
            // type_text(k) // ')'
          return
        end if
        call assign_setting(s, k, as%items, ok)
        if (.not. ok) then
          message = where // 'setting ' // as%name // ' = ' // as%value // ' is not ' &
            // type_text(k)
          return
        end if
        status = 0
      end associate
    end do
    message = ''
  end subroutine read_case_file

  !> Applies `key=value` entries, one a line.
  subroutine apply_overrides(text, s, status, message)
    character(len=*), intent(in) :: text
    type(settings_t), intent(inout) :: s
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=:), allocatable :: entry, name, value, what
    type(value_t), allocatable :: items(:)
    integer :: first, last, eq, k, n
    logical :: ok

    status = 0
    message = ''
    first = 1
    do while (first <= len(text))
      last = first
      do while (last <= len(text))
        if (text(last:last) == achar(10)) exit
        last = last + 1
      end do
      entry = trim(adjustl(without_cr(text(first:last - 1))))
      first = last + 1
      if (len(entry) == 0) cycle
      status = refused_syntax
      eq = index(entry, '=')
      if (eq < 2) then
        message = 'override "' // entry // '" is not of the form key=value'
        return
      end if
      name = lower(trim(adjustl(entry(:eq - 1))))
      value = trim(adjustl(entry(eq + 1:)))
      k = setting_index(name)
      if (k == 0) then
        status = refused_name
        message = 'unknown setting "' // name // '"' // suggestion(name) // ' (accepted: ' &
          // all_names() // ')'
        return
      end if
      n = len(value)
      if (setting_types(k) == 'text' .and. n > 0) then
        if (value(1:1) /= "'" .and. value(1:1) /= '"') then
          ! A bare text is taken as it stands.
          allocate (items(1))
          items(1)%text = value
          items(1)%quoted = .false.
        end if
      end if
      if (.not. allocated(items)) then
        call split_value(value, items, status, what)
        if (status /= 0) then
          status = refused_syntax
          message = 'setting ' // name // ' = ' // value // ' is not ' // type_text(k) &
            // ' (' // what // ')'
          return
        end if
      end if
      status = refused_value
      if (size(items) == 0 .and. setting_types(k) /= 'reals' .and. setting_types(k) /= 'texts') then
        message = 'setting ' // name // ' has no value (expected ' // type_text(k) // ')'
        return
      end if
      call assign_setting(s, k, items, ok)
      deallocate (items)
      if (.not. ok) then
        message = 'setting ' // name // ' = ' // value // ' is not ' // type_text(k)
        return
      end if
      status = 0
    end do
  end subroutine apply_overrides

  !> The whole file as one string (any line ends, with or without a final
  !> newline). status refused_file and the reason if it cannot be read.
  subroutine read_file_text(path, text, status, reason)
    character(len=*), intent(in) :: path
    character(len=:), allocatable, intent(out) :: text
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: reason
    integer :: unit, ios, size_bytes
    character(len=512) :: iomsg
    logical :: exists

    reason = ''
    status = refused_file
    inquire (file=path, exist=exists)
    if (.not. exists) then
      text = ''
      reason = 'no such file'
      return
    end if
    open (newunit=unit, file=path, access='stream', form='unformatted', &
      status='old', action='read', iostat=ios, iomsg=iomsg)
    if (ios /= 0) then
      text = ''
      reason = trim(iomsg)
      return
    end if
    inquire (unit=unit, size=size_bytes)
    if (size_bytes < 0) then
      text = ''
      reason = 'its size cannot be read'
      close (unit)
      return
    end if
    allocate (character(len=size_bytes) :: text)
    if (size_bytes > 0) read (unit, iostat=ios, iomsg=iomsg) text
    close (unit)
    if (ios /= 0) then
      reason = trim(iomsg)
      return
    end if
    status = 0
  end subroutine read_file_text

  !> ': did you mean X?' for the setting nearest to an unknown name (at
  !> most a third of its letters edited), or ''.
  function suggestion(name) result(text)
    character(len=*), intent(in) :: name
    character(len=:), allocatable :: text
    integer :: k, best, distance, best_distance
    best = 0
    best_distance = huge(1)
    do k = 1, setting_count
      distance = edit_distance(lower(name), trim(setting_names(k)))
      if (distance < best_distance) then
        best = k
        best_distance = distance
      end if
    end do
    text = ''
    if (best > 0 .and. 3 * best_distance <= max(len(name), 3)) &
      text = ': did you mean ' // trim(setting_names(best)) // '?'
  end function suggestion

  !> The edit distance of a and b: the fewest insertions, deletions,
  !> substitutions and swaps of neighbouring letters that turn a into b
  !> (optimal string alignment).
  pure integer function edit_distance(a, b) result(distance)
    character(len=*), intent(in) :: a, b
    integer :: d(0:len(a), 0:len(b)), i, j
    d(:, 0) = [(i, i = 0, len(a))]
    d(0, :) = [(j, j = 0, len(b))]
    do i = 1, len(a)
      do j = 1, len(b)
        d(i, j) = min(d(i - 1, j) + 1, d(i, j - 1) + 1, &
          d(i - 1, j - 1) + merge(0, 1, a(i:i) == b(j:j)))
        if (i > 1 .and. j > 1) then
          if (a(i:i) == b(j - 1:j - 1) .and. a(i - 1:i - 1) == b(j:j)) &
            d(i, j) = min(d(i, j), d(i - 2, j - 2) + 1)
        end if
      end do
    end do
    distance = d(len(a), len(b))
  end function edit_distance

  pure integer function setting_index(name)
    character(len=*), intent(in) :: name
    integer :: k
    setting_index = 0
    do k = 1, setting_count
      if (trim(setting_names(k)) == name) then
        setting_index = k
        return
      end if
    end do
  end function setting_index

  function type_text(k) result(text)
    integer, intent(in) :: k
    character(len=:), allocatable :: text
    select case (trim(setting_types(k)))
    case ('real')
      text = 'a real number'
    case ('integer')
      text = 'a whole number'
    case ('logical')
      text = '.true. or .false.'
    case ('reals')
      text = 'a list of real numbers'
    case ('texts')
      text = 'a list of quoted texts (at most 8192 characters each)'
    case default
      text = 'one quoted text'
    end select
  end function type_text

  function all_names() result(text)
    character(len=:), allocatable :: text
    integer :: k
    text = trim(setting_names(1))
    do k = 2, setting_count
      text = text // ', ' // trim(setting_names(k))
    end do
  end function all_names

  function members(group) result(text)
    character(len=*), intent(in) :: group
    character(len=:), allocatable :: text
    integer :: k
    text = ''
    do k = 1, setting_count
      if (trim(setting_groups(k)) /= group) cycle
      if (len(text) > 0) text = text // ', '
      text = text // trim(setting_names(k))
    end do
  end function members

  function group_list() result(text)
    character(len=:), allocatable :: text
    integer :: g
    text = ''
    do g = 1, size(group_names)
      if (g > 1) text = text // ', '
      text = text // '&' // trim(group_names(g))
    end do
  end function group_list

  pure function without_cr(line) result(out)
    character(len=*), intent(in) :: line
    character(len=len(line)) :: out
    out = line
    if (len(line) > 0) then
      if (line(len(line):len(line)) == achar(13)) out(len(line):len(line)) = ' '
    end if
  end function without_cr

end module sph_case_input
