!> How many threads the particle loops use.
!>
!> Small runs: opening a parallel region costs a few microseconds, more than
!> the work of a small loop, so a run of few particles (one column stepped,
!> say) steps on one thread (parallel_min_particles).
!>
!> Shared cores: a step enters several parallel regions, and at the end of
!> each the threads wait for the slowest. When another program holds a core,
!> the thread that shares it with that program is descheduled for whole time
!> slices while the others spin, and a run on 2 threads takes about 3 times
!> as long as on one (docs/physics.md, "Threads on a shared machine"). No
!> wait policy is right both on a busy and on an idle machine, so the run
!> measures instead: the thread tuner steps at one thread count and, now and
!> then, for a short probe, at the next one down or up, and keeps the faster
!> (the steps per second of adjacent windows, so a flow whose step cost
!> drifts compares like with like). Every particle's result is computed the
!> same way on any number of threads, so none of this changes a number.
!>
!> A user's OMP_NUM_THREADS fixes the count (the tuner stays off);
!> SPHCHANNEL_THREADS caps the count the tuner may use (the sweep sets it
!> from cores / workers); otherwise the cap is OpenMP's default, all cores.
module sph_threads
  use sph_kinds, only: dp
  !$ use omp_lib, only: omp_get_max_threads, omp_set_num_threads
  implicit none
  private
  public :: parallel_min_particles, thread_tuner_t, start_tuner, tuner_enter, &
    tuner_after_step, tuner_leave, most_used_threads

  !> Loops over fewer particles run on one thread. Measured on 2 cores
  !> (benchmarks/speed.py): the paper case on one column (88 particles)
  !> steps 1.3x faster on one thread than on two; 20 x 40 (960 particles)
  !> gains from the second thread.
  integer, parameter :: parallel_min_particles = 400

  !> The tuner's windows [s]: the first stretch at a count, the longest
  !> (stretches double while the count stays the best), and a probe.
  real(dp), parameter :: first_stretch = 0.05_dp, longest_stretch = 3.2_dp
  real(dp), parameter :: probe_seconds = 0.02_dp
  !> The fewest steps a stretch counts (large runs take long steps); a
  !> probe may end after one, since one slow step already tells.
  integer, parameter :: min_stretch_steps = 3
  !> A probe wins when it is this much faster (noise must not flip the count).
  real(dp), parameter :: switch_margin = 1.1_dp

  type :: thread_tuner_t
    logical :: adaptive = .false.    !< off: a fixed count (OMP_NUM_THREADS, one core, small run)
    integer :: cap = 1               !< the most threads it may use
    integer :: current = 1           !< the count of the stretch
    integer :: probing = 0           !< the count being probed, 0 between probes
    integer :: last_probe_down = 0   !< 1 if the last probe went down (alternates)
    real(dp) :: stretch = first_stretch
    real(dp) :: current_rate = 0     !< steps/s of the last stretch
    integer :: window_steps = 0
    real(dp) :: window_before = 0    !< seconds of the window in earlier calls
    integer(8) :: window_start = 0   !< clock when this call (or the window) began
    integer(8) :: clock_rate = 1
    integer :: caller_threads = 1    !< the caller's count, restored on leaving
    integer(8), allocatable :: steps_at(:)   !< steps taken at each count
  end type thread_tuner_t

