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
!> folder: profiles.csv grows with each snapshot (under its temporary name
!> until the run ends), particles_NNNN.vtu and particles.pvd at t = 0 and
!> each snapshot, checkpoint.sphc every checkpoint_interval and at the end,
!> summary.json at the end, and on a blow-up diagnosis.json and
!> last_good_state.csv.
module sph_run
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_case, only: load_case, case_text
  use sph_settings, only: setting_count, setting_names, setting_value, setting_restart
  use sph_particles, only: state_t, initial_state, copy_state
  use sph_drive, only: drive_of, wall_speed_at
  use sph_flow_measures, only: wall_shear_estimate, flow_rate_estimate
  use sph_time_stepping, only: stepper_t, start_stepper, advance, diagnosis_len
  use sph_stability, only: find_blow_up, row_spread
  use sph_reduction, only: expand_particles
  use sph_schedule, only: output_schedule, steps_to
  use sph_exact, only: exact_velocity, velocity_errors, exact_wall_shear, exact_flow_rate
  use sph_output, only: profile_header, write_profile_rows, write_state_file, &
    write_text_file, summary_json, snapshot_record_t
  use sph_vtk, only: write_vtu, write_pvd, vtu_name
  use sph_checkpoint, only: checkpoint_t, write_checkpoint, read_checkpoint
  use sph_files, only: output_file_t, open_output, write_line, close_output, &
    discard_output, make_folders, remove_file, file_exists, copy_lines, folder_of, same_path
  use sph_threads, only: most_used_threads
  use sph_provenance, only: provenance_json
  use sph_build_info, only: build_version
  use sph_text, only: number_text, int_text, json_string, sci, column
  implicit none
  private
  public :: run_t, start_run, step_run, interrupt_run, fluid_state, restart_case
  public :: event_chunk, event_snapshot, event_finished, event_unstable, event_failed, &
    event_interrupted

  !> What step_run and interrupt_run return.
  integer, parameter :: event_chunk = 0        !< time is up, no snapshot yet
  integer, parameter :: event_snapshot = 1     !< a snapshot was taken (run%line)
  integer, parameter :: event_finished = 2     !< done: completed or steady (run%line)
  integer, parameter :: event_unstable = 3     !< blew up (run%diagnosis, run%line)
  integer, parameter :: event_failed = 4       !< a file could not be written (run%line)
  integer, parameter :: event_interrupted = 5  !< stopped with a checkpoint (run%line)

  !> The figures the Python front end draws (python/sphchannel/plots.py),
  !> as <name>.png: a run removes those of an earlier run of its folder.
  character(len=*), parameter :: figure_names(4) = [character(len=9) :: 'profiles', &
    'errors', 'history', 'particles']

  type :: run_t
    type(case_t) :: case
    type(state_t) :: state
    type(stepper_t) :: work
    integer, allocatable :: out_steps(:)
    real(dp), allocatable :: out_times(:)         !< the times asked for (sph_schedule)
    integer :: next_out = 1                      !< the next snapshot, in out_steps
    integer :: n_done = 0                        !< snapshots taken by this run
    type(snapshot_record_t), allocatable :: records(:)
    real(dp), allocatable :: u_last(:), v_last(:)  !< fluid at the last snapshot
    logical :: steady = .false.                  !< steady_tol was met
    integer :: next_checkpoint = 0               !< step of the next periodic checkpoint
    character(len=:), allocatable :: outcome     !< running, completed, steady, unstable,
                                                 !< interrupted, failed
    character(len=diagnosis_len) :: diagnosis = ''
    character(len=:), allocatable :: line        !< what the front end prints
    character(len=:), allocatable :: warning     !< warnings to print now, a line each
                                                 !< ('' for none)
    logical :: warning_shown = .false.           !< a step_run has returned run%warning
                                                 !< (those of start_run wait for the first)
    logical :: watch_reported = .false.          !< the early warning is in warnings
    character(len=:), allocatable :: warnings    !< every warning of the run, as JSON strings
    logical :: files = .false.
    character(len=:), allocatable :: out_dir, front_end, restarted_from, checkpoint
    type(output_file_t) :: profiles
    real(dp), allocatable :: series_times(:)     !< every VTK file of the series so far
    logical, allocatable :: series_listed(:)     !< ... and whether particles.pvd lists it
    real(dp) :: wall_seconds = 0                 !< stepping only
    real(dp) :: write_seconds = 0                !< writing files
    integer :: threads = 1                       !< the count most steps took
    integer :: start_step = 0                    !< where this run started (a restart's)
    character(len=:), allocatable :: signal      !< the signal that interrupted it, or ''
  end type run_t

contains

  !> Sets up a run of `case`, at rest or (restart /= '') from a checkpoint.
  !> With files, the folder out_dir is made (and checked writable) before
  !> any step; a restart continues the record of the checkpoint's run
  !> (continue_record). status 0, or 2 with a one-line message.
  subroutine start_run(run, case, out_dir, front_end, files, restart, status, message)
    type(run_t), intent(out) :: run
    type(case_t), intent(in) :: case
    character(len=*), intent(in) :: out_dir, front_end, restart
    logical, intent(in) :: files
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(checkpoint_t) :: checkpoint
    integer(8) :: t0
    integer :: nf, kept_series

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
    nf = case%n_fluid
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
      run%u_last = checkpoint%u_last
      run%v_last = checkpoint%v_last
      run%watch_reported = checkpoint%watch%warned
    else
      allocate (run%series_times(0), run%series_listed(0))
      call initial_state(case, run%state)
      run%u_last = run%state%u(:nf)
      run%v_last = run%state%v(:nf)
    end if
    run%start_step = run%state%step
    run%next_out = 1 + count(run%out_steps <= run%state%step)
    call schedule_checkpoint(run)
    call start_stepper(case, run%state, run%work, rates_known=len(restart) > 0)
    if (len(restart) > 0) run%work%watch = checkpoint%watch
    run%threads = most_used_threads(run%work%tuner)
    run%wall_seconds = seconds_since(t0)
    if (.not. files) return
    if (len(restart) > 0) then
      call continue_record(run, folder_of(restart), status, message)
    else if (case%write_profiles) then
      call write_line(run%profiles, profile_header)
    end if
    if (status == 0 .and. case%write_vtk .and. len(restart) == 0) &
      call write_series_file(run, status, message)
    if (status /= 0) call discard_output(run%profiles)
  end subroutine start_run

  !> The checkpoint's record as far as it follows this run's output times:
  !> a run extended past its t_end took a snapshot (and a VTK file) there
  !> that the longer run's schedule does not have, and continues without it.
  subroutine keep_scheduled(run, checkpoint)
    type(run_t), intent(inout) :: run
    type(checkpoint_t), intent(in) :: checkpoint
    integer :: k, kept
    kept = 0
    do k = 1, min(size(checkpoint%records), size(run%out_steps))
      if (checkpoint%records(k)%step /= run%out_steps(k)) exit
      kept = k
    end do
    run%n_done = kept
    run%records(:kept) = checkpoint%records(:kept)
    ! The series: t = 0, then a file at each snapshot kept.
    run%series_times = checkpoint%series_times(:min(size(checkpoint%series_times), kept + 1))
    allocate (run%series_listed(size(run%series_times)))
    run%series_listed = .true.
    if (kept < count(run%out_steps <= checkpoint%state%step)) call add_warning(run, &
      'warning: the run before the restart took other output times than this one' &
      // ' asks for; the record keeps the ' // int_text(kept) // ' they share')
  end subroutine keep_scheduled

  !> A restart's files begin with the record of the run before it, from
  !> the checkpoint's folder: the first rows of its profiles.csv (one a
  !> fluid particle for each snapshot the checkpoint holds) and, into
  !> another folder, its VTK files. What is missing there is said in a
  !> warning (the summary keeps it), and the record starts at the restart.
  subroutine continue_record(run, earlier, status, message)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: earlier   !< the checkpoint's folder
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: copy
    integer(8) :: wanted, copied
    integer :: k
    logical :: same_folder, missing, ok

    status = 0
    message = ''
    same_folder = same_path(earlier, run%out_dir)
    missing = .false.
    if (run%case%write_profiles) then
      wanted = 1 + int(run%n_done, 8) * run%case%n_fluid_out
      call copy_lines(earlier // '/profiles.csv', run%profiles, wanted, copied)
      if (copied /= wanted) then
        missing = run%n_done > 0
        call discard_output(run%profiles)
        call open_output(run%profiles, run%out_dir // '/profiles.csv', .false.)
        call write_line(run%profiles, profile_header)
      end if
      if (.not. run%profiles%ok) then
        status = 2
        message = run%profiles%message
        return
      end if
    end if
    do k = 1, size(run%series_times)
      if (.not. same_folder .and. file_exists(earlier // '/' // vtu_name(k - 1))) then
        call open_output(copy, run%out_dir // '/' // vtu_name(k - 1), .true.)
        call copy_lines(earlier // '/' // vtu_name(k - 1), copy, -1_8, copied)
        call close_output(copy, ok, message)
        if (.not. ok) then
          status = 2
          return
        end if
      end if
      missing = missing .or. (run%case%write_vtk .and. &
        .not. file_exists(run%out_dir // '/' // vtu_name(k - 1)))
    end do
    run%series_listed = [(file_exists(run%out_dir // '/' // vtu_name(k - 1)), &
      k = 1, size(run%series_times))]
    if (missing) call add_warning(run, 'warning: the files of the run before t = ' &
      // number_text(run%state%step * run%case%dt_used) // ' s are not all in ' // earlier &
      // ' (profiles.csv, particles_NNNN.vtu): this record starts at the restart')
    if (size(run%series_times) > 0 .and. run%case%write_vtk) &
      call write_series_list(run, status, message)
  end subroutine continue_record

  !> The case of a checkpoint (its settings and source) with `overrides`
  !> (key=value lines), for a restart without the case file (the front ends
  !> then write into the checkpoint's folder unless told otherwise). status
  !> 0, or 2 with a one-line message.
  subroutine restart_case(path, overrides, case, status, message)
    character(len=*), intent(in) :: path, overrides
    type(case_t), intent(out) :: case
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(checkpoint_t) :: checkpoint

    call read_checkpoint(path, checkpoint, status, message)
    if (status /= 0) return
    call load_case('', checkpoint%text // achar(10) // overrides, case, status, message, &
      checkpoint%source)
    if (status /= 0) then
      message = 'checkpoint ' // path // ' with these overrides: ' // message
    end if
  end subroutine restart_case

  !> A restart continues the checkpoint's run: its settings must be the
  !> checkpoint's but for those the table marks restart = true, and its end
  !> must not be before.
  subroutine check_restart(case, path, checkpoint, status, message)
    type(case_t), intent(in) :: case
    character(len=*), intent(in) :: path
    type(checkpoint_t), intent(in) :: checkpoint
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(case_t) :: old
    character(len=:), allocatable :: now, then
    integer :: k

    call load_case('', checkpoint%text, old, status, message)
    if (status /= 0) then
      message = 'checkpoint ' // path // ' holds settings this sphchannel refuses: ' // message
      return
    end if
    status = 2
    do k = 1, setting_count
      if (setting_restart(k)) cycle
      now = setting_value(case%settings_t, k, .true.)
      then = setting_value(old%settings_t, k, .true.)
      if (now /= then) then
        message = 'setting ' // trim(setting_names(k)) // ' = ' &
          // setting_value(case%settings_t, k, .false.) // ' differs from the checkpoint''s ' &
          // setting_value(old%settings_t, k, .false.) // ' (' // path // '); a restart may' &
          // ' change only ' // restart_settings()
        return
      end if
    end do
    if (size(checkpoint%state%x) /= case%n_total .or. size(checkpoint%u_last) /= case%n_fluid) then
      message = 'checkpoint ' // path // ' holds ' // int_text(size(checkpoint%state%x)) &
        // ' stepped particles, this run steps ' // int_text(case%n_total) // ' ('
      if (case%columns == case%nx) then
        message = message // 'all ' // int_text(case%nx) // ' columns: ' &
          // case%reduction_note // '); set reduction = ''none'' for both runs'
      else
        message = message // 'one column: ' // case%reduction_note // ')'
      end if
      return
    end if
    if (checkpoint%state%step > case%n_steps) then
      message = 'setting t_end = ' // number_text(case%t_end) // ' is not accepted: expected' &
        // ' at least the checkpoint''s time ' // number_text(checkpoint%state%step &
        * case%dt_used) // ' s (' // path // ')'
      return
    end if
    status = 0
    message = ''
  end subroutine check_restart

  !> The settings a restart may change, as a list for messages.
  function restart_settings() result(text)
    character(len=:), allocatable :: text
    integer :: k
    text = ''
    do k = 1, setting_count
      if (.not. setting_restart(k)) cycle
      if (len(text) > 0) text = text // ', '
      text = text // trim(setting_names(k))
    end do
  end function restart_settings

  !> Makes the folder and removes what an earlier run left that this one
  !> would not replace (it would mislead): its stale temporary files, its
  !> figures (the Python front end draws them again from the whole record),
  !> its blow-up files and, but for a restart into its own folder, its
  !> checkpoint and series. Opens profiles.csv, or probes that the folder
  !> can be written.
  subroutine prepare_folder(run, restart, kept_series, status, message)
    type(run_t), intent(inout) :: run
    logical, intent(in) :: restart
    integer, intent(in) :: kept_series   !< the VTK files the checkpoint's run wrote
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=*), parameter :: run_files(6) = [character(len=19) :: 'profiles.csv', &
      'summary.json', 'checkpoint.sphc', 'particles.pvd', 'diagnosis.json', &
      'last_good_state.csv']
    type(output_file_t) :: probe
    integer :: k, n_kept
    logical :: ok, own_folder

    call make_folders(run%out_dir, status, message)
    if (status /= 0) return
    do k = 1, size(run_files)
      call remove_file(run%out_dir // '/' // trim(run_files(k)) // '.part')
    end do
    do k = 1, size(figure_names)
      call remove_file(run%out_dir // '/' // trim(figure_names(k)) // '.png')
      call remove_file(run%out_dir // '/' // trim(figure_names(k)) // '.part.png')
    end do
    call remove_file(run%out_dir // '/diagnosis.json')
    call remove_file(run%out_dir // '/last_good_state.csv')
    own_folder = restart .and. same_path(folder_of(run%restarted_from), run%out_dir)
    ! A restart into the checkpoint's folder keeps profiles.csv until its
    ! own replaces it (continue_record copies from it).
    if (.not. (own_folder .and. run%case%write_profiles)) &
      call remove_file(run%out_dir // '/profiles.csv')
    n_kept = 0
    if (own_folder) then
      n_kept = kept_series
    else
      call remove_file(run%out_dir // '/checkpoint.sphc')
      call remove_file(run%out_dir // '/particles.pvd')
    end if
    ! Series files of an earlier run beyond those a restart continues.
    k = n_kept
    do while (file_exists(run%out_dir // '/' // vtu_name(k)) &
        .or. file_exists(run%out_dir // '/' // vtu_name(k) // '.part'))
      call remove_file(run%out_dir // '/' // vtu_name(k))
      call remove_file(run%out_dir // '/' // vtu_name(k) // '.part')
      k = k + 1
    end do
    if (run%case%write_profiles) then
      call open_output(run%profiles, run%out_dir // '/profiles.csv', .false.)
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
    run%threads = most_used_threads(run%work%tuner)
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
  !> far and the summary with outcome 'interrupted' and the signal. A state that fails the blow-up checks is
  !> reported as the blow-up it is instead.
  subroutine interrupt_run(run, signal, event)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: signal   !< the signal's name ('SIGTERM'), or ''
    integer, intent(out) :: event
    integer :: status
    character(len=:), allocatable :: message

    run%line = ''
    if (run%outcome /= 'running') then
      event = outcome_event(run%outcome)
      return
    end if
    call find_blow_up(run%case, run%state%step, run%state%x, run%state%y, run%state%u, &
      run%state%v, run%state%rho, run%state%p, status, run%diagnosis)
    if (status /= 0) then
      call copy_state(run%work%good, run%state)
      call blow_up(run, event)
      return
    end if
    run%outcome = 'interrupted'
    run%signal = signal
    event = event_interrupted
    if (run%files) then
      call save_checkpoint(run, status, message)
      if (status == 0) call write_files(run, status, message)
      if (status /= 0) then
        call fail(run, message, event)
        return
      end if
    end if
    run%line = 'interrupted'
    if (len(signal) > 0) run%line = run%line // ' by ' // signal
    run%line = run%line // ' at t = ' // number_text(run%state%step * run%case%dt_used) &
      // ' s, step ' // int_text(run%state%step)
    if (run%files) run%line = run%line // '; continue with --restart ' // run%checkpoint
  end subroutine interrupt_run

  !> The fluid as it is now, in the case's nx columns (arrays of
  !> n_fluid_out).
  subroutine fluid_state(run, x, y, u, v, rho, p)
    type(run_t), intent(in) :: run
    real(dp), intent(out) :: x(:), y(:), u(:), v(:), rho(:), p(:)
    integer, allocatable :: kind(:)
    allocate (kind(run%case%n_fluid_out))
    call expand_particles(run%case, run%state, run%case%n_fluid_out, x, y, u, v, rho, p, &
      kind)
  end subroutine fluid_state

  !> The particles every output shows: the case's nx columns, the fluid's
  !> (n = n_fluid_out) or all (n = n_total_out), with the exact u at each
  !> (for a virtual particle, its wall's speed).
  subroutine output_particles(run, n, x, y, u, v, rho, p, kind, u_exact)
    type(run_t), intent(in) :: run
    integer, intent(in) :: n
    real(dp), allocatable, intent(out) :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable, intent(out) :: kind(:)
    integer :: nf, a
    real(dp) :: t

    allocate (x(n), y(n), u(n), v(n), rho(n), p(n), u_exact(n), kind(n))
    call expand_particles(run%case, run%state, n, x, y, u, v, rho, p, kind)
    associate (c => run%case)
      nf = min(n, c%n_fluid_out)
      t = run%state%step * c%dt_used
      call exact_velocity(drive_of(c), y(:nf), t, u_exact(:nf))
      do a = nf + 1, n
        u_exact(a) = wall_speed_at(c, kind(a), t)
      end do
    end associate
  end subroutine output_particles

  subroutine take_snapshot(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    integer :: nf
    real(dp) :: t
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable :: kind(:)
    integer(8) :: t0

    status = 0
    message = ''
    nf = run%case%n_fluid
    run%n_done = run%n_done + 1
    run%next_out = run%next_out + 1
    t = run%state%step * run%case%dt_used
    associate (c => run%case, s => run%state, record => run%records(run%n_done))
      record%t = t
      record%t_output = run%out_times(run%next_out - 1)
      record%step = s%step
      call velocity_errors(drive_of(c), c%v_ref, s%y(:nf), s%u(:nf), t, record%l2, &
        record%linf)
      call wall_shear_estimate(c, t, s%y(:nf), s%u(:nf), record%tau_bottom, record%tau_top)
      call exact_wall_shear(drive_of(c), t, record%tau_bottom_exact, record%tau_top_exact)
      record%tau_bottom_exact = c%rho0 * record%tau_bottom_exact
      record%tau_top_exact = c%rho0 * record%tau_top_exact
      record%tau_error = max(abs(record%tau_bottom - record%tau_bottom_exact), &
        abs(record%tau_top - record%tau_top_exact)) / c%wall_shear_scale
      record%flow_rate = flow_rate_estimate(c, s%u(:nf), s%mass(:nf))
      record%flow_rate_exact = exact_flow_rate(drive_of(c), t)
      record%flow_rate_error = abs(record%flow_rate - record%flow_rate_exact) &
        / c%flow_rate_scale
      record%change = sqrt(maxval((s%u(:nf) - run%u_last)**2 &
        + (s%v(:nf) - run%v_last)**2)) / c%v_ref
      record%spread = row_spread(c, s%u(:nf))
      run%u_last = s%u(:nf)
      run%v_last = s%v(:nf)
      run%line = snapshot_line(record)
      ! Steady: the velocity changed by less than steady_tol V_ref over the
      ! interval (not at the last snapshot: the run ends there anyway).
      run%steady = c%steady_tol > 0 .and. record%change < c%steady_tol &
        .and. run%next_out <= size(run%out_steps)
      if (.not. run%files) return
      t0 = clock()
      if (c%write_profiles) then
        call output_particles(run, c%n_fluid_out, x, y, u, v, rho, p, kind, u_exact)
        call write_profile_rows(run%profiles, t, x, y, u, v, rho, p, u_exact)
        if (.not. run%profiles%ok) then
          status = 2
          message = run%profiles%message
        end if
      end if
      if (status == 0 .and. c%write_vtk) call write_series_file(run, status, message)
      run%write_seconds = run%write_seconds + seconds_since(t0)
    end associate
  end subroutine take_snapshot

  !> The next particles_NNNN.vtu of the series (every particle as it is
  !> now) and particles.pvd listing the series.
  subroutine write_series_file(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable :: kind(:)
    integer :: n
    real(dp) :: t
    logical :: ok

    t = run%state%step * run%case%dt_used
    call output_particles(run, run%case%n_total_out, x, y, u, v, rho, p, kind, u_exact)
    n = size(run%series_times)
    call write_vtu(run%out_dir // '/' // vtu_name(n), t, x, y, u, v, rho, p, u_exact, kind, &
      ok, message)
    status = merge(0, 2, ok)
    if (.not. ok) return
    run%series_times = [run%series_times, t]
    run%series_listed = [run%series_listed, .true.]
    call write_series_list(run, status, message)
  end subroutine write_series_file

  !> particles.pvd: the files of the series that are in the folder.
  subroutine write_series_list(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=32), allocatable :: names(:)
    integer :: k
    logical :: ok
    names = [character(len=32) :: (vtu_name(k - 1), k = 1, size(run%series_times))]
    names = pack(names, run%series_listed)
    call write_pvd(run%out_dir // '/particles.pvd', pack(run%series_times, &
      run%series_listed), names, ok, message)
    status = merge(0, 2, ok)
  end subroutine write_series_list

  !> Keeps a warning for the summary and for the front end to print.
  subroutine add_warning(run, text)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: text
    if (len(run%warning) == 0) then
      run%warning = text
    else
      run%warning = run%warning // achar(10) // text
    end if
    if (len(run%warnings) > 0) run%warnings = run%warnings // ', '
    run%warnings = run%warnings // json_string(text)
  end subroutine add_warning

  subroutine save_checkpoint(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(checkpoint_t) :: checkpoint
    integer(8) :: t0
    logical :: ok

    t0 = clock()
    run%checkpoint = run%out_dir // '/checkpoint.sphc'
    checkpoint%text = case_text(run%case)
    checkpoint%source = run%case%source
    checkpoint%state = run%state
    checkpoint%u_last = run%u_last
    checkpoint%v_last = run%v_last
    checkpoint%series_times = run%series_times
    checkpoint%records = run%records(:run%n_done)
    checkpoint%warnings = run%warnings
    checkpoint%watch = run%work%watch
    call write_checkpoint(run%checkpoint, build_version, checkpoint, ok, message)
    run%write_seconds = run%write_seconds + seconds_since(t0)
    status = merge(0, 2, ok)
  end subroutine save_checkpoint

  !> The line both front ends print for a snapshot.
  function snapshot_line(record) result(line)
    type(snapshot_record_t), intent(in) :: record
    character(len=:), allocatable :: line, step
    step = int_text(record%step)
    if (len(step) < 8) step = repeat(' ', 8 - len(step)) // step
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
    character(len=:), allocatable :: message
    integer :: status

    run%outcome = outcome
    event = event_finished
    if (run%files) then
      call save_checkpoint(run, status, message)
      if (status == 0) call write_files(run, status, message)
      if (status /= 0) then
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
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable :: kind(:)
    logical :: ok
    integer :: status
    integer(8) :: t0

    run%outcome = 'unstable'
    event = event_unstable
    if (run%files) then
      t0 = clock()
      call output_particles(run, run%case%n_fluid_out, x, y, u, v, rho, p, kind, u_exact)
      call write_state_file(run%out_dir // '/last_good_state.csv', &
        run%state%step * run%case%dt_used, x, y, u, v, rho, p, ok, message)
      if (ok) call write_text_file(run%out_dir // '/diagnosis.json', trim(run%diagnosis), &
        ok, message)
      run%write_seconds = run%write_seconds + seconds_since(t0)
      status = merge(0, 2, ok)
      if (ok) call write_files(run, status, message)
      if (status /= 0) then
        call fail(run, message, event)
        return
      end if
    end if
    run%line = diagnosis_message(run%diagnosis)
  end subroutine blow_up

  !> profiles.csv (kept if any snapshot was taken) and summary.json.
  subroutine write_files(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    integer(8) :: t0
    logical :: ok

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
      run%front_end, run%outcome, run%signal, run%state%step, run%start_step, run%threads, &
      run%wall_seconds, run%write_seconds, steps_per_second(run), run%records(:run%n_done), &
      provenance_json(), run%restarted_from, run%checkpoint, run%warnings), ok, message)
    run%write_seconds = run%write_seconds + seconds_since(t0)
    status = merge(0, 2, ok)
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
  end function timing_line

  !> Particle-steps per second of this run (0 before its first step).
  real(dp) function steps_per_second(run) result(rate)
    type(run_t), intent(in) :: run
    rate = 0
    if (run%state%step > run%start_step) rate = real(run%state%step - run%start_step, dp) &
      * run%case%n_total / max(run%wall_seconds, 1.0e-9_dp)
  end function steps_per_second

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
