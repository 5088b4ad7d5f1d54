!> sphchannel-fortran: runs a namelist case file with the Fortran core alone.
!>
!>   sphchannel-fortran CASE.nml [--set key=value ...] [--out DIR] [--restart FILE]
!>   sphchannel-fortran --restart FILE [--set key=value ...] [--out DIR]
!>
!> The same core, driver (sph_run) and writers (sph_output) as the Python
!> front end: the same report, lines and files. Exit status: 0 success,
!> 2 bad input or a file that cannot be written, 3 unstable run, 128 + the
!> signal's number when stopped by SIGINT (130), SIGTERM (143) or SIGHUP
!> (129), after writing a checkpoint and the summary.
program sphchannel_fortran
  use sph_kinds, only: dp
  use sph_case, only: case_t, load_case
  use sph_report, only: case_report
  use sph_run, only: run_t, start_run, step_run, interrupt_run, restart_case, &
    event_snapshot, event_finished, event_unstable, event_failed, event_interrupted
  use sph_signals, only: catch_stop_signals, caught_signal, signal_name
  use sph_files, only: folder_of
  use sph_build_info, only: build_version
  use, intrinsic :: iso_fortran_env, only: output_unit, error_unit
  implicit none

  !> Wall time of one chunk of stepping [s]: how soon a caught signal stops
  !> the run (where the stepping is cut changes no number).
  real(dp), parameter :: chunk_seconds = 0.2_dp

  character(len=:), allocatable :: path, overrides, out_dir, restart, message
  type(case_t) :: case
  type(run_t), allocatable :: run
  integer :: status, event

  call catch_stop_signals()
  call parse_arguments()
  if (len(path) > 0) then
    call load_case(path, overrides, case, status, message)
  else
    call restart_case(restart, overrides, case, status, message)
  end if
  if (status /= 0) call fail(message, 2)
  ! A restart without the case file continues in the checkpoint's folder.
  if (len(out_dir) == 0 .and. len(path) == 0) out_dir = folder_of(restart)
  if (len(out_dir) == 0) out_dir = case%out_dir

  allocate (run)
  call start_run(run, case, out_dir, 'fortran', .true., restart, status, message)
  if (status /= 0) call fail(message, 2)
  call say('case         ' // case%source)
  call say(case_report(case), advance=.false.)
  do
    if (caught_signal() /= 0) then
      call interrupt_run(run, signal_name(caught_signal()), event)
    else
      call step_run(run, chunk_seconds, event)
    end if
    if (len(run%warning) > 0) call say(run%warning, to_error=.true.)
    select case (event)
    case (event_finished)
      call say(run%line)
      exit
    case (event_unstable)
      call say('wrote ' // out_dir // '/ (diagnosis.json, last_good_state.csv)', &
        to_error=.true.)
      call fail(run%line, 3)
    case (event_failed)
      call fail(run%line, 2)
    case (event_interrupted)
      call fail(run%line, 128 + caught_signal())
    case default
      if (len(run%line) > 0) call say(run%line)
    end select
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
    if (len(path) == 0 .and. len(restart) == 0) call fail('no case file given; usage:' &
      // ' sphchannel-fortran CASE.nml [--set key=value ...] [--out DIR] [--restart FILE],' &
      // ' or sphchannel-fortran --restart FILE', 2)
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
      'usage: sphchannel-fortran CASE.nml [--set key=value ...] [--out DIR]', &
      '                          [--restart FILE]', &
      '       sphchannel-fortran --restart FILE [--set key=value ...] [--out DIR]', &
      '', &
      'Runs a case (a Fortran namelist file, see cases/) with the Fortran SPH', &
      'core alone; a flow with an exact solution is compared with it at every', &
      'output time. The same core and the same files as `sphchannel run`.', &
      '', &
      '  --set key=value  override a setting of the case file (repeatable),', &
      '                   e.g. --set nx=20 --set ny=40 --set t_end=0.1', &
      '  --out DIR        output folder (default: output_dir of the case, or', &
      '                   output/<case name>; with --restart alone, the', &
      '                   checkpoint''s folder)', &
      '  --restart FILE   continue from a checkpoint (checkpoint.sphc): the case', &
      '                   file may be left out (the checkpoint holds its settings);', &
      '                   a restart may change only t_end, the output settings,', &
      '                   checkpoint_interval, steady_tol, skin_factor and the', &
      '                   blow-up settings', &
      '                   (`sphchannel settings` marks them). Every file of the', &
      '                   folder then covers the run from t = 0, as if it had not', &
      '                   stopped; into another folder, the earlier part is copied', &
      '                   from the checkpoint''s', &
      '  --version        print the version and exit', &
      '  -h, --help       print this help and exit', &
      '', &
      'Writes summary.json, profiles.csv (t,x,y,u,v,rho,p,u_exact per fluid', &
      'particle and output time; no u_exact with a body, whose forces are in', &
      'summary.json), forces.csv (the force and torque on every solid, every', &
      'force_interval steps), particles_NNNN.vtu and particles.pvd (ParaView),', &
      'checkpoint.sphc (every checkpoint_interval and at the end); on a blow-up', &
      'also diagnosis.json and last_good_state.csv. Every setting, its default', &
      'and its meaning: `sphchannel settings`.', &
      '', &
      'Stopping: Ctrl-C (SIGINT), SIGTERM or SIGHUP stop the run within a', &
      'fraction of a second with checkpoint.sphc at the current step, the', &
      'snapshots so far and summary.json (outcome "interrupted", the signal);', &
      '--restart continues it bit for bit. A file that cannot be written (a full', &
      'disk, a file-size limit) stops the run with a message; no half-written', &
      'file is left under its name (.part files of a killed run are removed by', &
      'the next run in the folder).', &
      '', &
      'exit status: 0 success, 2 bad input or a file that cannot be written,', &
      '3 the run went unstable, 130 SIGINT, 143 SIGTERM, 129 SIGHUP.', &
      'threads: the run measures which thread count steps fastest on the cores', &
      'free now (up to SPHCHANNEL_THREADS, else all cores); OMP_NUM_THREADS', &
      'fixes the count.'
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
    stop code, quiet=.true.
  end subroutine fail

end program sphchannel_fortran
