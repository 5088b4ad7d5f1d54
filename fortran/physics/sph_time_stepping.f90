!> Time stepping (docs/physics.md, "Time stepping").
!>
!> euler (the paper's "simple forward time stepping"), from the rates a(n),
!> drho(n) of the state at step n:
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
!> The rates a(n+1) are kept in the state for the next step. euler
!> evaluates the rates of the state at the end of each step too (after the
!> density re-initialisation and the list's refresh), for the next step to
!> use: so that at every step the state's rates, and the forces on the
!> solids from the same pairs (sph_solid_forces), are those of the state
!> (kdk's: of its drifted positions and predicted velocities). The forces
!> are summed at the steps that ask for them (a row of forces.csv, a
!> snapshot, a checkpoint; force_interval = 1: every step), at no cost at
!> the others.
!>
!> The neighbour list is a Verlet list: built with reach = support + skin
!> and rebuilt when particles that may be neighbours have moved by more
!> than the skin relative to each other (sph_verlet; the paper's
!> all-pair search is rebuilt every step, with no skin). Pairs in the skin
!> add exact zeros, so when the list is built does not change any number.
module sph_time_stepping
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles, thread_tuner_t, start_tuner, tuner_enter, &
    tuner_after_step, tuner_leave
  use sph_case_type, only: case_t
  use sph_particles, only: state_t, copy_state
  use sph_neighbours, only: neighbour_list_t, build_neighbour_list
  use sph_verlet, only: list_still_valid, tuned_skin
  use sph_settings, only: integrator_kdk, neighbour_search_all_pair
  use sph_walls, only: update_virtual_particles, move_solids
  use sph_solid_forces, only: solid_forces
  use sph_flow_measures, only: flow_rate_estimate, fluid_momentum
  use sph_drive, only: body_force_at
  use sph_equations, only: fluid_rates, pressure_of_density
  use sph_pair_scratch, only: pair_scratch_t, fit_pair_scratch
  use sph_density, only: continuity_increment, summation_density
  use sph_kernels, only: kernel_table_t, build_kernel_table
  use sph_periodic, only: periodic_box_t, wrap_periodic, lattice_box
  use sph_stability, only: find_blow_up, diagnosis_t, row_watch_t, watch_rows
  use sph_text, only: number_text
  implicit none
  private
  public :: stepper_t, start_stepper, advance, record_forces, force_row_width
  public :: explicit_density_limit

  !> euler updates the density from the velocities before the kick while
  !> c^2 dt / nu stays below this, and from those after it beyond
  !> (docs/physics.md, "Time stepping": the explicit form amplifies sound
  !> waves faster than viscosity damps them from about c^2 dt / nu = 2).
  real(dp), parameter :: explicit_density_limit = 0.5_dp

  !> skin_factor = 0 (auto): the first build's skin, and the range of the
  !> tuned skin (tuned_skin), in h.
  real(dp), parameter :: auto_skin_start = 0.1_dp, auto_skin_lowest = 0.05_dp, &
    auto_skin_highest = 1.0_dp

  !> Steps between looks at the clock when advance has a deadline.
  integer, parameter :: clock_every = 8

  !> What a run keeps between steps besides the state: the periods, the
  !> neighbour list, the kernel table and scratch (allocated once, and
  !> again only when the state's counts or the list's pairs grow:
  !> fit_scratch, fit_pair_scratch; never per step).
  type :: stepper_t
    type(periodic_box_t) :: box
    type(neighbour_list_t) :: list
    type(kernel_table_t) :: table
    type(pair_scratch_t) :: pairs              !< the pair loops' (sph_pair_scratch)
    ! Scratch, each for one purpose, n_fluid each but share.
    real(dp), allocatable :: u_half(:), v_half(:), rho_half(:)  !< kdk: after the first kick
    real(dp), allocatable :: du(:), dv(:)      !< euler: the kick, for the density after it
    real(dp), allocatable :: drho_kick(:)      !< ... and the continuity rate's increment
    real(dp), allocatable :: rho_summed(:)     !< the density by summation
    real(dp), allocatable :: share(:)          !< continuity_increment's pair shares (a pair each)
    type(state_t) :: good                      !< the last state that passed the checks
    type(row_watch_t) :: watch                 !< the early warning (sph_stability)
    type(thread_tuner_t) :: tuner              !< the thread count (sph_threads)
    logical :: all_pair = .false.
    real(dp) :: reach = 0
    real(dp) :: skin = 0                       !< the list's skin (m): case%skin, or tuned
    integer :: build_step = 0                  !< the step of the list's last build
    !> The Mach watch (case%watch_mach): V_ref was given or estimated, so the
    !> fluid's largest speed is checked against 0.1 c at every blow-up check.
    logical :: mach_warned = .false.
    character(len=:), allocatable :: mach_message
    !> The force [N/m] and torque [N m/m] of the fluid on each solid at the
    !> last rate evaluation (sph_solid_forces): the state's step's.
    real(dp), allocatable :: forces(:, :), torques(:)
    !> The history (forces.csv): a row every case%force_interval_used steps
    !> (record_forces), which the run drains; force_row_width numbers each.
    real(dp), allocatable :: force_rows(:, :)
    integer :: n_force_rows = 0
  end type stepper_t

contains


  !> Prepares the stepping of `state`. With rates_known (a restart of kdk),
  !> the state's rates are those of its last step and are kept.
  subroutine start_stepper(case, state, work, rates_known)
    type(case_t), intent(in) :: case
    type(state_t), intent(inout) :: state
    type(stepper_t), intent(out) :: work
    logical, intent(in) :: rates_known

    call start_tuner(work%tuner, size(state%x))
    work%box = lattice_box(case)
    work%all_pair = case%neighbour_search_kind == neighbour_search_all_pair
    work%skin = 0
    if (.not. work%all_pair) work%skin = case%skin
    if (.not. work%all_pair .and. case%skin_factor == 0) work%skin = auto_skin_start * case%h
    work%reach = case%cutoff + work%skin
    call build_list(case, state, work)
    call build_kernel_table(case%kernel_id, case%h, (case%eta_factor * case%h)**2, &
      work%table)
    call fit_scratch(state, work)
    allocate (work%forces(2, size(state%solids)), work%torques(size(state%solids)), &
      source=0.0_dp)
    allocate (work%force_rows(force_row_width(state), 64))
    ! kdk's rates of a checkpoint are those of its last step (at predicted
    ! velocities, which the state no longer holds): kept, with its forces.
    if (case%integrator_kind /= integrator_kdk .or. .not. rates_known) &
      call evaluate_rates(case, state%step * case%dt_used, state, work, .true.)
    call copy_state(state, work%good)
  end subroutine start_stepper

  !> Numbers in a row of the force history: the step, the flow rate, the
  !> fluid's momentum (x, y), then each solid's F_x, F_y and torque.
  pure integer function force_row_width(state) result(width)
    type(state_t), intent(in) :: state
    width = 4 + 3 * size(state%solids)
  end function force_row_width

  !> A row of the force history for the state's step, from the last rate
  !> evaluation's forces (work%forces), unless the last row is of this step.
  subroutine record_forces(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(in) :: state
    type(stepper_t), intent(inout) :: work
    real(dp), allocatable :: grown(:, :)
    integer :: nf, n
    if (work%n_force_rows > 0) then
      if (nint(work%force_rows(1, work%n_force_rows)) == state%step) return
    end if
    if (work%n_force_rows == size(work%force_rows, 2)) then
      allocate (grown(size(work%force_rows, 1), 2 * size(work%force_rows, 2)))
      grown(:, :work%n_force_rows) = work%force_rows
      call move_alloc(grown, work%force_rows)
    end if
    nf = state%n_fluid
    n = work%n_force_rows + 1
    associate (row => work%force_rows(:, n))
      row(1) = state%step
      row(2) = flow_rate_estimate(case, state%u(:nf), state%mass(:nf))
      call fluid_momentum(case, state%u(:nf), state%v(:nf), state%mass(:nf), row(3), row(4))
      row(5::3) = work%forces(1, :)
      row(6::3) = work%forces(2, :)
      row(7::3) = work%torques
    end associate
    work%n_force_rows = n
  end subroutine record_forces

  !> The neighbour list built for the state's particles where they are now.
  subroutine build_list(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(in) :: state
    type(stepper_t), intent(inout) :: work
    call build_neighbour_list(work%all_pair, case%period, case%period_y, work%reach, state%x, &
      state%y, state%n_fluid, state%wraps, state%wraps_y, case%dx, work%list)
    work%build_step = state%step
  end subroutine build_list

  !> The scratch sized for the state's counts: as it was, unless they grew
  !> or shrank (a particle entered or left: then the list is rebuilt too).
  subroutine fit_scratch(state, work)
    type(state_t), intent(in) :: state
    type(stepper_t), intent(inout) :: work
    integer :: nf
    nf = state%n_fluid
    if (allocated(work%u_half)) then
      if (size(work%u_half) == nf) return
      deallocate (work%u_half, work%v_half, work%rho_half, work%du, work%dv, &
        work%drho_kick, work%rho_summed)
    end if
    allocate (work%u_half(nf), work%v_half(nf), work%rho_half(nf), work%du(nf), &
      work%dv(nf), work%drho_kick(nf), work%rho_summed(nf))
  end subroutine fit_scratch

  !> Advances the state to `target_step` (steps of case%dt_used), or until
  !> the clock passes `deadline` (system_clock counts; 0 = none), whichever
  !> comes first. The blow-up checks run every check_interval steps and at
  !> target_step, so where a deadline cuts the stepping changes no number.
  !> It also returns when the early warning is raised (work%watch).
  !> status 0: advanced; 3: the run blew up, the state is the last one that
  !> passed the checks and `diagnosis` says what failed.
  subroutine advance(case, state, work, target_step, deadline, status, diagnosis)
    type(case_t), intent(in) :: case
    type(state_t), intent(inout) :: state
    type(stepper_t), intent(inout) :: work
    integer, intent(in) :: target_step
    integer(8), intent(in) :: deadline
    integer, intent(out) :: status
    type(diagnosis_t), intent(out) :: diagnosis
    integer(8) :: now

    status = 0
    if (work%list%n_fluid /= state%n_fluid .or. size(work%list%built%x0) /= size(state%x)) then
      ! Particles entered or left since the last step: the list, the
      ! scratch and the thread count (small runs step on one) for them,
      ! and euler's rates for the next step (kdk carries the last step's:
      ! zero for the new particles).
      call build_list(case, state, work)
      call fit_scratch(state, work)
      call start_tuner(work%tuner, size(state%x))
      if (case%integrator_kind /= integrator_kdk) &
        call evaluate_rates(case, state%step * case%dt_used, state, work, .true.)
    end if
    call tuner_enter(work%tuner)
    do while (state%step < target_step)
      if (case%integrator_kind == integrator_kdk) then
        call kdk_step(case, state, work, forces_wanted(state%step + 1))
      else
        call euler_step(case, state, work)
      end if
      state%step = state%step + 1
      ! The list for the new positions before anything reads it: the
      ! density re-initialisation and the next step.
      call refresh_list(case, state, work)
      if (case%reinit_interval > 0) then
        if (mod(state%step, case%reinit_interval) == 0) call reinitialise_density(case, state, work)
      end if
      ! euler: the rates (and the solids' forces) of the new state, which
      ! the next step uses (kdk's came with its drift).
      if (case%integrator_kind /= integrator_kdk) call evaluate_rates(case, &
        state%step * case%dt_used, state, work, forces_wanted(state%step))
      if (mod(state%step, case%force_interval_used) == 0) call record_forces(case, state, work)
      if (mod(state%step, case%check_interval) == 0 .or. state%step == target_step) then
        call find_blow_up(case, state, status, diagnosis)
        if (status /= 0) then
          call copy_state(work%good, state)
          exit
        end if
        call copy_state(state, work%good)
        if (case%watch_mach .and. .not. work%mach_warned) then
          call watch_mach(case, state, work)
          if (work%mach_warned) exit
        end if
        if (case%watch_rows .and. .not. work%watch%warned) then
          call watch_rows(case, work%watch, state%step * case%dt_used, state%u(:state%n_fluid))
          ! Back to the driver, which reports the warning at once.
          if (work%watch%warned) exit
        end if
      end if
      call tuner_after_step(work%tuner)
      if (deadline > 0 .and. mod(state%step, clock_every) == 0) then
        call system_clock(now)
        if (now >= deadline) exit
      end if
    end do
    call tuner_leave(work%tuner)

  contains

    !> The solids' forces of the state at `step` are asked for: a row of
    !> forces.csv, or the target (a snapshot, a checkpoint).
    logical function forces_wanted(step)
      integer, intent(in) :: step
      forces_wanted = mod(step, case%force_interval_used) == 0 .or. step == target_step
    end function forces_wanted

  end subroutine advance

  !> The neighbour list made valid for the particles' present positions:
  !> the all-pair search, with no skin, is only valid where it was built;
  !> the Verlet list is rebuilt once they have moved too far.
  subroutine refresh_list(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(in) :: state
    type(stepper_t), intent(inout) :: work
    if (work%all_pair) then
      call build_list(case, state, work)
    else
      call rebuild_if_moved(case, state, work)
    end if
  end subroutine refresh_list

  !> Rebuilds the Verlet list once particles that may be neighbours could
  !> have come within the support from beyond the list's reach (skin_used
  !> above the skin). With skin_factor = 0 the skin of the new list is tuned
  !> to the skin used per step since the last build (tuned_skin); the skin
  !> changes no number.
  subroutine rebuild_if_moved(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(in) :: state
    type(stepper_t), intent(inout) :: work
    real(dp) :: used
    if (list_still_valid(work%list%built, case%period, case%cutoff, work%skin, state%x, &
      state%y, state%wraps, state%wraps_y, used)) return
    if (case%skin_factor == 0) then
      work%skin = tuned_skin(case%cutoff, used / max(1, state%step - work%build_step), &
        auto_skin_lowest * case%h, auto_skin_highest * case%h)
      work%reach = case%cutoff + work%skin
    end if
    call build_list(case, state, work)
  end subroutine rebuild_if_moved

  !> Warns once if the fluid moves faster than 0.1 c: V_ref (and c with it)
  !> was an estimate or a setting, and the weakly compressible bound no
  !> longer holds (the density varies by more than about 1 %).
  subroutine watch_mach(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(in) :: state
    type(stepper_t), intent(inout) :: work
    real(dp) :: speed
    speed = sqrt(maxval(state%u(:state%n_fluid)**2 + state%v(:state%n_fluid)**2))
    if (.not. (speed > 0.1_dp * case%c)) return
    work%mach_warned = .true.
    work%mach_message = 'warning: the fluid reaches Mach ' // number_text(speed / case%c) &
      // ' (' // number_text(speed) // ' m/s against c = ' // number_text(case%c) &
      // ' m/s) at t = ' // number_text(state%step * case%dt_used) // ' s: V_ref = ' &
      // number_text(case%v_ref) // ' m/s (' // case%v_ref_of // ') is too low; set' &
      // ' reference_speed to the largest speed, or sound_speed'
  end subroutine watch_mach

  !> Virtual particles from the fluid, then the rates of the fluid, at time t.
  subroutine evaluate_rates(case, t, state, work, forces_wanted)
    type(case_t), intent(in) :: case
    real(dp), intent(in) :: t
    type(state_t), intent(inout) :: state
    type(stepper_t), intent(inout) :: work
    logical, intent(in) :: forces_wanted   !< the solids' forces of this state are asked for

    call update_virtual_particles(case, work%box, work%table, work%list, t, state)
    call fit_pair_scratch(work%box, state, work%list, work%pairs)
    if (case%semi_implicit_density) then
      if (allocated(work%share)) then
        if (size(work%share) < work%list%n_pairs) deallocate (work%share)
      end if
      if (.not. allocated(work%share)) allocate (work%share(size(work%pairs%inner, 1)))
    end if
    work%pairs%keep_forces = forces_wanted
    call fluid_rates(case, work%box, work%table, work%list, body_force_at(case, t), state, &
      work%pairs)
    if (forces_wanted) call solid_forces(case, work%box, work%list, state, work%pairs, &
      work%forces, work%torques)
  end subroutine evaluate_rates

  subroutine euler_step(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(inout) :: state
    type(stepper_t), intent(inout) :: work
    integer :: i
    real(dp) :: dt, t

    dt = case%dt_used
    t = state%step * dt
    ! The rates of the state were evaluated at the end of the last step.
    if (case%semi_implicit_density) then
      ! The density from the velocities after the kick: drho(v + dt a).
      work%du = dt * state%ax(:state%n_fluid)
      work%dv = dt * state%ay(:state%n_fluid)
      call continuity_increment(case, work%list, work%du, work%dv, state, work%pairs, &
        work%share, work%drho_kick)
    end if
    associate (x => state%x, y => state%y, u => state%u, v => state%v, &
        rho => state%rho, p => state%p, ax => state%ax, ay => state%ay, &
        drho => state%drho)
      !$omp parallel do schedule(static) if (size(x) >= parallel_min_particles)
      do i = 1, state%n_fluid
        u(i) = u(i) + dt * ax(i)
        v(i) = v(i) + dt * ay(i)
        x(i) = x(i) + dt * u(i)
        call wrap_periodic(x(i), case%period, state%wraps(i))
        y(i) = y(i) + dt * v(i)
        if (case%periodic_y) call wrap_periodic(y(i), case%period_y, state%wraps_y(i))
        rho(i) = rho(i) + dt * drho(i)
        p(i) = pressure_of_density(rho(i), case%rho0, case%c)
      end do
      !$omp end parallel do
    end associate
    call move_solids(case, work%box, t, dt, state)
    if (case%shift_particles) call shift_particles(case, state, work)
  end subroutine euler_step

  !> The density back to the particles' arrangement (summation_density), and
  !> the pressure with it.
  subroutine reinitialise_density(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(inout) :: state
    type(stepper_t), intent(inout) :: work
    integer :: i
    call summation_density(case, work%box, work%table, work%list, state, work%rho_summed)
    do i = 1, state%n_fluid
      state%rho(i) = work%rho_summed(i)
      state%p(i) = pressure_of_density(state%rho(i), case%rho0, case%c)
    end do
  end subroutine reinitialise_density

  !> Particle shifting (Lind et al. 2012; docs/physics.md, "Particle
  !> shifting"): every fluid particle moves down its concentration gradient,
  !> dr = -D dt grad C, with D = shifting_coefficient h V_ref; grad C as the
  !> step's rate evaluation summed it (fluid_rates).
  subroutine shift_particles(case, state, work)
    type(case_t), intent(in) :: case
    type(state_t), intent(inout) :: state
    type(stepper_t), intent(inout) :: work
    real(dp) :: step
    integer :: i

    step = case%shift_diffusivity * case%dt_used
    do i = 1, state%n_fluid
      state%x(i) = state%x(i) - step * work%pairs%grad_cx(i)
      call wrap_periodic(state%x(i), case%period, state%wraps(i))
      state%y(i) = state%y(i) - step * work%pairs%grad_cy(i)
      if (case%periodic_y) call wrap_periodic(state%y(i), case%period_y, state%wraps_y(i))
    end do
  end subroutine shift_particles

  subroutine kdk_step(case, state, work, forces_wanted)
    type(case_t), intent(in) :: case
    type(state_t), intent(inout) :: state
    type(stepper_t), intent(inout) :: work
    logical, intent(in) :: forces_wanted   !< those of the step's end are asked for
    integer :: i
    real(dp) :: dt, t

    dt = case%dt_used
    t = state%step * dt
    associate (x => state%x, y => state%y, u => state%u, v => state%v, &
        rho => state%rho, p => state%p, ax => state%ax, ay => state%ay, &
        drho => state%drho, u_half => work%u_half, v_half => work%v_half, &
        rho_half => work%rho_half)
      !$omp parallel do schedule(static) if (size(x) >= parallel_min_particles)
      do i = 1, state%n_fluid
        u_half(i) = u(i) + 0.5_dp * dt * ax(i)
        v_half(i) = v(i) + 0.5_dp * dt * ay(i)
        rho_half(i) = rho(i) + 0.5_dp * dt * drho(i)
        x(i) = x(i) + dt * u_half(i)
        call wrap_periodic(x(i), case%period, state%wraps(i))
        y(i) = y(i) + dt * v_half(i)
        if (case%periodic_y) call wrap_periodic(y(i), case%period_y, state%wraps_y(i))
        ! Predicted end-of-step values, for the rates only.
        u(i) = u_half(i) + 0.5_dp * dt * ax(i)
        v(i) = v_half(i) + 0.5_dp * dt * ay(i)
        rho(i) = rho_half(i) + 0.5_dp * dt * drho(i)
        p(i) = pressure_of_density(rho(i), case%rho0, case%c)
      end do
      !$omp end parallel do
    end associate
    call move_solids(case, work%box, t, dt, state)
    ! The rates at the drifted positions, with the list for them: the drift
    ! may have brought pairs within the support (with no skin, the all-pair
    ! search misses every one of them).
    call refresh_list(case, state, work)
    call evaluate_rates(case, t + dt, state, work, forces_wanted)
    associate (u => state%u, v => state%v, rho => state%rho, p => state%p, ax => state%ax, &
        ay => state%ay, drho => state%drho, u_half => work%u_half, v_half => work%v_half, &
        rho_half => work%rho_half)
      !$omp parallel do schedule(static) if (size(u) >= parallel_min_particles)
      do i = 1, state%n_fluid
        u(i) = u_half(i) + 0.5_dp * dt * ax(i)
        v(i) = v_half(i) + 0.5_dp * dt * ay(i)
        rho(i) = rho_half(i) + 0.5_dp * dt * drho(i)
        p(i) = pressure_of_density(rho(i), case%rho0, case%c)
      end do
      !$omp end parallel do
    end associate
    if (case%shift_particles) call shift_particles(case, state, work)
  end subroutine kdk_step

end module sph_time_stepping
