!> A reader of Fortran namelist text, written out so that every error can
!> name its line (gfortran's own namelist read reports a bad value as "end
!> of file" and fails on a last line without a newline).
!>
!>   &group  name = value [, value ...]  name = 'text' ...  /
!>
!> `!` starts a comment; values are separated by commas or blanks; texts
!> are quoted with ' or " (a doubled quote stands for itself); a group ends
!> at `/`. A UTF-8 byte-order mark, CRLF line ends and a missing final
!> newline are accepted. Names are returned in lower case.
module sph_namelist
  use sph_values, only: value_t
  use sph_text, only: lower, int_text
  implicit none
  private
  public :: assignment_t, read_namelist_text, split_value

  !> One `name = value` of a group.
  type :: assignment_t
    character(len=:), allocatable :: group   !< lower case
    character(len=:), allocatable :: name    !< lower case
    character(len=:), allocatable :: value   !< the value as written, for messages
    type(value_t), allocatable :: items(:)
    integer :: line = 0
  end type assignment_t

  integer, parameter :: token_word = 1, token_string = 2, token_equals = 3, &
    token_slash = 4, token_group = 5

  type :: token_t
    integer :: kind = 0
    character(len=:), allocatable :: text
    integer :: line = 0
    integer :: first = 0, last = 0   !< where it stands in the text
  end type token_t

contains

  !> All assignments of all groups of `text`, and the groups in the order
  !> they open (group_lines: the line of each `&group`). On a syntax error
  !> status = 2, `message` says what and `line` where.
  subroutine read_namelist_text(text, assignments, groups, group_lines, status, &
      message, line)
    character(len=*), intent(in) :: text
    type(assignment_t), allocatable, intent(out) :: assignments(:)
    character(len=32), allocatable, intent(out) :: groups(:)
    integer, allocatable, intent(out) :: group_lines(:)
    integer, intent(out) :: status, line
    character(len=:), allocatable, intent(out) :: message
    type(token_t), allocatable :: tokens(:)
    integer :: k, n_tokens, n_assign, n_groups, first_item
    character(len=:), allocatable :: current

    allocate (groups(0), group_lines(0))
    call tokenize(text, tokens, n_tokens, status, message, line)
    if (status /= 0) return
    allocate (assignments(count(tokens(:n_tokens)%kind == token_equals)))
    n_assign = 0
    n_groups = 0
    current = ''
    k = 1
    do while (k <= n_tokens)
      associate (t => tokens(k))
        line = t%line
        if (len(current) == 0) then
          if (t%kind /= token_group) then
            call fail('"' // t%text // '" is outside any &group ... / block')
            return
          end if
          current = lower(t%text)
          groups = [character(len=32) :: groups, current]
          group_lines = [group_lines, t%line]
          n_groups = n_groups + 1
          k = k + 1
          cycle
        end if
        select case (t%kind)
        case (token_slash)
          current = ''
          k = k + 1
        case (token_group)
          call fail('&' // t%text // ' opens before &' // current // ' is closed with /')
          return
        case (token_word)
          if (k == n_tokens) then
            call fail('expected name = value, found "' // t%text // '"')
            return
          end if
          if (tokens(k + 1)%kind /= token_equals) then
            call fail('expected name = value, found "' // t%text // '"')
            return
          end if
          n_assign = n_assign + 1
          assignments(n_assign)%group = current
          assignments(n_assign)%name = lower(t%text)
          assignments(n_assign)%line = t%line
          k = k + 2
          first_item = k
          do while (k <= n_tokens)
            if (tokens(k)%kind /= token_word .and. tokens(k)%kind /= token_string) exit
            if (tokens(k)%kind == token_word .and. k < n_tokens) then
              if (tokens(k + 1)%kind == token_equals) exit
            end if
            k = k + 1
          end do
          call collect_items(tokens(first_item:k - 1), text, assignments(n_assign))
          if (k <= n_tokens) then
            if (tokens(k)%kind == token_equals) then
              line = tokens(k)%line
              call fail('"=" without a name before it')
              return
            end if
          end if
        case default
          call fail('"' // t%text // '" where a name was expected')
          return
        end select
      end associate
    end do
    if (len(current) > 0) then
      line = group_lines(n_groups)
      call fail('group &' // current // ' is not closed with /')
      return
    end if
    assignments = assignments(:n_assign)

  contains

    subroutine fail(what)
      character(len=*), intent(in) :: what
      status = 2
      message = what
    end subroutine fail

  end subroutine read_namelist_text

  !> The items of a value written on its own (an override's right-hand side).
  subroutine split_value(text, items, status, message)
    character(len=*), intent(in) :: text
    type(value_t), allocatable, intent(out) :: items(:)
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(token_t), allocatable :: tokens(:)
    type(assignment_t) :: holder
    integer :: n, line, k

    allocate (items(0))
    call tokenize(text, tokens, n, status, message, line)
    if (status /= 0) return
    do k = 1, n
      if (tokens(k)%kind /= token_word .and. tokens(k)%kind /= token_string) then
        status = 2
        message = '"' // tokens(k)%text // '" cannot stand in a value'
        return
      end if
    end do
    call collect_items(tokens(:n), text, holder)
    items = holder%items
  end subroutine split_value

  subroutine collect_items(tokens, text, assignment)
    type(token_t), intent(in) :: tokens(:)
    character(len=*), intent(in) :: text
    type(assignment_t), intent(inout) :: assignment
    integer :: k

    allocate (assignment%items(size(tokens)))
    do k = 1, size(tokens)
      assignment%items(k)%text = tokens(k)%text
      assignment%items(k)%quoted = tokens(k)%kind == token_string
    end do
    if (size(tokens) > 0) then
      assignment%value = text(tokens(1)%first:tokens(size(tokens))%last)
    else
      assignment%value = ''
    end if
  end subroutine collect_items

  !> Splits the text into words, quoted strings, `=`, `/` and `&group`,
  !> dropping blanks, commas and comments.
  subroutine tokenize(text, tokens, n, status, message, line)
    character(len=*), intent(in) :: text
    type(token_t), allocatable, intent(out) :: tokens(:)
    integer, intent(out) :: n, status, line
    character(len=:), allocatable, intent(out) :: message
    integer :: k, first, code
    character(len=1) :: c, quote
    character(len=:), allocatable :: word

    allocate (tokens(16))
    n = 0
    status = 0
    message = ''
    line = 1
    k = 1
    ! A UTF-8 byte-order mark.
    if (len(text) >= 3) then
      if (iachar(text(1:1)) == 239 .and. iachar(text(2:2)) == 187 &
          .and. iachar(text(3:3)) == 191) k = 4
    end if
    do while (k <= len(text))
      c = text(k:k)
      code = iachar(c)
      if (c == achar(10)) then
        line = line + 1
        k = k + 1
      else if (c == ' ' .or. c == ',' .or. code == 9 .or. code == 13) then
        k = k + 1
      else if (c == '!') then
        do while (k <= len(text))
          if (text(k:k) == achar(10)) exit
          k = k + 1
        end do
      else if (c == '=') then
        call add(token_equals, '=', k, k)
        k = k + 1
      else if (c == '/') then
        call add(token_slash, '/', k, k)
        k = k + 1
      else if (c == "'" .or. c == '"') then
        quote = c
        first = k
        word = ''
        k = k + 1
        do
          if (k > len(text)) then
            status = 2
            message = 'a text opened with ' // quote // ' is not closed'
            return
          end if
          if (text(k:k) == quote) then
            if (k < len(text)) then
              if (text(k + 1:k + 1) == quote) then
                word = word // quote
                k = k + 2
                cycle
              end if
            end if
            exit
          end if
          if (text(k:k) == achar(10)) line = line + 1
          word = word // text(k:k)
          k = k + 1
        end do
        call add(token_string, word, first, k)
        k = k + 1
      else if (c == '&') then
        first = k
        k = k + 1
        do while (k <= len(text))
          if (.not. is_name_char(text(k:k))) exit
          k = k + 1
        end do
        if (k == first + 1) then
          status = 2
          message = '"&" without a group name'
          return
        end if
        call add(token_group, text(first + 1:k - 1), first, k - 1)
      else
        first = k
        do while (k <= len(text))
          if (index(' ,=/!''"' // achar(9) // achar(10) // achar(13), text(k:k)) > 0) exit
          k = k + 1
        end do
        call add(token_word, text(first:k - 1), first, k - 1)
      end if
    end do

  contains

    subroutine add(kind, word_text, at, until)
      integer, intent(in) :: kind, at, until
      character(len=*), intent(in) :: word_text
      type(token_t), allocatable :: grown(:)
      if (n == size(tokens)) then
        allocate (grown(2 * n))
        grown(:n) = tokens
        call move_alloc(grown, tokens)
      end if
      n = n + 1
      tokens(n)%kind = kind
      tokens(n)%text = word_text
      tokens(n)%line = line
      tokens(n)%first = at
      tokens(n)%last = until
    end subroutine add

  end subroutine tokenize

  pure logical function is_name_char(ch)
    character(len=1), intent(in) :: ch
    is_name_char = (ch >= 'a' .and. ch <= 'z') .or. (ch >= 'A' .and. ch <= 'Z') &
      .or. (ch >= '0' .and. ch <= '9') .or. ch == '_'
  end function is_name_char

end module sph_namelist
