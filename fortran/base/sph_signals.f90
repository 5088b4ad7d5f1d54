!> The stops a run can be asked for, caught so that the run ends with its
!> files (sphchannel-fortran; the Python front end catches them in Python).
!>
!> SIGINT (Ctrl-C), SIGTERM (batch schedulers, `timeout`, `docker stop`) and
!> SIGHUP (a closed terminal) only note the signal: the driver looks between
!> chunks of stepping and stops the run with a checkpoint and its summary;
!> the process then exits with 128 + the signal's number, as a shell
!> reports a process killed by it. SIGXFSZ (a file-size limit) is ignored,
!> so that a write past the limit fails with EFBIG and is reported as the
!> error it is, instead of killing the process.
module sph_signals
  use, intrinsic :: iso_c_binding, only: c_int, c_funptr, c_funloc, c_intptr_t
  implicit none
  private
  public :: catch_stop_signals, caught_signal, signal_name

  integer(c_int), parameter :: sigint = 2, sighup = 1, sigterm = 15, sigxfsz = 25

  !> The last stop signal caught, 0 for none.
  integer(c_int), volatile :: caught = 0

  interface
    !> The C library's signal(): BSD semantics on glibc (the handler stays,
    !> interrupted system calls restart).
    type(c_funptr) function c_signal(number, handler) bind(c, name='signal')
      import :: c_int, c_funptr
      integer(c_int), value :: number
      type(c_funptr), value :: handler
    end function c_signal
  end interface

contains

  subroutine catch_stop_signals()
    type(c_funptr) :: previous
    integer(c_intptr_t), parameter :: ignore = 1   ! SIG_IGN
    previous = c_signal(sigint, c_funloc(note_signal))
    previous = c_signal(sigterm, c_funloc(note_signal))
    previous = c_signal(sighup, c_funloc(note_signal))
    previous = c_signal(sigxfsz, transfer(ignore, previous))
  end subroutine catch_stop_signals

  !> The number of the stop signal caught since the start, 0 for none.
  integer function caught_signal()
    caught_signal = caught
  end function caught_signal

  !> 'SIGINT', 'SIGTERM', 'SIGHUP' ('' for 0).
  function signal_name(number) result(name)
    integer, intent(in) :: number
    character(len=:), allocatable :: name
    select case (number)
    case (sigint)
      name = 'SIGINT'
    case (sigterm)
      name = 'SIGTERM'
    case (sighup)
      name = 'SIGHUP'
    case default
      name = ''
    end select
  end function signal_name

  subroutine note_signal(number) bind(c)
    integer(c_int), value :: number
    caught = number
  end subroutine note_signal

end module sph_signals
