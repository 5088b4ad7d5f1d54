!> What a run keeps (run_t), shared by the driver (sph_run), the restart
!> (sph_restart) and the run's files (sph_run_files), and the few things
!> they all do with it.
module sph_run_state
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_particles, only: state_t
  use sph_time_stepping, only: stepper_t
  use sph_stability, only: diagnosis_t
  use sph_record, only: snapshot_record_t
  use sph_files, only: output_file_t
  use sph_drive, only: drive_of, wall_speed_at
  use sph_exact, only: exact_velocity
  use sph_reduction, only: expand_particles, output_count
  use sph_text, only: json_string
  implicit none
  private
  public :: run_t, add_warning, output_particles, clock, seconds_since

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
    type(diagnosis_t) :: diagnosis               !< after a blow-up: what failed
    character(len=:), allocatable :: line        !< what the front end prints
    character(len=:), allocatable :: warning     !< warnings to print now, a line each
                                                 !< ('' for none)
    logical :: warning_shown = .false.           !< a step_run has returned run%warning
                                                 !< (those of start_run wait for the first)
    logical :: watch_reported = .false.          !< the early warning is in warnings
    logical :: mach_reported = .false.           !< the Mach warning is in warnings
    character(len=:), allocatable :: warnings    !< every warning of the run, as JSON strings
    logical :: files = .false.
    character(len=:), allocatable :: out_dir, front_end, restarted_from, checkpoint
    type(output_file_t) :: profiles
    type(output_file_t) :: forces                !< forces.csv, open while the run steps
    integer :: force_rows = 0                    !< its rows written (a restart's included)
    real(dp), allocatable :: series_times(:)     !< every VTK file of the series so far
    logical, allocatable :: series_listed(:)     !< ... and whether particles.pvd lists it
    real(dp) :: wall_seconds = 0                 !< stepping only
    real(dp) :: write_seconds = 0                !< writing files
    integer :: threads = 1                       !< the count most steps took
    integer :: start_step = 0                    !< where this run started (a restart's)
    character(len=:), allocatable :: signal      !< the signal that interrupted it, or ''
  end type run_t

contains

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

  !> The particles every output shows: the case's nx columns, the fluid's
  !> (fluid_only) or all, with the exact u at each (for a virtual particle,
  !> its wall's speed; none for a scene with a body).
  subroutine output_particles(run, fluid_only, x, y, u, v, rho, p, kind, u_exact)
    type(run_t), intent(in) :: run
    logical, intent(in) :: fluid_only
    real(dp), allocatable, intent(out) :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable, intent(out) :: kind(:)
    integer :: nf, a
    real(dp) :: t

    call expand_particles(run%case, run%state, fluid_only, x, y, u, v, rho, p, kind)
    if (.not. run%case%exact_known) then
      allocate (u_exact(0))     ! no exact solution: no such column
      return
    end if
    allocate (u_exact(size(x)))
    associate (c => run%case)
      nf = output_count(c, run%state, .true.)
      t = run%state%step * c%dt_used
      call exact_velocity(drive_of(c), y(:nf), t, u_exact(:nf))
      do a = nf + 1, size(x)
        u_exact(a) = wall_speed_at(c, kind(a), t)
      end do
    end associate
  end subroutine output_particles

  integer(8) function clock()
    call system_clock(clock)
  end function clock

  real(dp) function seconds_since(t0)
    integer(8), intent(in) :: t0
    integer(8) :: now, rate
    call system_clock(now, rate)
    seconds_since = real(now - t0, dp) / rate
  end function seconds_since

end module sph_run_state
