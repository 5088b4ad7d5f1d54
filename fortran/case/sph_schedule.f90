!> When a run takes its snapshots: at the listed output_times, or every
!> output_interval, and always at t_end; each time rounded to a whole step.
module sph_schedule
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  implicit none
  private
  public :: output_schedule, steps_to, max_steps, max_output_times

  !> A run has at most this many steps (the step counter is a 32-bit integer).
  real(dp), parameter :: max_steps = 2.0e9_dp
  !> A run has at most this many output times (each is a snapshot).
  integer, parameter :: max_output_times = 100000

contains

  !> Steps of size dt that reach time t (a step may overshoot by < 1e-6 dt).
  pure integer function steps_to(t, dt)
    real(dp), intent(in) :: t, dt
    steps_to = max(0, ceiling(t / dt - 1.0e-6_dp))
  end function steps_to

  !> The steps of the snapshots, increasing, the last one case%n_steps, and
  !> the times asked for (each snapshot is at the first step at or past its
  !> time). Listed times after t_end are dropped (a shorter run of the same
  !> file).
  subroutine output_schedule(case, steps, times)
    type(case_t), intent(in) :: case
    integer, allocatable, intent(out) :: steps(:)
    real(dp), allocatable, intent(out) :: times(:)
    integer :: k, n
    real(dp), allocatable :: asked(:)

    if (size(case%output_times) > 0) then
      n = count(case%output_times <= case%t_end * (1 + 1.0e-12_dp))
      asked = case%output_times(:n)
    else
      n = int(case%t_end / case%output_interval + 1.0e-9_dp)
      asked = [(k * case%output_interval, k = 1, n)]
    end if
    steps = [(steps_to(asked(k), case%dt_used), k = 1, n)]
    if (n == 0) then
      steps = [case%n_steps]
      asked = [case%t_end]
    else if (steps(n) < case%n_steps) then
      steps = [steps, case%n_steps]
      asked = [asked, case%t_end]
    end if
    times = asked
  end subroutine output_schedule

end module sph_schedule
