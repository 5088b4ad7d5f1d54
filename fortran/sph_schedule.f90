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

  !> The steps of the snapshots, increasing, the last one case%n_steps.
  !> Listed times after t_end are dropped (a shorter run of the same file).
  subroutine output_schedule(case, steps)
    type(case_t), intent(in) :: case
    integer, allocatable, intent(out) :: steps(:)
    integer :: k, n
    integer, allocatable :: all(:)

    if (size(case%output_times) > 0) then
      n = count(case%output_times <= case%t_end * (1 + 1.0e-12_dp))
      allocate (all(n + 1))
      do k = 1, n
        all(k) = steps_to(case%output_times(k), case%dt_used)
      end do
    else
      n = int(case%t_end / case%output_interval + 1.0e-9_dp)
      allocate (all(n + 1))
      do k = 1, n
        all(k) = steps_to(k * case%output_interval, case%dt_used)
      end do
    end if
    if (n == 0) then
      n = 1
      all(1) = case%n_steps
    else if (all(n) < case%n_steps) then
      n = n + 1
      all(n) = case%n_steps
    end if
    steps = all(:n)
  end subroutine output_schedule

end module sph_schedule
