!> Restarts: the case of a checkpoint, the checks that a run may continue
!> it, and the part of its record a run continues (docs/physics.md, and the
!> user guide's "Restart"). What a restart may change is the restart column of
!> settings.toml.
module sph_restart
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_case, only: load_case
  use sph_settings, only: setting_count, setting_names, setting_value, setting_restart
  use sph_checkpoint, only: checkpoint_t, read_checkpoint
  use sph_run_state, only: run_t, add_warning
  use sph_text, only: number_text, int_text
  use sph_refusals, only: refused_restart
  use sph_solids, only: solids_of
  implicit none
  private
  public :: restart_case, check_restart, keep_scheduled

contains

  !> The case of a checkpoint (its settings and source) with `overrides`
  !> (key=value lines), for a restart without the case file (the front ends
  !> then write into the checkpoint's folder unless told otherwise). status
  !> 0, or a refusal (sph_refusals) with a one-line message.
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
      status = refused_restart
      message = 'checkpoint ' // path // ' holds settings this sphchannel refuses: ' // message
      return
    end if
    status = refused_restart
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
    if (old%columns /= case%columns) then
      message = 'checkpoint ' // path // ' holds a run of ' // int_text(old%columns) &
        // merge(' column ', ' columns', old%columns == 1) // ', this run steps ' &
        // int_text(case%columns) // ' ('
      if (case%columns == case%nx) then
        message = message // 'all ' // int_text(case%nx) // ' columns: ' &
          // case%reduction_note // '); set reduction = ''none'' for both runs'
      else
        message = message // 'one column: ' // case%reduction_note // ')'
      end if
      return
    end if
    associate (owner => checkpoint%state%owner)
      ! (Its solids are the case's: their particles must be theirs.)
      if (count(owner > 0) /= 2 * case%layers * case%columns + case%n_body_out &
          .or. maxval([0, owner]) > size(solids_of(case))) then
        message = 'checkpoint ' // path // ' holds ' // int_text(count(owner > 0)) &
          // ' particles of ' // int_text(maxval([0, owner])) // ' solids; this case''s ' &
          // int_text(size(solids_of(case))) // ' solids have ' &
          // int_text(2 * case%layers * case%columns + case%n_body_out)
        return
      end if
    end associate
    if (size(checkpoint%torques) /= size(solids_of(case))) then
      message = 'checkpoint ' // path // ' holds the forces of ' &
        // int_text(size(checkpoint%torques)) // ' solids; this case has ' &
        // int_text(size(solids_of(case)))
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

end module sph_restart
