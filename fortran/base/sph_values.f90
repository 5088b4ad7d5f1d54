!> The value of one setting, as items of text (what the namelist reader
!> found after `name =`), read into real, integer, logical, text or a list
!> of reals. Numbers must be written whole (no trailing text, no repeat
!> counts), so that `1.5` for an integer or `1e-5x` for a real is refused
!> rather than read in part.
module sph_values
  use sph_kinds, only: dp
  use sph_text, only: number_json, number_text, lower, json_string, quoted
  implicit none
  private
  public :: value_t, read_real, read_integer, read_logical, read_text, read_reals
  public :: read_texts, reals_json, reals_text, texts_json, texts_text, is_real_text
  public :: text_item_length

  !> The longest item of a list of texts (a settings list: one item a body;
  !> a polygon's vertices are one item).
  integer, parameter :: text_item_length = 8192

  !> One item of a value: its text (quotes removed) and whether it was quoted.
  type :: value_t
    character(len=:), allocatable :: text
    logical :: quoted = .false.
  end type value_t

contains

  subroutine read_real(items, x, ok)
    type(value_t), intent(in) :: items(:)
    real(dp), intent(inout) :: x
    logical, intent(out) :: ok
    ok = size(items) == 1
    if (ok) call parse_real(items(1), x, ok)
  end subroutine read_real

  subroutine read_integer(items, i, ok)
    type(value_t), intent(in) :: items(:)
    integer, intent(inout) :: i
    logical, intent(out) :: ok
    integer :: ios, k, first
    integer :: value

    ok = .false.
    if (size(items) /= 1) return
    if (items(1)%quoted .or. len(items(1)%text) == 0) return
    associate (t => items(1)%text)
      first = 1
      if (t(1:1) == '+' .or. t(1:1) == '-') first = 2
      if (first > len(t)) return
      do k = first, len(t)
        if (t(k:k) < '0' .or. t(k:k) > '9') return
      end do
      read (t, *, iostat=ios) value
    end associate
    if (ios /= 0) return
    i = value
    ok = .true.
  end subroutine read_integer

  !> .true., .false., .t., .f., t, f, true, false, in any case.
  subroutine read_logical(items, x, ok)
    type(value_t), intent(in) :: items(:)
    logical, intent(inout) :: x
    logical, intent(out) :: ok
    ok = .false.
    if (size(items) /= 1) return
    if (items(1)%quoted) return
    select case (lower(items(1)%text))
    case ('.true.', '.t.', 't', 'true')
      x = .true.
      ok = .true.
    case ('.false.', '.f.', 'f', 'false')
      x = .false.
      ok = .true.
    end select
  end subroutine read_logical

  subroutine read_text(items, text, ok)
    type(value_t), intent(in) :: items(:)
    character(len=:), allocatable, intent(inout) :: text
    logical, intent(out) :: ok
    ok = size(items) == 1
    if (ok) text = items(1)%text
  end subroutine read_text

  !> Any number of reals, none included (an empty list).
  subroutine read_reals(items, list, ok)
    type(value_t), intent(in) :: items(:)
    real(dp), allocatable, intent(inout) :: list(:)
    logical, intent(out) :: ok
    real(dp), allocatable :: values(:)
    integer :: k

    allocate (values(size(items)))
    values = 0
    ok = .true.
    do k = 1, size(items)
      call parse_real(items(k), values(k), ok)
      if (.not. ok) return
    end do
    list = values
  end subroutine read_reals

  !> Any number of texts, none included (an empty list); each at most
  !> text_item_length characters.
  subroutine read_texts(items, list, ok)
    type(value_t), intent(in) :: items(:)
    character(len=text_item_length), allocatable, intent(inout) :: list(:)
    logical, intent(out) :: ok
    character(len=text_item_length), allocatable :: values(:)
    integer :: k
    ok = all([(len(items(k)%text) <= text_item_length, k = 1, size(items))])
    if (.not. ok) return
    allocate (values(size(items)))
    do k = 1, size(items)
      values(k) = items(k)%text
    end do
    call move_alloc(values, list)
  end subroutine read_texts

  subroutine parse_real(item, x, ok)
    type(value_t), intent(in) :: item
    real(dp), intent(inout) :: x
    logical, intent(out) :: ok
    integer :: ios
    real(dp) :: value
    ok = .false.
    if (item%quoted) return
    if (.not. is_real_text(item%text)) return
    read (item%text, *, iostat=ios) value
    if (ios /= 0) return
    x = value
    ok = .true.
  end subroutine parse_real

  !> [sign] (digits [. [digits]] | . digits) [(e|d) [sign] digits], or
  !> [sign] inf, infinity, nan (so that the range check, not the reader,
  !> says what is wrong with them).
  pure logical function is_real_text(t) result(ok)
    character(len=*), intent(in) :: t
    integer :: k, mantissa_digits

    ok = .false.
    k = 1
    if (len(t) == 0) return
    select case (lower(t))
    case ('inf', '+inf', '-inf', 'infinity', '+infinity', '-infinity', 'nan')
      ok = .true.
      return
    end select
    if (t(1:1) == '+' .or. t(1:1) == '-') k = 2
    mantissa_digits = 0
    do while (k <= len(t))
      if (.not. is_digit(t(k:k))) exit
      mantissa_digits = mantissa_digits + 1
      k = k + 1
    end do
    if (k <= len(t)) then
      if (t(k:k) == '.') then
        k = k + 1
        do while (k <= len(t))
          if (.not. is_digit(t(k:k))) exit
          mantissa_digits = mantissa_digits + 1
          k = k + 1
        end do
      end if
    end if
    if (mantissa_digits == 0) return
    if (k <= len(t)) then
      if (index('eEdD', t(k:k)) == 0) return
      k = k + 1
      if (k <= len(t)) then
        if (t(k:k) == '+' .or. t(k:k) == '-') k = k + 1
      end if
      if (k > len(t)) return
      do while (k <= len(t))
        if (.not. is_digit(t(k:k))) return
        k = k + 1
      end do
    end if
    ok = .true.
  end function is_real_text

  pure logical function is_digit(c)
    character(len=1), intent(in) :: c
    is_digit = c >= '0' .and. c <= '9'
  end function is_digit

  function reals_json(list) result(json)
    real(dp), intent(in) :: list(:)
    character(len=:), allocatable :: json
    integer :: k
    json = '['
    do k = 1, size(list)
      if (k > 1) json = json // ', '
      json = json // number_json(list(k))
    end do
    json = json // ']'
  end function reals_json

  !> The list as a namelist value: `a, b, c` ('' for an empty list), each
  !> number exact (17 digits) or short.
  function reals_text(list, exact) result(text)
    real(dp), intent(in) :: list(:)
    logical, intent(in) :: exact
    character(len=:), allocatable :: text
    integer :: k
    text = ''
    do k = 1, size(list)
      if (k > 1) text = text // ', '
      if (exact) then
        text = text // number_json(list(k))
      else
        text = text // number_text(list(k))
      end if
    end do
  end function reals_text

  !> The texts as a JSON array of strings.
  function texts_json(list) result(json)
    character(len=*), intent(in) :: list(:)
    character(len=:), allocatable :: json
    integer :: k
    json = '['
    do k = 1, size(list)
      if (k > 1) json = json // ', '
      json = json // json_string(trim(list(k)))
    end do
    json = json // ']'
  end function texts_json

  !> The texts as a namelist value: `'a', 'b'` ('' for an empty list).
  function texts_text(list) result(text)
    character(len=*), intent(in) :: list(:)
    character(len=:), allocatable :: text
    integer :: k
    text = ''
    do k = 1, size(list)
      if (k > 1) text = text // ', '
      text = text // quoted(trim(list(k)))
    end do
  end function texts_text

end module sph_values
