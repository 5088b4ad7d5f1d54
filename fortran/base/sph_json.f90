!> The one JSON writer of the core: every JSON text it emits (summary.json,
!> diagnosis.json, the API's replies, the case as JSON) is built here, so
!> that quoting, numbers (17 significant digits, null where not finite) and
!> layout are written once.
!>
!>   type(json_object_t) :: j
!>   call j%add('t', 0.5_dp)          ! "t": 5.0000000000000000E-001
!>   call j%add('step', 100)
!>   call j%add('criterion', 'speed')
!>   call j%add_json('derived', text) ! a value that is JSON already
!>   text = j%text()                  ! {"t": ..., "step": 100, ...}
!>
!> Members are separated by ', '; after j%new_line(), the next member starts
!> a new line indented by one space (summary.json's layout). Arrays
!> (json_array_t) are written on one line, or an item a line.
module sph_json
  use sph_kinds, only: dp
  use sph_text, only: number_json, int_text, json_string, logical_json
  implicit none
  private
  public :: json_object_t, json_array_t, vectors_json

  type :: json_object_t
    private
    character(len=:), allocatable :: body
    logical :: break = .false.   !< the next member starts a new line
  contains
    generic :: add => add_real, add_integer, add_text, add_logical
    procedure :: add_real, add_integer, add_text, add_logical
    procedure :: add_json, add_null, add_members, new_line, text
  end type json_object_t

  type :: json_array_t
    private
    character(len=:), allocatable :: inline, lines
    integer :: count = 0
  contains
    procedure :: add_json => array_add, text => array_text
  end type json_array_t

contains

  subroutine add_real(j, key, value)
    class(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: key
    real(dp), intent(in) :: value
    call add_json(j, key, number_json(value))
  end subroutine add_real

  subroutine add_integer(j, key, value)
    class(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: key
    integer, intent(in) :: value
    call add_json(j, key, int_text(value))
  end subroutine add_integer

  subroutine add_text(j, key, value)
    class(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: key, value
    call add_json(j, key, json_string(value))
  end subroutine add_text

  subroutine add_logical(j, key, value)
    class(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: key
    logical, intent(in) :: value
    call add_json(j, key, logical_json(value))
  end subroutine add_logical

  subroutine add_null(j, key)
    class(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: key
    call add_json(j, key, 'null')
  end subroutine add_null

  !> A member whose value is JSON text already (an object, an array).
  subroutine add_json(j, key, value)
    class(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: key, value
    character(len=:), allocatable :: separator
    if (.not. allocated(j%body)) then
      separator = ''
      if (j%break) separator = achar(10) // ' '
    else if (j%break) then
      separator = ',' // achar(10) // ' '
    else
      separator = ', '
    end if
    if (.not. allocated(j%body)) j%body = ''
    j%body = j%body // separator // json_string(key) // ': ' // value
    j%break = .false.
  end subroutine add_json

  !> The members of another object (its JSON text), after these.
  subroutine add_members(j, object)
    class(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: object
    if (len(object) <= 2) return
    if (allocated(j%body)) then
      j%body = j%body // ', ' // object(2:len(object) - 1)
    else
      j%body = object(2:len(object) - 1)
    end if
  end subroutine add_members

  !> The next member starts a new line.
  subroutine new_line(j)
    class(json_object_t), intent(inout) :: j
    j%break = .true.
  end subroutine new_line

  !> The object as JSON text.
  function text(j) result(json)
    class(json_object_t), intent(in) :: j
    character(len=:), allocatable :: json
    if (allocated(j%body)) then
      json = '{' // j%body // '}'
    else
      json = '{}'
    end if
  end function text

  !> Appends an item that is JSON already.
  subroutine array_add(a, value)
    class(json_array_t), intent(inout) :: a
    character(len=*), intent(in) :: value
    if (a%count == 0) then
      a%inline = value
      a%lines = achar(10) // '  ' // value
    else
      a%inline = a%inline // ', ' // value
      a%lines = a%lines // ',' // achar(10) // '  ' // value
    end if
    a%count = a%count + 1
  end subroutine array_add

  !> [a, b] or, by_line, an item a line indented by two spaces and the
  !> closing bracket on a line of its own, indented by one.
  function array_text(a, by_line) result(json)
    class(json_array_t), intent(in) :: a
    logical, intent(in) :: by_line
    character(len=:), allocatable :: json
    if (by_line) then
      json = '['
      if (a%count > 0) json = json // a%lines
      json = json // achar(10) // ' ]'
    else if (a%count > 0) then
      json = '[' // a%inline // ']'
    else
      json = '[]'
    end if
  end function array_text

  !> The columns of v (2, n) as [[v11, v21], [v12, v22], ...]; [] for none.
  function vectors_json(v) result(json)
    real(dp), allocatable, intent(in) :: v(:, :)
    character(len=:), allocatable :: json
    type(json_array_t) :: a
    integer :: k
    json = '[]'
    if (.not. allocated(v)) return
    do k = 1, size(v, 2)
      call a%add_json('[' // number_json(v(1, k)) // ', ' // number_json(v(2, k)) // ']')
    end do
    json = a%text(by_line=.false.)
  end function vectors_json

end module sph_json
