!> The kinds of a refusal. A call that refuses its input returns, as its
!> status, the kind of the refusal: every kind is exit status 2 at the
!> command lines, and the Python API's CaseError carries its name (kind),
!> so that a program (and a test) can tell which refusal it met without
!> reading the sentence. Status 3 is a run that went unstable, not a
!> refusal.
module sph_refusals
  implicit none
  private
  public :: refused_file, refused_syntax, refused_name, refused_value, refused_combination, &
    refused_limit, refused_restart, refused_output, refused_input, refusal_name

  integer, parameter :: refused_input = 2          !< bad input of no kind below (the API's)
  integer, parameter :: refused_file = 20          !< a file cannot be opened or read
  integer, parameter :: refused_syntax = 21        !< a case file or an override cannot be parsed
  integer, parameter :: refused_name = 22          !< an unknown setting or group, or one out of its group
  integer, parameter :: refused_value = 23         !< a setting's value: its type, range or choices
  integer, parameter :: refused_combination = 24   !< settings that do not go together
  integer, parameter :: refused_limit = 25         !< a time-step or Mach limit broken
  integer, parameter :: refused_restart = 26       !< a checkpoint that is damaged or does not fit
  integer, parameter :: refused_output = 27        !< a file or folder that cannot be written

contains

  !> The kind's name ('value', ...), 'input' for another non-zero status.
  pure function refusal_name(status) result(name)
    integer, intent(in) :: status
    character(len=:), allocatable :: name
    select case (status)
    case (refused_file)
      name = 'file'
    case (refused_syntax)
      name = 'syntax'
    case (refused_name)
      name = 'name'
    case (refused_value)
      name = 'value'
    case (refused_combination)
      name = 'combination'
    case (refused_limit)
      name = 'limit'
    case (refused_restart)
      name = 'restart'
    case (refused_output)
      name = 'output'
    case default
      name = 'input'
    end select
  end function refusal_name

end module sph_refusals