contains

  !> A tuner for a run stepping n_stepped particles.
  subroutine start_tuner(tuner, n_stepped)
    type(thread_tuner_t), intent(out) :: tuner
    integer, intent(in) :: n_stepped
    character(len=32) :: text
    integer :: length, status, cap

    tuner%cap = 1
    !$ tuner%cap = omp_get_max_threads()
    call get_environment_variable('OMP_NUM_THREADS', length=length, status=status)
    tuner%adaptive = status /= 0 .or. length == 0
    call get_environment_variable('SPHCHANNEL_THREADS', text, status=status)
    if (status == 0) then
      read (text, *, iostat=status) cap
      if (status == 0 .and. cap >= 1) tuner%cap = cap
    end if
    if (n_stepped < parallel_min_particles) tuner%cap = 1
    if (tuner%cap == 1) tuner%adaptive = .false.
    tuner%current = tuner%cap
    allocate (tuner%steps_at(tuner%cap))
    tuner%steps_at = 0
    call system_clock(count_rate=tuner%clock_rate)
  end subroutine start_tuner

  !> Before a run of steps (advance): the tuner's count, the caller's kept.
  subroutine tuner_enter(tuner)
    type(thread_tuner_t), intent(inout) :: tuner
    tuner%caller_threads = 1
    !$ tuner%caller_threads = omp_get_max_threads()
    call use_threads(tuner)
    call system_clock(tuner%window_start)
  end subroutine tuner_enter

  !> After each step: count it and, when a window is over, decide.
  subroutine tuner_after_step(tuner)
    type(thread_tuner_t), intent(inout) :: tuner
    integer(8) :: now
    real(dp) :: seconds, rate

    associate (used => merge(tuner%probing, tuner%current, tuner%probing > 0))
      tuner%steps_at(used) = tuner%steps_at(used) + 1
    end associate
    if (.not. tuner%adaptive) return
    tuner%window_steps = tuner%window_steps + 1
    if (tuner%probing == 0 .and. tuner%window_steps < min_stretch_steps) return
    call system_clock(now)
    seconds = tuner%window_before + real(now - tuner%window_start, dp) / tuner%clock_rate
    if (seconds < merge(probe_seconds, tuner%stretch, tuner%probing > 0)) return
    rate = tuner%window_steps / max(seconds, 1.0e-9_dp)
    if (tuner%probing == 0) then
      tuner%current_rate = rate
      tuner%probing = probe_count(tuner)
    else
      if (rate > switch_margin * tuner%current_rate) then
        tuner%current = tuner%probing
        tuner%stretch = first_stretch
      else
        ! Probes cost what they lose: clearly slower ones come far less often.
        tuner%stretch = min(merge(4, 2, rate < 0.8_dp * tuner%current_rate) &
          * tuner%stretch, longest_stretch)
      end if
      tuner%probing = 0
    end if
    call use_threads(tuner)
    tuner%window_steps = 0
    tuner%window_before = 0
    tuner%window_start = now
  end subroutine tuner_after_step

  !> After a run of steps: the caller's count back; the window's time so
  !> far kept (what the caller does between runs of steps does not count).
  subroutine tuner_leave(tuner)
    type(thread_tuner_t), intent(inout) :: tuner
    integer(8) :: now
    call system_clock(now)
    tuner%window_before = tuner%window_before &
      + real(now - tuner%window_start, dp) / tuner%clock_rate
    !$ call omp_set_num_threads(tuner%caller_threads)
  end subroutine tuner_leave

  !> The count that took the most steps (the count of the run if none yet).
  integer function most_used_threads(tuner) result(threads)
    type(thread_tuner_t), intent(in) :: tuner
    threads = tuner%current
    if (.not. allocated(tuner%steps_at)) return
    if (sum(tuner%steps_at) > 0) threads = maxloc(tuner%steps_at, dim=1, back=.true.)
  end function most_used_threads

  !> The next probe: one step down or up from the current count, alternating
  !> where both exist (halving and doubling, for many cores).
  integer function probe_count(tuner) result(count)
    type(thread_tuner_t), intent(inout) :: tuner
    logical :: down
    down = tuner%current == tuner%cap .or. &
      (tuner%current > 1 .and. tuner%last_probe_down == 0)
    if (tuner%current == 1) down = .false.
    if (down) then
      count = max(1, tuner%current / 2)
    else
      count = min(tuner%cap, 2 * tuner%current)
    end if
    tuner%last_probe_down = merge(1, 0, down)
  end function probe_count

  subroutine use_threads(tuner)
    type(thread_tuner_t), intent(in) :: tuner
    !$ call omp_set_num_threads(merge(tuner%probing, tuner%current, tuner%probing > 0))
  end subroutine use_threads

end module sph_threads
