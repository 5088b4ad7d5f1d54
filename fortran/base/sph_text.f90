!> Numbers and strings as text: for messages and reports (short forms), for
!> JSON and CSV (exact forms: 17 significant digits, so every double reads
!> back to the same bits), and Fortran-quoted strings for key=value lines.
module sph_text
  use sph_kinds, only: dp
  implicit none
  private
  public :: number_text, number_json, real_text, int_text, long_text, sci, fixed, column
  public :: json_string, logical_json, logical_text, quoted, lower

contains

  !> A real for messages, short: 0.0125, 1.5e-05, 100, inf, NaN.
  function number_text(x) result(text)
    real(dp), intent(in) :: x
    character(len=:), allocatable :: text
    character(len=32) :: buffer
    integer :: k

    if (x == 0) then
      text = '0'
      return
    end if
    if (.not. (abs(x) < huge(1.0_dp))) then
      text = 'NaN'
      if (x > 0) text = 'inf'
      if (x < 0) text = '-inf'
      return
    end if
    if (abs(x) >= 1.0e-3_dp .and. abs(x) < 1.0e5_dp) then
      write (buffer, '(f0.6)') x
      k = len_trim(buffer)
      do while (buffer(k:k) == '0')
        k = k - 1
      end do
      if (buffer(k:k) == '.') k = k - 1
      text = buffer(:k)
      if (text(1:1) == '.') text = '0' // text
      if (text(1:2) == '-.') text = '-0' // text(2:)
      return
    end if
    write (buffer, '(es12.4e3)') x
    buffer = adjustl(buffer)
    ! 1.5000E-005 -> 1.5e-05 (a three-digit exponent keeps its digits)
    k = index(buffer, 'E')
    text = buffer(:k - 1)
    do while (text(len(text):len(text)) == '0')
      text = text(:len(text) - 1)
    end do
    if (text(len(text):len(text)) == '.') text = text(:len(text) - 1)
    if (buffer(k + 2:k + 2) == '0') then
      text = text // 'e' // buffer(k + 1:k + 1) // trim(buffer(k + 3:))
    else
      text = text // 'e' // trim(buffer(k + 1:))
    end if
  end function number_text

  !> A real as JSON (and CSV): 17 significant digits, an exact round trip;
  !> null if not finite (JSON has no infinity).
  function number_json(x) result(text)
    real(dp), intent(in) :: x
    character(len=:), allocatable :: text
    character(len=32) :: buffer
    if (abs(x) < huge(1.0_dp)) then
      write (buffer, '(es24.16e3)') x
      text = trim(adjustl(buffer))
    else
      text = 'null'
    end if
  end function number_json

  !> number_json (exact) or number_text (short).
  function real_text(x, exact) result(text)
    real(dp), intent(in) :: x
    logical, intent(in) :: exact
    character(len=:), allocatable :: text
    if (exact) then
      text = number_json(x)
    else
      text = number_text(x)
    end if
  end function real_text

  function int_text(i) result(text)
    integer, intent(in) :: i
    character(len=:), allocatable :: text
    character(len=16) :: buffer
    write (buffer, '(i0)') i
    text = trim(buffer)
  end function int_text

  function long_text(i) result(text)
    integer(8), intent(in) :: i
    character(len=:), allocatable :: text
    character(len=24) :: buffer
    write (buffer, '(i0)') i
    text = trim(buffer)
  end function long_text

  !> Scientific, four decimals: 1.2500E-05.
  function sci(x) result(text)
    real(dp), intent(in) :: x
    character(len=:), allocatable :: text
    character(len=24) :: buffer
    write (buffer, '(es12.4e3)') x
    text = trim(adjustl(buffer))
  end function sci

  !> Four decimals with a leading zero (f0.4 drops it); large or tiny
  !> numbers as number_text.
  function fixed(x) result(text)
    real(dp), intent(in) :: x
    character(len=:), allocatable :: text
    character(len=32) :: buffer
    if (abs(x) >= 1.0e6_dp .or. (abs(x) < 1.0e-3_dp .and. x /= 0) &
        .or. .not. (abs(x) < huge(1.0_dp))) then
      text = number_text(x)
      return
    end if
    write (buffer, '(f0.4)') x
    text = trim(adjustl(buffer))
    if (text(1:1) == '.') text = '0' // text
    if (len(text) > 1) then
      if (text(1:2) == '-.') text = '-0' // text(2:)
    end if
  end function fixed

  !> A number in a column of a table: `decimals` fixed decimals, right
  !> aligned in `width` characters, or, where that does not fit (or for
  !> NaN and infinities), number_text: never Fortran's asterisks.
  function column(x, width, decimals) result(text)
    real(dp), intent(in) :: x
    integer, intent(in) :: width, decimals
    character(len=:), allocatable :: text
    character(len=64) :: buffer
    character(len=16) :: form
    if (abs(x) < 10.0_dp**(width - decimals - 2)) then
      write (form, '(a, i0, a, i0, a)') '(f', width, '.', decimals, ')'
      write (buffer, form) x
      text = buffer(:width)
    else
      text = number_text(x)
      if (len(text) < width) text = repeat(' ', width - len(text)) // text
    end if
  end function column

  !> A JSON string literal: quotes, backslashes and control characters
  !> escaped; other bytes (UTF-8 included) kept as they are.
  function json_string(text) result(json)
    character(len=*), intent(in) :: text
    character(len=:), allocatable :: json
    character(len=*), parameter :: hex = '0123456789abcdef'
    integer :: k, code

    json = '"'
    do k = 1, len(text)
      code = iachar(text(k:k))
      select case (code)
      case (34, 92)
        json = json // '\' // text(k:k)
      case (10)
        json = json // '\n'
      case (9)
        json = json // '\t'
      case (0:8, 11:31)
        json = json // '\u00' // hex(code / 16 + 1:code / 16 + 1) &
          // hex(mod(code, 16) + 1:mod(code, 16) + 1)
      case default
        json = json // text(k:k)
      end select
    end do
    json = json // '"'
  end function json_string

  function logical_json(x) result(text)
    logical, intent(in) :: x
    character(len=:), allocatable :: text
    text = merge('true ', 'false', x)
    text = trim(text)
  end function logical_json

  function logical_text(x) result(text)
    logical, intent(in) :: x
    character(len=:), allocatable :: text
    text = merge('.true. ', '.false.', x)
    text = trim(text)
  end function logical_text

  !> A Fortran character literal: 'it''s'.
  function quoted(text) result(literal)
    character(len=*), intent(in) :: text
    character(len=:), allocatable :: literal
    integer :: k
    literal = "'"
    do k = 1, len(text)
      literal = literal // text(k:k)
      if (text(k:k) == "'") literal = literal // "'"
    end do
    literal = literal // "'"
  end function quoted

  pure function lower(text) result(out)
    character(len=*), intent(in) :: text
    character(len=len(text)) :: out
    integer :: k
    out = text
    do k = 1, len(text)
      if (out(k:k) >= 'A' .and. out(k:k) <= 'Z') out(k:k) = achar(iachar(out(k:k)) + 32)
    end do
  end function lower

end module sph_text
