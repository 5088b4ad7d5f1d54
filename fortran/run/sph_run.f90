!> A run from rest (or from a checkpoint) to t_end: the one driver both
!> front ends use.
!>
!>   call start_run(run, case, out_dir, front_end, files, restart, status, message)
!>   do
!>     call step_run(run, max_seconds, event)
!>     ! print run%line for event_snapshot, event_finished, event_unstable
!>   end do until event is finished, unstable, interrupted or failed
!>
!> step_run advances to the next snapshot, or for at most max_seconds of
!> wall time (0: no limit) and returns event_chunk, so that a front end can
!> show progress or handle an interrupt (interrupt_run) in between; where
!> the stepping is cut changes no number. With files, the run writes its
!> folder: profiles.csv grows with each snapshot and forces.csv with the
!> force history (under their temporary names until the run ends), particles_NNNN.vtu and particles.pvd at t = 0 and
!> each snapshot, checkpoint.sphc every checkpoint_interval and at the end,
!> summary.json at the end, and on a blow-up diagnosis.json and
!> last_good_state.csv.
module sph_run
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_packing_store, only: pack_around_bodies, packing_text
  use sph_particles, only: initial_state, copy_state, add_fluid_particles
  use sph_solids, only: solids_of, set_solid_motion
  use sph_periodic, only: wrap_periodic
  use sph_time_stepping, only: start_stepper, advance, record_forces
  use sph_stability, only: find_blow_up
  use sph_reduction, only: expand_particles
  use sph_schedule, only: output_schedule, steps_to
  use sph_record, only: snapshot_record_t
  use sph_measures, only: measure_snapshot
  use sph_checkpoint, only: checkpoint_t, read_checkpoint
  use sph_files, only: discard_output, write_line, folder_of
  use sph_output, only: profile_header_of, force_header
  use sph_threads, only: most_used_threads
  use sph_run_state, only: run_t, add_warning, clock, seconds_since
  use sph_restart, only: restart_case, check_restart, keep_scheduled
  use sph_run_files, only: prepare_folder, continue_record, write_snapshot_files, &
    write_series_file, save_checkpoint, write_files, write_blow_up_files, write_force_rows, &
    steps_per_second
  use sph_text, only: number_text, int_text, sci, column
  implicit none
  private
  public :: run_t, start_run, step_run, interrupt_run, fluid_state, restart_case, add_fluid
  public :: event_chunk, event_snapshot, event_finished, event_unstable, event_failed, &
    event_interrupted

  !> What step_run and interrupt_run return.
  integer, parameter :: event_chunk = 0        !< time is up, no snapshot yet
  integer, parameter :: event_snapshot = 1     !< a snapshot was taken (run%line)
  integer, parameter :: event_finished = 2     !< done: completed or steady (run%line)
  integer, parameter :: event_unstable = 3     !< blew up (run%diagnosis, run%line)
  integer, parameter :: event_failed = 4       !< a file could not be written (run%line)
  integer, parameter :: event_interrupted = 5  !< stopped with a checkpoint (run%line)

