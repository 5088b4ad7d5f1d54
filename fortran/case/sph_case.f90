!> Loading a case: the defaults of the settings table, then the namelist
!> file, then the key=value overrides; then the table's range and choice
!> checks, the derived numbers and the checks that need them. Both front
!> ends load cases here and nowhere else.
module sph_case
  use sph_case_type, only: case_t
  use sph_settings, only: default_settings, check_settings, settings_text
  use sph_case_input, only: read_case_file, apply_overrides
  use sph_vertex_files, only: read_vertex_files
  use sph_case_derive, only: derive_case
  use sph_case_checks, only: check_case
  implicit none
  private
  public :: case_t, load_case, case_text

contains

  !> Reads the file `path` ('' for none) and then `overrides` (key=value
  !> lines). `source` names the case in reports and in the default output
  !> folder (default: path). status 0, or a refusal (sph_refusals) with a one-line message.
  subroutine load_case(path, overrides, case, status, message, source)
    character(len=*), intent(in) :: path, overrides
    type(case_t), intent(out) :: case
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=*), intent(in), optional :: source

    call default_settings(case%settings_t)
    case%source = path
    if (present(source)) case%source = source
    status = 0
    message = ''
    if (len(path) > 0) call read_case_file(path, case%settings_t, status, message)
    if (status /= 0) return
    call apply_overrides(overrides, case%settings_t, status, message)
    if (status /= 0) return
    call check_settings(case%settings_t, status, message)
    if (status /= 0) return
    call read_vertex_files(path, case%settings_t, status, message)
    if (status /= 0) return
    call derive_case(case)
    call check_case(case, status, message)
  end subroutine load_case

  !> The canonical key=value lines of every setting: load_case('', text)
  !> gives the same case, bit for bit.
  function case_text(case) result(text)
    type(case_t), intent(in) :: case
    character(len=:), allocatable :: text
    text = settings_text(case%settings_t)
  end function case_text

end module sph_case
