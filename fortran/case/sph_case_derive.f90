!> The numbers derived from the settings (docs/physics.md): particle counts,
!> h and the support, the reference speed and Reynolds number, Morris's
!> sound speed, the three time-step limits and the step used, and the
!> lattice sum of the viscous operator. No checks here (sph_case_checks):
!> every number is computed even for inconsistent settings, so the checks
!> can look at all of them.
module sph_case_derive
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_kernels, only: kernel_support, kernel_name, default_h_factor
  use sph_settings, only: integrator_euler, body_particles_fitted
  use sph_time_stepping, only: explicit_density_limit
  use sph_lattice_sums, only: viscous_lattice_sum, density_lattice_sum
  use sph_exact, only: steady_reference_speed, periodic_reference_speed, reference_scales
  use sph_drive, only: drive_of
  use sph_schedule, only: steps_to, max_steps
  use sph_reduction, only: choose_lattice
  use sph_growth, only: choose_kernel, choose_shifting, auto_reinit_interval
  use sph_periodic, only: image_count
  use sph_bodies, only: estimated_reference_speed
  use sph_solids, only: solid_t, solids_of, count_lattice, body, body_count, moves, &
    speed_peak, acceleration_peak, first_body
  use sph_periodic, only: cell_box
  use sph_shapes, only: shape_area, reach_radius
  use sph_shape_checks, only: size_problem
  implicit none
  private
  public :: derive_case, support_cells, morris_sound_speed, max_particles

  !> Particles a case may hold (memory: about 1 kB a particle with the list);
  !> sph_case_checks refuses more.
  real(dp), parameter :: max_particles = 1.0e7_dp

  !> The fewest steps in a period of an oscillating drive when dt = 0.
  real(dp), parameter :: steps_per_period = 100

  !> Rows of forces.csv a run with force_interval = 0 (and a row every
  !> snapshot).
  real(dp), parameter :: rows_per_run = 250
  real(dp), parameter :: pi = 3.14159265358979323846_dp