contains

  !> Sets up a run of `case`, at rest or (restart /= '') from a checkpoint.
  !> With files, the folder out_dir is made (and checked writable) before
  !> any step; a restart continues the record of the checkpoint's run
  !> (continue_record). status 0, or a refusal (sph_refusals) with a one-line message.
  subroutine start_run(run, case, out_dir, front_end, files, restart, status, message)
    type(run_t), intent(out) :: run
    type(case_t), intent(in) :: case
    character(len=*), intent(in) :: out_dir, front_end, restart
    logical, intent(in) :: files
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(checkpoint_t) :: checkpoint
    integer(8) :: t0
    integer :: kept_series

    run%case = case
    run%out_dir = out_dir
    run%front_end = front_end
    run%files = files
    run%outcome = 'running'
    run%line = ''
    run%warning = ''
    run%warnings = ''
    run%restarted_from = restart
    run%checkpoint = ''
    run%signal = ''
    call output_schedule(case, run%out_steps, run%out_times)
    allocate (run%records(size(run%out_steps)))
    if (len(restart) > 0) then
      call read_checkpoint(restart, checkpoint, status, message)
      if (status == 0) call check_restart(case, restart, checkpoint, status, message)
      if (status /= 0) return
      run%warnings = checkpoint%warnings
      call keep_scheduled(run, checkpoint)
    end if
    if (files) then
      kept_series = 0
      if (len(restart) > 0) kept_series = size(run%series_times)
      call prepare_folder(run, len(restart) > 0, kept_series, status, message)
      if (status /= 0) return
    end if
    t0 = clock()
    if (len(restart) > 0) then
      run%state = checkpoint%state
      run%state%solids = solids_of(case)
      call set_solid_motion(case, run%state%solids, run%state%step * case%dt_used)
      run%u_last = checkpoint%u_last
      run%v_last = checkpoint%v_last
      run%watch_reported = checkpoint%watch%warned
      run%force_rows = checkpoint%force_rows
    else
      allocate (run%series_times(0), run%series_listed(0))
      call initial_state(case, run%state)
      call pack_around_bodies(case, run%state)
      run%u_last = run%state%u(:run%state%n_fluid)
      run%v_last = run%state%v(:run%state%n_fluid)
    end if
    run%start_step = run%state%step
    run%next_out = 1 + count(run%out_steps <= run%state%step)
    call schedule_checkpoint(run)
    call start_stepper(case, run%state, run%work, rates_known=len(restart) > 0)
    if (len(restart) > 0) then
      run%work%watch = checkpoint%watch
      run%work%mach_warned = checkpoint%mach_warned
      run%mach_reported = checkpoint%mach_warned
      ! (euler evaluated them again, to the same numbers; kdk cannot.)
      run%work%forces = checkpoint%forces
      run%work%torques = checkpoint%torques
    else
      call record_forces(case, run%state, run%work)     ! the row of t = 0
    end if
    run%threads = most_used_threads(run%work%tuner)
    run%wall_seconds = seconds_since(t0)
    if (.not. files) return
    if (len(restart) > 0) then
      call continue_record(run, folder_of(restart), status, message)
    else
      if (case%write_profiles) call write_line(run%profiles, &
        profile_header_of(run%case%exact_known))
      call write_line(run%forces, force_header(run%state%solids))
    end if
    if (status == 0) call write_force_rows(run, status, message)
    if (status == 0 .and. case%write_vtk .and. len(restart) == 0) &
      call write_series_file(run, status, message)
    if (status /= 0) then
      call discard_output(run%profiles)
      call discard_output(run%forces)
    end if
  end subroutine start_run







  !> The step of the next periodic checkpoint after the current one (0: none).
  subroutine schedule_checkpoint(run)
    type(run_t), intent(inout) :: run
    integer :: m
    run%next_checkpoint = 0
    if (.not. (run%files .and. run%case%checkpoint_interval > 0)) return
    m = int(run%state%step * run%case%dt_used / run%case%checkpoint_interval)
    do
      m = m + 1
      run%next_checkpoint = steps_to(m * run%case%checkpoint_interval, run%case%dt_used)
      if (run%next_checkpoint > run%state%step) exit
    end do
    if (run%next_checkpoint >= run%case%n_steps) run%next_checkpoint = 0
  end subroutine schedule_checkpoint

  !> Advances to the next snapshot, or for at most max_seconds (0: no
  !> limit). See the module header for the events.
  subroutine step_run(run, max_seconds, event)
    type(run_t), intent(inout) :: run
    real(dp), intent(in) :: max_seconds
    integer, intent(out) :: event
    integer(8) :: t0, deadline, rate
    integer :: status, target
    character(len=:), allocatable :: message

    run%line = ''
    if (run%warning_shown) run%warning = ''
    run%warning_shown = .true.
    if (run%outcome /= 'running') then
      event = outcome_event(run%outcome)
      return
    end if
    if (run%steady) then
      call finish(run, 'steady', event)
      return
    end if
    if (run%next_out > size(run%out_steps)) then
      call finish(run, 'completed', event)
      return
    end if
    t0 = clock()
    deadline = 0
    if (max_seconds > 0) then
      call system_clock(count_rate=rate)
      deadline = t0 + max(1_8, int(max_seconds * rate, 8))
    end if
    target = run%out_steps(run%next_out)
    if (run%next_checkpoint > 0) target = min(target, run%next_checkpoint)
    call advance(run%case, run%state, run%work, target, deadline, status, run%diagnosis)
    run%wall_seconds = run%wall_seconds + seconds_since(t0)
    ! Every snapshot's step has its row of forces.csv.
    if (status == 0 .and. run%state%step == run%out_steps(run%next_out)) &
      call record_forces(run%case, run%state, run%work)
    if (status == 0) call write_force_rows(run, status, message)
    if (status /= 0 .and. status /= 3) then
      call fail(run, message, event)
      return
    end if
    run%threads = most_used_threads(run%work%tuner)
    if (run%work%mach_warned .and. .not. run%mach_reported) then
      run%mach_reported = .true.
      call add_warning(run, run%work%mach_message)
    end if
    if (run%work%watch%warned .and. .not. run%watch_reported) then
      run%watch_reported = .true.
      call add_warning(run, run%work%watch%message)
    end if
    if (status /= 0) then
      call blow_up(run, event)
      return
    end if
    event = event_chunk
    if (run%state%step < target) return
    if (run%state%step == run%next_checkpoint) then
      call save_checkpoint(run, status, message)
      if (status /= 0) then
        call fail(run, message, event)
        return
      end if
      call schedule_checkpoint(run)
    end if
    if (run%state%step == run%out_steps(run%next_out)) then
      call take_snapshot(run, status, message)
      event = event_snapshot
      if (status /= 0) call fail(run, message, event)
    end if
  end subroutine step_run

  !> Stops the run where it is (a front end's interrupt, or a signal it
  !> caught): with files, a checkpoint at the current step, the snapshots so
  !> far and the summary with outcome 'interrupted' and the signal. A state
  !> that fails the blow-up checks is reported as the blow-up it is instead.
  subroutine interrupt_run(run, signal, event)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: signal   !< the signal's name ('SIGTERM'), or ''
    integer, intent(out) :: event
    integer :: status

    run%line = ''
    if (run%outcome /= 'running') then
      event = outcome_event(run%outcome)
      return
    end if
    call find_blow_up(run%case, run%state, status, run%diagnosis)
    if (status /= 0) then
      call copy_state(run%work%good, run%state)
      call blow_up(run, event)
      return
    end if
    run%outcome = 'interrupted'
    run%signal = signal
    event = event_interrupted
    call close_record(run, event)
    if (event == event_failed) return
    run%line = 'interrupted'
    if (len(signal) > 0) run%line = run%line // ' by ' // signal
    run%line = run%line // ' at t = ' // number_text(run%state%step * run%case%dt_used) &
      // ' s, step ' // int_text(run%state%step)
    if (run%files) run%line = run%line // '; continue with --restart ' // run%checkpoint
  end subroutine interrupt_run

  !> The fluid as it is now, in the case's nx columns.
  subroutine fluid_state(run, x, y, u, v, rho, p)
    type(run_t), intent(in) :: run
    real(dp), allocatable, intent(out) :: x(:), y(:), u(:), v(:), rho(:), p(:)
    integer, allocatable :: kind(:)
    call expand_particles(run%case, run%state, .true., x, y, u, v, rho, p, kind)
  end subroutine fluid_state

  !> Fluid particles entering the run between steps, at (x, y) with
  !> velocity (u, v), density rho0 and a lattice particle's mass (as an
  !> inflow would add them; the tests use it to change the counts). x is
  !> taken into the period; status 2 (and nothing added) for a y outside
  !> the channel, or a run that steps one column for the lattice (its
  !> particles stand for rows). The next step rebuilds the neighbour list
  !> and grows the scratch.
  subroutine add_fluid(run, x, y, u, v, status)
    type(run_t), intent(inout) :: run
    real(dp), intent(in) :: x(:), y(:), u(:), v(:)
    integer, intent(out) :: status
    real(dp) :: inside(size(x))
    integer :: crossed(size(x))

    status = 2
    associate (c => run%case)
      if (c%columns /= c%nx) return
      if (.not. c%periodic_y .and. any(y <= 0 .or. y >= c%height)) return
      inside = x
      crossed = 0
      call wrap_periodic(inside, c%period, crossed)
      call add_fluid_particles(run%state, inside, y, u, v, c%rho0, c%rho0 * c%dx**2)
    end associate
    run%u_last = [run%u_last, u]
    run%v_last = [run%v_last, v]
    ! The last good state is this one (a blow-up goes back to it).
    call copy_state(run%state, run%work%good)
    status = 0
  end subroutine add_fluid


  subroutine take_snapshot(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    integer :: nf

    status = 0
    message = ''
    nf = run%state%n_fluid
    run%n_done = run%n_done + 1
    run%next_out = run%next_out + 1
    if (run%n_done > 1) then
      run%records(run%n_done) = measure_snapshot(run%case, run%state, run%u_last, &
        run%v_last, run%out_times(run%next_out - 1), run%work%forces, run%work%torques, &
        run%records(run%n_done - 1))
    else
      run%records(run%n_done) = measure_snapshot(run%case, run%state, run%u_last, &
        run%v_last, run%out_times(run%next_out - 1), run%work%forces, run%work%torques)
    end if
    associate (record => run%records(run%n_done))
      run%u_last = run%state%u(:nf)
      run%v_last = run%state%v(:nf)
      run%line = snapshot_line(run%case, record)
      ! Steady: the velocity changed by less than steady_tol V_ref over the
      ! interval (not at the last snapshot: the run ends there anyway).
      run%steady = run%case%steady_tol > 0 .and. record%change < run%case%steady_tol &
        .and. run%next_out <= size(run%out_steps)
    end associate
    if (run%files) call write_snapshot_files(run, status, message)
  end subroutine take_snapshot





  !> The line both front ends print for a snapshot: the errors against the
  !> exact solution or, with a body (no exact solution), the flow rate, K of
  !> an array and the force on each body (and its torque if a body moves).
  function snapshot_line(c, record) result(line)
    type(case_t), intent(in) :: c
    type(snapshot_record_t), intent(in) :: record
    character(len=:), allocatable :: line, step
    integer :: k
    step = int_text(record%step)
    if (len(step) < 8) step = repeat(' ', 8 - len(step)) // step
    if (.not. c%exact_known) then
      line = 't = ' // column(record%t, 10, 5) // ' s  step ' // step // '  Q = ' &
        // sci(record%flow_rate) // ' m^2/s'
      if (record%drag_coefficient == record%drag_coefficient) &
        line = line // '  K = ' // column(record%drag_coefficient, 10, 6)
      do k = 1, size(record%body_forces, 2)
        line = line // '  F'
        if (size(record%body_forces, 2) > 1) line = line // int_text(k)
        line = line // ' = (' // sci(record%body_forces(1, k)) // ', ' &
          // sci(record%body_forces(2, k)) // ') N/m'
        if (c%bodies_move) line = line // ' T = ' // sci(record%body_torques(k)) // ' N m/m'
      end do
      if (record%wall_friction_bottom == record%wall_friction_bottom) &
        line = line // '  walls x ' // sci(record%wall_friction_bottom) // ', ' &
          // sci(record%wall_friction_top) // ' N/m'
      line = line // '  change ' // change_text(record%change)
      return
    end if
    line = 't = ' // column(record%t, 10, 5) // ' s  step ' // step &
      // '  L2 = ' // column(100 * record%l2, 9, 5) // ' %  Linf = ' &
      // column(100 * record%linf, 9, 5) // ' %  change ' // change_text(record%change) &
      // '  tau_w ' // column(100 * record%tau_error, 9, 4) // ' %  Q ' &
      // column(100 * record%flow_rate_error, 9, 4) // ' %'
  end function snapshot_line

  !> The velocity change as 9 characters, 8.00E-02 (no asterisks for any value).
  function change_text(change) result(text)
    real(dp), intent(in) :: change
    character(len=:), allocatable :: text
    character(len=16) :: buffer
    if (abs(change) < 1.0e99_dp) then
      write (buffer, '(es9.2)') change
      text = buffer(:9)
    else
      text = column(change, 9, 2)
    end if
  end function change_text

  !> Completed or steady: the last checkpoint, profiles.csv and summary.json.
  subroutine finish(run, outcome, event)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: outcome
    integer, intent(out) :: event

    run%outcome = outcome
    event = event_finished
    call close_record(run, event)
    if (event == event_failed) return
    run%line = timing_line(run)
    if (outcome == 'steady' .and. run%case%exact_known) run%line = 'steady: the velocity' &
      // ' changed by less than ' // number_text(run%case%steady_tol) // ' V_ref over the' &
      // ' last output interval' // achar(10) // run%line
    if (outcome == 'steady' .and. .not. run%case%exact_known) run%line = 'steady: the flow' &
      // ' rate and the body forces changed by less than ' // number_text(run%case%steady_tol) &
      // ' (relative) over the last output interval' // achar(10) // run%line
  end subroutine finish

  !> The end of a run that stops in good order (finished, interrupted): with
  !> files, the checkpoint at its step, profiles.csv and summary.json; a file
  !> that cannot be written turns the event into event_failed.
  subroutine close_record(run, event)
    type(run_t), intent(inout) :: run
    integer, intent(inout) :: event
    character(len=:), allocatable :: message
    integer :: status
    if (.not. run%files) return
    call save_checkpoint(run, status, message)
    if (status == 0) call write_files(run, status, message)
    if (status /= 0) call fail(run, message, event)
  end subroutine close_record

  !> The blow-up: the state is the last good one. Writes, with files,
  !> last_good_state.csv, diagnosis.json, the snapshots taken so far and
  !> the summary.
  subroutine blow_up(run, event)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: event
    character(len=:), allocatable :: message
    integer :: status

    run%outcome = 'unstable'
    event = event_unstable
    if (run%files) then
      call write_blow_up_files(run, status, message)
      if (status /= 0) then
        call fail(run, message, event)
        return
      end if
    end if
    run%line = run%diagnosis%message
  end subroutine blow_up


  !> A file could not be written: nothing half-written stays behind.
  subroutine fail(run, message, event)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: message
    integer, intent(out) :: event
    run%outcome = 'failed'
    call discard_output(run%profiles)
    call discard_output(run%forces)
    run%line = message
    event = event_failed
  end subroutine fail

  integer function outcome_event(outcome) result(event)
    character(len=*), intent(in) :: outcome
    select case (outcome)
    case ('unstable')
      event = event_unstable
    case ('failed')
      event = event_failed
    case ('interrupted')
      event = event_interrupted
    case default
      event = event_finished
    end select
  end function outcome_event

  !> The speed of this run: only the steps it took (a restart's after its
  !> checkpoint), on the thread count most of them took.
  function timing_line(run) result(line)
    type(run_t), intent(in) :: run
    character(len=:), allocatable :: line
    integer :: steps
    steps = run%state%step - run%start_step
    line = 'wall time ' // number_text(run%wall_seconds) // ' s, ' // int_text(steps) &
      // merge(' step ', ' steps', steps == 1)
    if (run%start_step > 0) line = line // ' from step ' // int_text(run%start_step)
    if (steps > 0) then
      line = line // ', ' // sci(steps_per_second(run)) // ' particle-steps/s on ' &
        // int_text(run%threads) // trim(merge(' thread ', ' threads', run%threads == 1))
    end if
    line = line // packing_text(run%state%packing)
  end function timing_line

end module sph_run
