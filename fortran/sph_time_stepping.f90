!> Time stepping and the driver that advances a state to a given step.
!>
!> euler (the paper's "simple forward time stepping", PHYSICS.md), from the
!> rates a(n), drho(n) of the state at step n:
!>   v(n+1) = v(n) + dt a(n),  x(n+1) = x(n) + dt v(n+1),
!>   rho(n+1) = rho(n) + dt drho(n),  P(n+1) = P(rho(n+1)).
!> That is semi-implicit (symplectic) Euler, first order.
!>
!> kdk (kick-drift-kick), second order, one rate evaluation a step:
!>   v' = v(n) + dt/2 a(n),  rho' = rho(n) + dt/2 drho(n)       (kick)
!>   x(n+1) = x(n) + dt v'                                      (drift)
!>   a(n+1), drho(n+1) at x(n+1) and the predicted v' + dt/2 a(n),
!>     rho' + dt/2 drho(n) (the viscous force needs a velocity)
!>   v(n+1) = v' + dt/2 a(n+1),  rho(n+1) = rho' + dt/2 drho(n+1)  (kick)
!> The rates a(n+1) are kept for the next step, so the caller owns them.
!>
!> The neighbour list is a Verlet list: built with reach = support + skin
!> and rebuilt when a particle has moved more than skin / 2 (the paper's
!> all-pair search is rebuilt every step, with no skin).
module sph_time_stepping
  use sph_kinds, only: dp
  use sph_case, only: case_t, search_all_pair, integrator_kdk
  use sph_neighbours, only: neighbour_list_t, build_neighbour_list, max_displacement
  use sph_walls, only: update_virtual_particles, move_walls
  use sph_equations, only: fluid_rates, pressure_of_density, n_packed
  use sph_kernels, only: kernel_table_t, build_kernel_table
  use sph_stability, only: find_blow_up, diagnosis_len
  implicit none
  private
  public :: advance, diagnosis_len

  !> Scratch that lives for one call of advance (no allocation per step).
  type :: workspace_t
    type(neighbour_list_t) :: list
    real(dp), allocatable :: packed(:, :)   !< see sph_equations
    real(dp), allocatable :: pair_terms(:, :) !< see sph_equations
    type(kernel_table_t) :: table
    real(dp), allocatable :: u_kick(:), v_kick(:), rho_kick(:)
    real(dp), allocatable :: good(:, :)     !< last good state, 9 columns
  end type workspace_t

contains

  !> Advances the state from `step` to `target_step` (steps of case%dt_used).
  !> drho, ax, ay are the rates of the current state (kdk keeps them between
  !> calls; they are computed afresh when step = 0).
  !> status 0: done; 3: the run blew up and the arrays hold the last state
  !> that passed the checks, `step` its step, `diagnosis` what failed.
  !> `change` is max |v(end) - v(start)| / V_ref over the fluid, and
  !> `rebuilds` counts neighbour list builds.
  subroutine advance(case, x, y, u, v, rho, p, mass, kind, drho, ax, ay, &
      step, target_step, status, diagnosis, change, rebuilds)
    type(case_t), intent(in) :: case
    real(dp), intent(inout) :: x(:), y(:), u(:), v(:), rho(:), p(:)
    real(dp), intent(in) :: mass(:)
    integer, intent(in) :: kind(:)
    real(dp), intent(inout) :: drho(:), ax(:), ay(:)
    integer, intent(inout) :: step
    integer, intent(in) :: target_step
    integer, intent(out) :: status
    character(len=diagnosis_len), intent(out) :: diagnosis
    real(dp), intent(out) :: change
    integer, intent(out) :: rebuilds
    type(workspace_t) :: work
    real(dp), allocatable :: u_start(:), v_start(:)
    real(dp) :: dt, reach
    logical :: all_pair
    integer :: good_step, nf

    status = 0
    diagnosis = ''
    dt = case%dt_used
    nf = case%n_fluid
    all_pair = case%search_kind == search_all_pair
    reach = case%cutoff
    if (.not. all_pair) reach = case%cutoff + case%skin
    u_start = u(:nf)
    v_start = v(:nf)

    call build_neighbour_list(all_pair, case%length, reach, x, y, kind, work%list)
    call build_kernel_table(case%kernel_kind, case%h, (case%eta_factor * case%h)**2, &
      work%table)
    allocate (work%packed(case%n_total, n_packed))
    if (case%integrator_kind == integrator_kdk) then
      allocate (work%u_kick(nf), work%v_kick(nf), work%rho_kick(nf))
      if (step == 0) call evaluate_rates()
    end if
    allocate (work%good(case%n_total, 9))
    call save_good()

    do while (step < target_step)
      if (case%integrator_kind == integrator_kdk) then
        call kdk_step()
      else
        call euler_step()
      end if
      step = step + 1
      if (mod(step, case%check_interval) == 0 .or. step == target_step) then
        call find_blow_up(case, step, x, y, u, v, rho, p, status, diagnosis)
        if (status /= 0) then
          call restore_good()
          exit
        end if
        call save_good()
      end if
      if (step == target_step) exit
      if (all_pair) then
        call build_neighbour_list(.true., case%length, reach, x, y, kind, work%list)
      else if (max_displacement(work%list, case%length, x, y) > 0.5_dp * case%skin) then
        call build_neighbour_list(.false., case%length, reach, x, y, kind, work%list)
      end if
    end do
    change = sqrt(maxval((u(:nf) - u_start)**2 + (v(:nf) - v_start)**2)) / case%v_ref
    rebuilds = work%list%builds

  contains

    subroutine evaluate_rates()
      call update_virtual_particles(case, work%table, work%list, x, y, u, v, &
        rho, p, mass, kind)
      ! Sized at the first call and when a rebuilt list outgrows it, with
      ! room for 1/8 more pairs so that rebuilds rarely reallocate.
      if (allocated(work%pair_terms)) then
        if (size(work%pair_terms, 1) < work%list%n_pairs) deallocate (work%pair_terms)
      end if
      if (.not. allocated(work%pair_terms)) &
        allocate (work%pair_terms(work%list%n_pairs + work%list%n_pairs / 8, 3))
      call fluid_rates(case, work%table, work%list, x, y, u, v, rho, p, mass, &
        kind, drho, ax, ay, work%packed, work%pair_terms)
    end subroutine evaluate_rates

    subroutine euler_step()
      integer :: i
      call evaluate_rates()
      !$omp parallel do schedule(static)
      do i = 1, nf
        u(i) = u(i) + dt * ax(i)
        v(i) = v(i) + dt * ay(i)
        x(i) = wrap(x(i) + dt * u(i))
        y(i) = y(i) + dt * v(i)
        rho(i) = rho(i) + dt * drho(i)
        p(i) = pressure_of_density(rho(i), case%rho0, case%c)
      end do
      !$omp end parallel do
      call move_walls(case, dt, x, kind)
    end subroutine euler_step

    subroutine kdk_step()
      integer :: i
      !$omp parallel do schedule(static)
      do i = 1, nf
        work%u_kick(i) = u(i) + 0.5_dp * dt * ax(i)
        work%v_kick(i) = v(i) + 0.5_dp * dt * ay(i)
        work%rho_kick(i) = rho(i) + 0.5_dp * dt * drho(i)
        x(i) = wrap(x(i) + dt * work%u_kick(i))
        y(i) = y(i) + dt * work%v_kick(i)
        ! Predicted end-of-step values, for the rates only.
        u(i) = work%u_kick(i) + 0.5_dp * dt * ax(i)
        v(i) = work%v_kick(i) + 0.5_dp * dt * ay(i)
        rho(i) = work%rho_kick(i) + 0.5_dp * dt * drho(i)
        p(i) = pressure_of_density(rho(i), case%rho0, case%c)
      end do
      !$omp end parallel do
      call move_walls(case, dt, x, kind)
      call evaluate_rates()
      !$omp parallel do schedule(static)
      do i = 1, nf
        u(i) = work%u_kick(i) + 0.5_dp * dt * ax(i)
        v(i) = work%v_kick(i) + 0.5_dp * dt * ay(i)
        rho(i) = work%rho_kick(i) + 0.5_dp * dt * drho(i)
        p(i) = pressure_of_density(rho(i), case%rho0, case%c)
      end do
      !$omp end parallel do
    end subroutine kdk_step

    pure real(dp) function wrap(xi)
      real(dp), intent(in) :: xi
      wrap = xi
      if (wrap >= case%length) wrap = wrap - case%length
      if (wrap < 0) wrap = wrap + case%length
    end function wrap

    subroutine save_good()
      good_step = step
      work%good(:, 1) = x; work%good(:, 2) = y; work%good(:, 3) = u
      work%good(:, 4) = v; work%good(:, 5) = rho; work%good(:, 6) = p
      work%good(:, 7) = drho; work%good(:, 8) = ax; work%good(:, 9) = ay
    end subroutine save_good

    subroutine restore_good()
      step = good_step
      x = work%good(:, 1); y = work%good(:, 2); u = work%good(:, 3)
      v = work%good(:, 4); rho = work%good(:, 5); p = work%good(:, 6)
      drho = work%good(:, 7); ax = work%good(:, 8); ay = work%good(:, 9)
    end subroutine restore_good

  end subroutine advance

end module sph_time_stepping
