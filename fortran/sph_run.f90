!> A run from rest to t_end: the one driver both front ends use.
!>
!>   call start_run(run, case, out_dir, front_end, files, status, message)
!>   do
!>     call step_run(run, max_seconds, event)
!>     ! print run%line for event_snapshot, event_finished, event_unstable
!>   end do until event is finished, unstable or failed
!>
!> step_run advances to the next snapshot, or for at most max_seconds of
!> wall time (0: no limit) and returns event_chunk, so that a front end can
!> show progress or handle an interrupt in between; where the stepping is
!> cut changes no number. With files, the run writes its folder through
!> sph_output: profiles.csv grows with each snapshot (under its temporary
!> name until the run ends), summary.json at the end, and on a blow-up
!> diagnosis.json and last_good_state.csv.
module sph_run
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_particles, only: state_t, initial_state
  use sph_time_stepping, only: stepper_t, start_stepper, advance, diagnosis_len
  use sph_schedule, only: output_schedule
  use sph_exact, only: exact_velocity, velocity_errors
  use sph_output, only: profile_header, write_profile_rows, write_state_file, &
    write_text_file, summary_json, snapshot_record_t
  use sph_files, only: output_file_t, open_output, write_line, close_output, &
    discard_output, make_folders, remove_file
  use sph_provenance, only: provenance_json, thread_count
  use sph_text, only: number_text
  implicit none
  private
  public :: run_t, start_run, step_run, fluid_state
  public :: event_chunk, event_snapshot, event_finished, event_unstable, event_failed

  !> What step_run returns.
  integer, parameter :: event_chunk = 0     !< time is up, no snapshot yet
  integer, parameter :: event_snapshot = 1  !< a snapshot was taken (run%line)
  integer, parameter :: event_finished = 2  !< done: completed or steady (run%line)
  integer, parameter :: event_unstable = 3  !< blew up (run%diagnosis, run%line)
  integer, parameter :: event_failed = 4    !< a file could not be written (run%line)

  type :: run_t
    type(case_t) :: case
    type(state_t) :: state
    type(stepper_t) :: work
    integer, allocatable :: out_steps(:)
    integer :: n_done = 0                        !< snapshots taken
    logical :: steady = .false.                  !< steady_tol was met
    type(snapshot_record_t), allocatable :: records(:)
    real(dp), allocatable :: u_last(:), v_last(:)  !< fluid at the last snapshot
    character(len=:), allocatable :: outcome     !< running, completed, steady, unstable, failed
    character(len=diagnosis_len) :: diagnosis = ''
    character(len=:), allocatable :: line        !< what the front end prints
    logical :: files = .false.
    character(len=:), allocatable :: out_dir, front_end
    type(output_file_t) :: profiles
    real(dp) :: wall_seconds = 0                 !< stepping only
    real(dp) :: write_seconds = 0                !< writing files
    integer :: threads = 1
  end type run_t

