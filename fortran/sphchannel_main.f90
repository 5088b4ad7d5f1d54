!> sphchannel-fortran: runs a namelist case file with the Fortran core alone.
!>
!>   sphchannel-fortran CASE.nml [--set key=value ...] [--out DIR]
!>
!> Prints the derived numbers and a line per output time with the errors
!> against the exact solution; writes summary.json and profiles.csv to DIR
!> (as the Python front end does, which adds profiles.png). Exit status:
!> 0 success, 2 bad input, 3 unstable run (diagnosis.json and
!> last_good_state.csv are written).
program sphchannel_fortran
  use sph_kinds, only: dp
  use sph_case, only: case_t, read_case, case_json, case_report, &
    output_schedule, message_len, number_json, number_text
  use sph_particles, only: initial_state
  use sph_time_stepping, only: advance, diagnosis_len
  use sph_exact, only: exact_velocity, velocity_errors
  !$ use omp_lib, only: omp_get_max_threads
  use, intrinsic :: iso_fortran_env, only: output_unit
  implicit none

  character(len=:), allocatable :: path, overrides, out_dir
  type(case_t) :: case
  integer :: status, n_out, k, step, rebuilds, threads, n_done
  character(len=message_len) :: message
  character(len=diagnosis_len) :: diagnosis
  integer, allocatable :: out_steps(:)
  real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), mass(:)
  real(dp), allocatable :: drho(:), ax(:), ay(:)
  integer, allocatable :: kind(:)
  real(dp), allocatable :: snap(:, :, :), snap_t(:), l2(:), linf(:), changes(:)
  integer, allocatable :: snap_step(:)
  real(dp) :: change, seconds
  integer(8) :: clock_start, clock_end, clock_rate
  character(len=16) :: outcome

  call parse_arguments()
  call read_case(path, overrides, case, status, message)
  if (status /= 0) call fail(trim(message), 2)
  if (len(out_dir) == 0) out_dir = trim(case%out_dir)

  write (*, '(a)') 'case         ' // path
  write (*, '(a)', advance='no') case_report(case)
  call output_schedule(case, n_out, out_steps)

  associate (n => case%n_total, nf => case%n_fluid)
    allocate (x(n), y(n), u(n), v(n), rho(n), p(n), mass(n), kind(n))
    allocate (drho(n), ax(n), ay(n))
    allocate (snap(nf, 7, n_out), snap_t(n_out), snap_step(n_out))
    allocate (l2(n_out), linf(n_out), changes(n_out))
    drho = 0; ax = 0; ay = 0
    call initial_state(case, x, y, u, v, rho, p, mass, kind)
    threads = 1
    !$ threads = omp_get_max_threads()

    step = 0
    n_done = 0
    outcome = 'completed'
    call system_clock(clock_start, clock_rate)
    do k = 1, n_out
      call advance(case, x, y, u, v, rho, p, mass, kind, drho, ax, ay, &
        step, out_steps(k), status, diagnosis, change, rebuilds)
      if (status /= 0) then
        outcome = 'unstable'
        exit
      end if
      n_done = k
      snap_t(k) = step * case%dt_used
      snap_step(k) = step
      snap(:, 1, k) = x(:nf); snap(:, 2, k) = y(:nf); snap(:, 3, k) = u(:nf)
      snap(:, 4, k) = v(:nf); snap(:, 5, k) = rho(:nf); snap(:, 6, k) = p(:nf)
      call exact_velocity(case%height, case%nu, case%body_force, case%u_bottom, &
        case%u_top, y(:nf), snap_t(k), snap(:, 7, k))
      call velocity_errors(case%height, case%nu, case%body_force, case%u_bottom, &
        case%u_top, case%v_ref, y(:nf), u(:nf), snap_t(k), l2(k), linf(k))
      changes(k) = change
      write (*, '(a, f10.5, a, i8, a, f9.5, a, f9.5, a, es9.2)') 't = ', snap_t(k), &
        ' s  step ', step, '  L2 = ', 100 * l2(k), ' %  Linf = ', 100 * linf(k), &
        ' %  change ', change
      flush (output_unit)
      if (case%steady_tol > 0 .and. change < case%steady_tol .and. k < n_out) then
        outcome = 'steady'
        write (*, '(a, es9.2, a)') 'steady: the velocity changed by less than ', &
          case%steady_tol, ' V_ref over the last output interval'
        exit
      end if
    end do
    call system_clock(clock_end)
    seconds = real(clock_end - clock_start, dp) / clock_rate

    call make_folder(out_dir)
    ! Files of an earlier run's other outcome would mislead: remove them.
    call remove_file(out_dir // '/diagnosis.json')
    call remove_file(out_dir // '/last_good_state.csv')
    call remove_file(out_dir // '/profiles.png')
    if (outcome == 'unstable') then
      call remove_file(out_dir // '/profiles.csv')
      call write_state_csv(out_dir // '/last_good_state.csv')
      call write_text(out_dir // '/diagnosis.json', trim(diagnosis))
    end if
    if (case%write_profiles .and. n_done > 0) call write_profiles(out_dir // '/profiles.csv')
    call write_summary(out_dir // '/summary.json')
    write (*, '(a, a, i0, a, es10.3, a, i0, a)') 'wall time ' // trim(number_text(seconds)), &
      ' s, ', step, ' steps, ', real(step, dp) * n / max(seconds, 1.0e-9_dp), &
      ' particle-steps/s on ', threads, ' threads'
    write (*, '(a)') 'wrote ' // out_dir // '/'
  end associate
  if (outcome == 'unstable') call fail(json_message(diagnosis), 3)

contains

  subroutine parse_arguments()
    integer :: i, n_args
    character(len=:), allocatable :: arg

    path = ''
    overrides = ''
    out_dir = ''
    n_args = command_argument_count()
    i = 1
    do while (i <= n_args)
      arg = argument(i)
      select case (arg)
      case ('-h', '--help')
        call print_help()
        stop
      case ('--set')
        if (i == n_args) call fail('--set needs key=value', 2)
        i = i + 1
        overrides = overrides // argument(i) // achar(10)
      case ('--out')
        if (i == n_args) call fail('--out needs a folder', 2)
        i = i + 1
        out_dir = argument(i)
      case default
        if (arg(1:1) == '-') call fail('unknown option ' // arg &
          // ' (accepted: --set key=value, --out DIR, --help)', 2)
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
    call get_command_argument(i, text)
  end function argument

  subroutine print_help()
    write (*, '(a)') &
      'usage: sphchannel-fortran CASE.nml [--set key=value ...] [--out DIR]', &
      '', &
      'Runs a channel-flow case (a Fortran namelist file, see cases/) with the', &
      'Fortran SPH core alone and compares it with the exact solution.', &
      '', &
      '  --set key=value  override a setting of the case file (repeatable),', &
      '                   e.g. --set nx=20 --set ny=40 --set t_end=0.1', &
      '  --out DIR        output folder (default: output_dir of the case, or', &
      '                   output/<case name>)', &
      '', &
      'Writes summary.json and profiles.csv (t,x,y,u,v,rho,p,u_exact per fluid', &
      'particle and output time); on a blow-up also diagnosis.json and', &
      'last_good_state.csv. Settings and their defaults: README.md.', &
      '', &
      'exit status: 0 success, 2 bad input, 3 the run went unstable.', &
      'threads: OMP_NUM_THREADS (default: all cores).'
  end subroutine print_help

  subroutine fail(text, code)
    use, intrinsic :: iso_fortran_env, only: error_unit
    character(len=*), intent(in) :: text
    integer, intent(in) :: code
    write (error_unit, '(a)') 'sphchannel-fortran: ' // trim(text)
    if (code == 2) stop 2, quiet=.true.
    stop 3, quiet=.true.
  end subroutine fail

  !> The "message" field of the diagnosis JSON.
  function json_message(json) result(text)
    character(len=*), intent(in) :: json
    character(len=:), allocatable :: text
    integer :: first
    first = index(json, '"message": "') + len('"message": "')
    text = json(first:len_trim(json) - 2)
  end function json_message

  subroutine make_folder(folder)
    character(len=*), intent(in) :: folder
    integer :: exit_code
    call execute_command_line('mkdir -p "' // folder // '"', exitstat=exit_code)
    if (exit_code /= 0) call fail('cannot create output folder ' // folder, 2)
  end subroutine make_folder

  subroutine remove_file(file)
    character(len=*), intent(in) :: file
    integer :: unit, ios
    logical :: exists
    inquire (file=file, exist=exists)
    if (.not. exists) return
    open (newunit=unit, file=file, status='old', iostat=ios)
    if (ios == 0) close (unit, status='delete')
  end subroutine remove_file

  !> Writes to a temporary name, then renames: no half-written file.
  subroutine open_new(file, unit)
    character(len=*), intent(in) :: file
    integer, intent(out) :: unit
    integer :: ios
    open (newunit=unit, file=file // '.part', status='replace', action='write', &
      iostat=ios)
    if (ios /= 0) call fail('cannot write ' // file, 2)
  end subroutine open_new

  subroutine close_new(file, unit)
    character(len=*), intent(in) :: file
    integer, intent(in) :: unit
    close (unit)
    call rename(file // '.part', file)
  end subroutine close_new

  subroutine write_text(file, text)
    character(len=*), intent(in) :: file, text
    integer :: unit
    call open_new(file, unit)
    write (unit, '(a)') text
    call close_new(file, unit)
  end subroutine write_text

  subroutine write_profiles(file)
    character(len=*), intent(in) :: file
    integer :: unit, i, s
    call open_new(file, unit)
    write (unit, '(a)') 't,x,y,u,v,rho,p,u_exact'
    do s = 1, n_done
      do i = 1, case%n_fluid
        write (unit, '(es24.16e3, 7(",", es24.16e3))') snap_t(s), snap(i, :, s)
      end do
    end do
    call close_new(file, unit)
  end subroutine write_profiles

  subroutine write_state_csv(file)
    character(len=*), intent(in) :: file
    integer :: unit, i
    call open_new(file, unit)
    write (unit, '(a)') 't,x,y,u,v,rho,p'
    do i = 1, case%n_fluid
      write (unit, '(es24.16e3, 6(",", es24.16e3))') step * case%dt_used, &
        x(i), y(i), u(i), v(i), rho(i), p(i)
    end do
    call close_new(file, unit)
  end subroutine write_state_csv

  subroutine write_summary(file)
    character(len=*), intent(in) :: file
    integer :: unit, s
    character(len=:), allocatable :: settings
    settings = case_json(case)
    call open_new(file, unit)
    write (unit, '(a)') '{"front_end": "fortran", "case": "' // path // '",'
    write (unit, '(a)') ' "outcome": "' // trim(outcome) // '",'
    write (unit, '(a, i0, a, i0, a, i0, a)') ' "steps": ', step, &
      ', "particles": ', case%n_total, ', "threads": ', threads, ','
    write (unit, '(a)') ' "wall_seconds": ' // trim(number_json(seconds)) // ','
    write (unit, '(a)') ' "particle_steps_per_second": ' &
      // trim(number_json(real(step, dp) * case%n_total / max(seconds, 1.0e-9_dp))) // ','
    write (unit, '(a)') ' "snapshots": ['
    do s = 1, n_done
      write (unit, '(a, i0, a)') '  {"t": ' // trim(number_json(snap_t(s))) &
        // ', "step": ', snap_step(s), ', "l2": ' // trim(number_json(l2(s))) &
        // ', "linf": ' // trim(number_json(linf(s))) &
        // ', "change": ' // trim(number_json(changes(s))) &
        // trim(merge('}, ', '}  ', s < n_done))
    end do
    write (unit, '(a)') ' ],'
    ! The settings and derived objects, without case_json's outer braces.
    write (unit, '(a)') ' ' // settings(2:len(settings) - 1) // '}'
    call close_new(file, unit)
  end subroutine write_summary

end program sphchannel_fortran