contains

  subroutine derive_case(c)
    type(case_t), intent(inout) :: c
    real(dp) :: limit, particles, reach
    logical :: reduce
    integer :: n_lattice_fluid, n_body, k
    type(solid_t), allocatable :: solids(:)

    ! Particles (docs/physics.md, "Geometry"). kernel = 'auto' chooses by
    ! the Reynolds number, so the flow comes before h and the support.
    c%dx = c%length / c%nx
    c%period_y = merge(c%height, 0.0_dp, c%periodic_y)
    ! Bodies (docs/physics.md, "Bodies"); the checks refuse lists of
    ! different lengths, so the shortest is the count until then.
    c%n_bodies = body_count(c)
    c%exact_known = c%n_bodies == 0 .and. c%initial_u == 0 .and. c%initial_v == 0
    solids = solids_of(c)
    c%solid_fraction = 0
    c%bodies_move = .false.; c%bodies_oscillate = .false.
    c%body_speed_peak = 0; c%body_acceleration_peak = 0
    c%dt_oscillation = huge(1.0_dp)
    do k = 1, size(solids)
      if (solids(k)%kind /= body) cycle
      associate (m => solids(k)%motion)
        c%solid_fraction = c%solid_fraction + shape_area(solids(k)%shape)
        ! (Moving solids: docs/physics.md, "Moving solids".)
        if (.not. moves(m)) cycle
        c%bodies_move = .true.
        reach = reach_radius(solids(k)%shape)
        c%body_speed_peak = max(c%body_speed_peak, speed_peak(m, reach))
        c%body_acceleration_peak = max(c%body_acceleration_peak, acceleration_peak(m, reach))
        if (m%omega > 0 .and. (m%amplitude_x /= 0 .or. m%amplitude_y /= 0 &
            .or. m%amplitude_angle /= 0)) then
          c%bodies_oscillate = .true.
          c%dt_oscillation = min(c%dt_oscillation, 2 * pi / m%omega / steps_per_period)
        end if
      end associate
    end do
    c%solid_fraction = c%solid_fraction / (c%length * c%height)

    ! Flow (docs/physics.md, "Reference speed and sound speed", and
    ! "Oscillating drive": V_ref is the periodic state's largest |u|).
    c%omega = 2 * pi * c%oscillation_frequency
    c%oscillating = c%body_force_amplitude /= 0 .or. c%u_bottom_amplitude /= 0 &
      .or. c%u_top_amplitude /= 0
    c%force_peak = abs(c%body_force) + abs(c%body_force_amplitude)
    c%v_ref_of = trim(merge('periodic state', 'steady state  ', c%oscillating))
    if (c%reference_speed > 0) then
      c%v_ref = c%reference_speed
      c%v_ref_of = 'reference_speed'
    else if (c%n_bodies > 0 .or. .not. c%exact_known) then
      call estimated_reference_speed(c, c%v_ref, c%v_ref_of)
      ! What moves the fluid besides the drive: the bodies, its start.
      if (c%body_speed_peak > c%v_ref) then
        c%v_ref = c%body_speed_peak
        c%v_ref_of = 'the bodies'' largest surface speed (body_speed_peak)'
      end if
      if (hypot(c%initial_u, c%initial_v) > c%v_ref) then
        c%v_ref = hypot(c%initial_u, c%initial_v)
        c%v_ref_of = 'the fluid''s initial speed'
      end if
    else if (c%oscillating .and. c%omega > 0) then
      c%v_ref = periodic_reference_speed(drive_of(c))
    else
      c%v_ref = steady_reference_speed(c%height, c%nu, c%body_force, c%u_bottom, c%u_top)
    end if
    call reference_scales(drive_of(c), c%v_ref, c%wall_shear_scale, c%flow_rate_scale)
    c%wall_shear_scale = c%rho0 * c%wall_shear_scale
    c%reynolds = c%v_ref * c%height / c%nu
    c%womersley_number = 0
    if (c%oscillating) c%womersley_number = c%height / 2 * sqrt(c%omega / c%nu)

    if (c%sound_speed > 0) then
      c%c = c%sound_speed
    else
      ! (A body's acceleration presses on the fluid as the body force does.)
      c%c = morris_sound_speed(c%v_ref, c%nu, c%height, &
        max(c%force_peak, c%body_acceleration_peak))
    end if
    c%mach = c%v_ref / c%c
    c%watch_mach = .not. c%exact_known .or. c%reference_speed > 0

    ! The kernel and h (docs/physics.md, "The x-varying instability").
    call choose_kernel(c, c%kernel_id, c%kernel_note)
    c%kernel_used = trim(kernel_name(c%kernel_id))
    c%h_factor_used = c%h_factor
    if (c%h_factor == 0) c%h_factor_used = default_h_factor(c%kernel_id)
    c%h = c%h_factor_used * c%dx
    c%cutoff = kernel_support(c%kernel_id) * c%h
    c%skin = c%skin_factor * c%h
    if (c%periodic_y) then
      c%layers = 0
    else if (c%wall_layers == 0) then
      ! The wall must be as thick as the support, so that a fluid particle
      ! at the wall has a full support: 4 layers for the quintic at 1.1 dx.
      c%layers = ceiling(support_cells(c) - 1.0e-9_dp)
    else
      c%layers = c%wall_layers
    end if
    particles = real(c%nx, dp) * (real(c%ny, dp) + 2 * real(c%layers, dp))
    n_lattice_fluid = huge(1)
    n_body = 0
    if (particles < huge(1)) then
      n_lattice_fluid = c%nx * c%ny
      ! (Above max_particles the checks refuse the case: no lattice to count.)
      ! Nor for a body the checks will refuse (its shape, or wider than the
      ! cell): a fitted shape's layers would be made of what is wrong.
      if (c%n_bodies > 0 .and. particles <= max_particles .and. bodies_countable()) &
        call count_lattice(c, solids, c%cutoff, n_lattice_fluid, n_body)
      c%n_fluid_out = n_lattice_fluid
      c%n_total_out = c%n_fluid_out + 2 * c%layers * c%nx + n_body
    else
      c%n_fluid_out = huge(1); c%n_total_out = huge(1)
    end if
    c%n_wall_out = c%n_total_out - c%n_fluid_out
    c%n_body_out = n_body
    c%solid_fraction_effective = 0
    if (c%n_bodies > 0) c%solid_fraction_effective = 1 - real(c%n_fluid_out, dp) * c%dx**2 &
      / (c%length * c%height)
    ! Fitted bodies: the fluid's volumes fill the cell less the shapes (sph_particles).
    if (c%n_bodies > 0 .and. c%body_particles_kind == body_particles_fitted) &
      c%solid_fraction_effective = c%solid_fraction

    ! Time-step limits (Morris 1997; docs/physics.md, "Time-step limits").
    c%dt_acoustic = 0.25_dp * c%h / c%c
    if (max(c%force_peak, c%body_acceleration_peak) > 0) then
      c%dt_force = 0.25_dp * sqrt(c%h / max(c%force_peak, c%body_acceleration_peak))
    else
      c%dt_force = huge(1.0_dp)
    end if
    c%dt_viscous = 0.125_dp * c%h**2 / c%nu
    ! An oscillation (the drive's, a body's) is followed with at least
    ! steps_per_period steps.
    if (c%oscillating .and. c%omega > 0) c%dt_oscillation = min(c%dt_oscillation, &
      2 * pi / c%omega / steps_per_period)
    limit = min(c%dt_acoustic, c%dt_force, c%dt_viscous, c%dt_oscillation)
    if (c%dt == 0) then
      ! dt_fraction 1 by default: the limits already hold Morris's margins
      ! (0.25, 0.125); the stress test finds euler stable to 4 times the
      ! viscous limit and kdk to 2 times.
      c%dt_used = c%dt_fraction * limit
    else
      c%dt_used = c%dt
    end if
    c%n_steps = 0
    if (c%dt_used > 0 .and. c%t_end / c%dt_used <= max_steps) &
      c%n_steps = steps_to(c%t_end, c%dt_used)
    ! forces.csv: force_interval steps a row, or about rows_per_run rows.
    c%force_interval_used = c%force_interval
    if (c%force_interval == 0) c%force_interval_used = max(1, ceiling(real(c%n_steps, dp) &
      / rows_per_run))
    c%semi_implicit_density = c%integrator_kind == integrator_euler &
      .and. c%c**2 * c%dt_used / c%nu > explicit_density_limit

    ! The x-varying instability: shifting, then the lattice stepped, nx
    ! columns or one (docs/physics.md, "The x-varying instability" and
    ! "Translation invariance").
    call choose_shifting(c, c%shift_particles, c%shifting_note)
    c%shift_diffusivity = 0
    if (c%shift_particles) c%shift_diffusivity = c%shifting_coefficient * c%h * c%v_ref
    ! Shifted rows stop sliding evenly past each other, and the continuity
    ! equation then drifts the density; its summation every
    ! auto_reinit_interval steps holds it (docs/physics.md).
    c%reinit_interval = c%density_reinit
    if (c%density_reinit == -1) c%reinit_interval = merge(auto_reinit_interval, 0, &
      c%shift_particles)
    if (particles < huge(1)) then
      call choose_lattice(c, reduce, c%reduction_note)
      c%columns = merge(1, c%nx, reduce)
      ! The early warning watches a full lattice that starts invariant along x.
      c%watch_rows = .not. reduce .and. c%nx > 1 .and. c%jitter == 0 &
        .and. c%perturbation_amplitude == 0 .and. c%n_bodies == 0
      c%period = c%columns * c%dx
      if (.not. reduce) c%period = c%length
      c%images = image_count(c%period, c%cutoff)
      c%n_stepped = merge(n_lattice_fluid, c%columns * c%ny, c%columns == c%nx) &
        + 2 * c%layers * c%columns + n_body
    else
      c%n_stepped = huge(1)
      c%columns = c%nx; c%period = c%length; c%reduction_note = ''
    end if

    ! Morris's operator on the lattice (docs/physics.md, "Lattice sums").
    c%viscous_lattice_sum = viscous_lattice_sum(c%kernel_id, c%h_factor_used, c%eta_factor)
    c%viscous_scale = 1.0_dp
    if (c%viscosity_correction) c%viscous_scale = 1.0_dp / c%viscous_lattice_sum
    c%density_sum_scale = 1.0_dp / density_lattice_sum(c%kernel_id, c%h_factor_used)

    c%out_dir = c%output_dir
    if (len(c%out_dir) == 0) c%out_dir = 'output/' // case_name(c%source)

  contains

    logical function bodies_countable()
      character(len=:), allocatable :: name, value, accepted
      integer :: k
      bodies_countable = .true.
      do k = first_body(c), size(solids)
        call size_problem(solids(k)%shape, name, value, accepted)
        if (len(name) > 0 .or. reach_radius(solids(k)%shape) &
            > max(c%length, c%height)) bodies_countable = .false.
      end do
    end function bodies_countable

  end subroutine derive_case

  !> The kernel support in units of dx.
  pure real(dp) function support_cells(c)
    type(case_t), intent(in) :: c
    support_cells = c%cutoff / c%dx
  end function support_cells

  !> Morris et al. (1997): c^2 = max(V^2, nu V / L, F L) / 0.01, for density
  !> variations of about 1 %.
  pure real(dp) function morris_sound_speed(v_ref, nu, height, body_force) result(c)
    real(dp), intent(in) :: v_ref, nu, height, body_force
    c = sqrt(max(v_ref**2, nu * v_ref / height, abs(body_force) * height) / 0.01_dp)
  end function morris_sound_speed

  !> File name without folder and extension: 'cases/couette.nml' -> 'couette'.
  pure function case_name(path) result(name)
    character(len=*), intent(in) :: path
    character(len=:), allocatable :: name
    integer :: slash, dot
    slash = index(path, '/', back=.true.)
    name = path(slash + 1:)
    dot = index(name, '.', back=.true.)
    if (dot > 1) name = name(:dot - 1)
    if (len_trim(name) == 0) name = 'case'
  end function case_name

end module sph_case_derive