contains

  !> Sets up a run of `case` at rest. With files, the folder out_dir is made
  !> (and checked writable) before any step. status 0, or 2 with a message.
  subroutine start_run(run, case, out_dir, front_end, files, status, message)
    type(run_t), intent(out) :: run
    type(case_t), intent(in) :: case
    character(len=*), intent(in) :: out_dir, front_end
    logical, intent(in) :: files
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    integer(8) :: t0
    integer :: nf

    run%case = case
    run%out_dir = out_dir
    run%front_end = front_end
    run%files = files
    run%outcome = 'running'
    run%line = ''
    run%threads = thread_count()
    status = 0
    message = ''
    if (files) then
      call prepare_folder(run, status, message)
      if (status /= 0) return
    end if
    t0 = clock()
    call initial_state(case, run%state)
    call output_schedule(case, run%out_steps)
    allocate (run%records(size(run%out_steps)))
    nf = case%n_fluid
    run%u_last = run%state%u(:nf)
    run%v_last = run%state%v(:nf)
    call start_stepper(case, run%state, run%work, .false.)
    run%wall_seconds = seconds_since(t0)
  end subroutine start_run

  !> Makes the folder, removes the files an earlier run's other outcome
  !> left (they would mislead), and opens profiles.csv (or probes that the
  !> folder can be written).
  subroutine prepare_folder(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: probe
    logical :: ok

    call make_folders(run%out_dir, status, message)
    if (status /= 0) return
    call remove_file(run%out_dir // '/diagnosis.json')
    call remove_file(run%out_dir // '/last_good_state.csv')
    call remove_file(run%out_dir // '/profiles.csv')
    call remove_file(run%out_dir // '/profiles.png')
    if (run%case%write_profiles) then
      call open_output(run%profiles, run%out_dir // '/profiles.csv', .false.)
      call write_line(run%profiles, profile_header)
      ok = run%profiles%ok
      message = run%profiles%message
    else
      call open_output(probe, run%out_dir // '/summary.json', .false.)
      ok = probe%ok
      message = probe%message
      call discard_output(probe)
    end if
    status = merge(0, 2, ok)
    if (ok) message = ''
  end subroutine prepare_folder

  !> Advances to the next snapshot, or for at most max_seconds (0: no
  !> limit). See the module header for the events.
  subroutine step_run(run, max_seconds, event)
    type(run_t), intent(inout) :: run
    real(dp), intent(in) :: max_seconds
    integer, intent(out) :: event
    integer(8) :: t0, deadline, rate
    integer :: status, target

    run%line = ''
    if (run%outcome /= 'running') then
      event = event_finished
      if (run%outcome == 'unstable') event = event_unstable
      if (run%outcome == 'failed') event = event_failed
      return
    end if
    if (run%steady) then
      call finish(run, 'steady', event)
      return
    end if
    if (run%n_done == size(run%out_steps)) then
      call finish(run, 'completed', event)
      return
    end if
    t0 = clock()
    deadline = 0
    if (max_seconds > 0) then
      call system_clock(count_rate=rate)
      deadline = t0 + max(1_8, int(max_seconds * rate, 8))
    end if
    target = run%out_steps(run%n_done + 1)
    call advance(run%case, run%state, run%work, target, deadline, status, run%diagnosis)
    run%wall_seconds = run%wall_seconds + seconds_since(t0)
    if (status /= 0) then
      call blow_up(run, event)
      return
    end if
    if (run%state%step < target) then
      event = event_chunk
      return
    end if
    call take_snapshot(run)
    event = event_snapshot
    if (run%files .and. run%case%write_profiles) then
      if (.not. run%profiles%ok) call fail(run, run%profiles%message, event)
    end if
  end subroutine step_run

  !> The fluid as it is now (the arrays are of n_fluid).
  subroutine fluid_state(run, x, y, u, v, rho, p)
    type(run_t), intent(in) :: run
    real(dp), intent(out) :: x(:), y(:), u(:), v(:), rho(:), p(:)
    integer :: nf
    nf = run%case%n_fluid
    x = run%state%x(:nf); y = run%state%y(:nf); u = run%state%u(:nf)
    v = run%state%v(:nf); rho = run%state%rho(:nf); p = run%state%p(:nf)
  end subroutine fluid_state

  subroutine take_snapshot(run)
    type(run_t), intent(inout) :: run
    integer :: nf
    real(dp) :: t
    real(dp), allocatable :: u_exact(:)
    integer(8) :: t0

    nf = run%case%n_fluid
    run%n_done = run%n_done + 1
    t = run%state%step * run%case%dt_used
    associate (c => run%case, s => run%state, record => run%records(run%n_done))
      record%t = t
      record%step = s%step
      call velocity_errors(c%height, c%nu, c%body_force, c%u_bottom, c%u_top, c%v_ref, &
        s%y(:nf), s%u(:nf), t, record%l2, record%linf)
      record%change = sqrt(maxval((s%u(:nf) - run%u_last)**2 &
        + (s%v(:nf) - run%v_last)**2)) / c%v_ref
      run%u_last = s%u(:nf)
      run%v_last = s%v(:nf)
      run%line = snapshot_line(record)
      ! Steady: the velocity changed by less than steady_tol V_ref over the
      ! interval (not at the last snapshot: the run ends there anyway).
      run%steady = c%steady_tol > 0 .and. record%change < c%steady_tol &
        .and. run%n_done < size(run%out_steps)
      if (run%files .and. c%write_profiles) then
        t0 = clock()
        allocate (u_exact(nf))
        call exact_velocity(c%height, c%nu, c%body_force, c%u_bottom, c%u_top, &
          s%y(:nf), t, u_exact)
        call write_profile_rows(run%profiles, t, s%x(:nf), s%y(:nf), s%u(:nf), &
          s%v(:nf), s%rho(:nf), s%p(:nf), u_exact)
        run%write_seconds = run%write_seconds + seconds_since(t0)
      end if
    end associate
  end subroutine take_snapshot

  !> The line both front ends print for a snapshot.
  function snapshot_line(record) result(line)
    type(snapshot_record_t), intent(in) :: record
    character(len=:), allocatable :: line
    character(len=128) :: buffer
    write (buffer, '(a, f10.5, a, i8, a, f9.5, a, f9.5, a, es9.2)') 't = ', record%t, &
      ' s  step ', record%step, '  L2 = ', 100 * record%l2, ' %  Linf = ', &
      100 * record%linf, ' %  change ', record%change
    line = trim(buffer)
  end function snapshot_line

  !> Completed or steady: closes profiles.csv and writes summary.json.
  subroutine finish(run, outcome, event)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: outcome
    integer, intent(out) :: event
    character(len=:), allocatable :: message
    logical :: ok

    run%outcome = outcome
    event = event_finished
    if (run%files) then
      call write_files(run, ok, message)
      if (.not. ok) then
        call fail(run, message, event)
        return
      end if
    end if
    run%line = timing_line(run)
    if (outcome == 'steady') run%line = 'steady: the velocity changed by less than ' &
      // number_text(run%case%steady_tol) // ' V_ref over the last output interval' &
      // achar(10) // run%line
  end subroutine finish

  !> The blow-up: the state is the last good one. Writes, with files,
  !> last_good_state.csv, diagnosis.json, the snapshots taken so far and
  !> the summary.
  subroutine blow_up(run, event)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: event
    character(len=:), allocatable :: message
    logical :: ok
    integer :: nf
    integer(8) :: t0

    run%outcome = 'unstable'
    event = event_unstable
    if (run%files) then
      t0 = clock()
      nf = run%case%n_fluid
      associate (s => run%state)
        call write_state_file(run%out_dir // '/last_good_state.csv', &
          s%step * run%case%dt_used, s%x(:nf), s%y(:nf), s%u(:nf), s%v(:nf), &
          s%rho(:nf), s%p(:nf), ok, message)
      end associate
      if (ok) call write_text_file(run%out_dir // '/diagnosis.json', trim(run%diagnosis), &
        ok, message)
      run%write_seconds = run%write_seconds + seconds_since(t0)
      if (ok) call write_files(run, ok, message)
      if (.not. ok) then
        call fail(run, message, event)
        return
      end if
    end if
    run%line = diagnosis_message(run%diagnosis)
  end subroutine blow_up

  !> profiles.csv (kept if any snapshot was taken) and summary.json.
  subroutine write_files(run, ok, message)
    type(run_t), intent(inout) :: run
    logical, intent(out) :: ok
    character(len=:), allocatable, intent(out) :: message
    integer(8) :: t0

    t0 = clock()
    ok = .true.
    message = ''
    if (run%case%write_profiles) then
      if (run%n_done > 0) then
        call close_output(run%profiles, ok, message)
      else
        call discard_output(run%profiles)
      end if
    end if
    if (ok) call write_text_file(run%out_dir // '/summary.json', summary_json(run%case, &
      run%front_end, run%outcome, run%state%step, run%threads, run%wall_seconds, &
      run%write_seconds, run%records(:run%n_done), provenance_json()), ok, message)
    run%write_seconds = run%write_seconds + seconds_since(t0)
  end subroutine write_files

  !> A file could not be written: nothing half-written stays behind.
  subroutine fail(run, message, event)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: message
    integer, intent(out) :: event
    run%outcome = 'failed'
    call discard_output(run%profiles)
    run%line = message
    event = event_failed
  end subroutine fail

  function timing_line(run) result(line)
    type(run_t), intent(in) :: run
    character(len=:), allocatable :: line
    character(len=160) :: buffer
    write (buffer, '(a, a, i0, a, es10.3, a, i0, a)') 'wall time ' &
      // number_text(run%wall_seconds), ' s, ', run%state%step, ' steps, ', &
      real(run%state%step, dp) * run%case%n_total / max(run%wall_seconds, 1.0e-9_dp), &
      ' particle-steps/s on ', run%threads, ' threads'
    line = trim(buffer)
  end function timing_line

  !> The "message" field of a diagnosis (sph_stability writes it last).
  function diagnosis_message(json) result(text)
    character(len=*), intent(in) :: json
    character(len=:), allocatable :: text
    integer :: first
    first = index(json, '"message": "') + len('"message": "')
    text = json(first:len_trim(json) - 2)
  end function diagnosis_message

  integer(8) function clock()
    call system_clock(clock)
  end function clock

  real(dp) function seconds_since(t0)
    integer(8), intent(in) :: t0
    integer(8) :: now, rate
    call system_clock(now, rate)
    seconds_since = real(now - t0, dp) / rate
  end function seconds_since

end module sph_run
