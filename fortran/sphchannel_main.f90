!> sphchannel-fortran: runs a namelist case file with the Fortran core alone.
!>
!>   sphchannel-fortran CASE.nml [--set key=value ...] [--out DIR] [--restart FILE]
!>
!> The same core, driver (sph_run) and writers (sph_output) as the Python
!> front end: the same report, lines and files. Exit status: 0 success,
!> 2 bad input or a file that cannot be written, 3 unstable run.
program sphchannel_fortran
  use sph_kinds, only: dp
  use sph_case, only: case_t, load_case
  use sph_report, only: case_report
  use sph_run, only: run_t, start_run, step_run, event_snapshot, event_finished, &
    event_unstable, event_failed
  use sph_build_info, only: build_version
  use, intrinsic :: iso_fortran_env, only: output_unit, error_unit
  implicit none

  character(len=:), allocatable :: path, overrides, out_dir, restart, message
  type(case_t) :: case
  type(run_t), allocatable :: run
  integer :: status, event

  call parse_arguments()
  call load_case(path, overrides, case, status, message)
  if (status /= 0) call fail(message, 2)
  if (len(out_dir) == 0) out_dir = case%out_dir

  allocate (run)
  call start_run(run, case, out_dir, 'fortran', .true., restart, status, message)
  if (status /= 0) call fail(message, 2)
  call say('case         ' // path)
  call say(case_report(case), advance=.false.)
  do
    call step_run(run, 0.0_dp, event)
    if (len(run%warning) > 0) call say(run%warning, to_error=.true.)
    if (len(run%line) > 0 .and. event /= event_unstable .and. event /= event_failed) &
      call say(run%line)
    if (event == event_finished) exit
    if (event == event_unstable) then
      call say('wrote ' // out_dir // '/ (diagnosis.json, last_good_state.csv)', &
        to_error=.true.)
      call fail(run%line, 3)
    end if
    if (event == event_failed) call fail(run%line, 2)
  end do
  call say('wrote ' // out_dir // '/')

contains

  subroutine parse_arguments()
    integer :: i, n_args
    character(len=:), allocatable :: arg

    path = ''
    overrides = ''
    out_dir = ''
    restart = ''
    n_args = command_argument_count()
    i = 1
    do while (i <= n_args)
      arg = argument(i)
      select case (arg)
      case ('-h', '--help')
        call print_help()
        stop
      case ('--version')
        write (output_unit, '(a)') 'sphchannel-fortran ' // build_version
        stop
      case ('--set')
        if (i == n_args) call fail('--set needs key=value', 2)
        i = i + 1
        overrides = overrides // argument(i) // achar(10)
      case ('--out')
        if (i == n_args) call fail('--out needs a folder', 2)
        i = i + 1
        out_dir = argument(i)
      case ('--restart')
        if (i == n_args) call fail('--restart needs a checkpoint file', 2)
        i = i + 1
        restart = argument(i)
      case default
        if (arg(1:min(1, len(arg))) == '-') call fail('unknown option ' // arg &
          // ' (accepted: --set key=value, --out DIR, --restart FILE, --version, --help)', 2)
        if (len(path) > 0) call fail('one case file only, got ' // path &
          // ' and ' // arg, 2)
        path = arg
      end select
      i = i + 1
    end do
    if (len(path) == 0) call fail('no case file given; usage: sphchannel-fortran' &
      // ' CASE.nml [--set key=value ...] [--out DIR]', 2)
  end subroutine parse_arguments

  function argument(i) result(text)
    integer, intent(in) :: i
    character(len=:), allocatable :: text
    integer :: length
    call get_command_argument(i, length=length)
    allocate (character(len=length) :: text)
    if (length > 0) call get_command_argument(i, text)
  end function argument

  subroutine print_help()
    write (output_unit, '(a)') &
      'usage: sphchannel-fortran CASE.nml [--set key=value ...] [--out DIR] [--restart FILE]', &
      '', &
      'Runs a channel-flow case (a Fortran namelist file, see cases/) with the', &
      'Fortran SPH core alone and compares it with the exact solution at every', &
      'output time. The same core and the same files as `sphchannel run`.', &
      '', &
      '  --set key=value  override a setting of the case file (repeatable),', &
      '                   e.g. --set nx=20 --set ny=40 --set t_end=0.1', &
      '  --out DIR        output folder (default: output_dir of the case, or', &
      '                   output/<case name>)', &
      '  --restart FILE   continue from a checkpoint (checkpoint.sphc); the case''s', &
      '                   settings must be the checkpoint''s but for t_end, the', &
      '                   output settings, checkpoint_interval, steady_tol and the', &
      '                   blow-up settings', &
      '  --version        print the version and exit', &
      '  -h, --help       print this help and exit', &
      '', &
      'Writes summary.json, profiles.csv (t,x,y,u,v,rho,p,u_exact per fluid', &
      'particle and output time), particles_NNNN.vtu and particles.pvd (ParaView),', &
      'checkpoint.sphc (every checkpoint_interval and at the end); on a blow-up', &
      'also diagnosis.json and last_good_state.csv. Every setting, its default', &
      'and its meaning: `sphchannel settings`, or the README.', &
      '', &
      'exit status: 0 success, 2 bad input, 3 the run went unstable.', &
      'threads: OMP_NUM_THREADS (default: all cores).'
  end subroutine print_help

  subroutine say(text, advance, to_error)
    character(len=*), intent(in) :: text
    logical, intent(in), optional :: advance, to_error
    integer :: unit
    unit = output_unit
    if (present(to_error)) then
      if (to_error) unit = error_unit
    end if
    if (present(advance)) then
      if (.not. advance) then
        write (unit, '(a)', advance='no') text
        flush (unit)
        return
      end if
    end if
    write (unit, '(a)') text
    flush (unit)
  end subroutine say

  subroutine fail(text, code)
    character(len=*), intent(in) :: text
    integer, intent(in) :: code
    write (error_unit, '(a)') 'sphchannel-fortran: ' // text
    if (code == 2) stop 2, quiet=.true.
    stop 3, quiet=.true.
  end subroutine fail

end program sphchannel_fortran
