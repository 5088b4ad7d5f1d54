!> The measures of a snapshot (declared in measures.toml, whose record type
!> sph_record is generated from it): computed here from the state, and
!> nothing else, so that the run driver and the writers only pass the
!> record on. Each measure's definition is in docs/physics.md ("Error
!> norms", "Wall shear stress and flow rate", "The x-varying instability").
module sph_measures
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_particles, only: state_t
  use sph_record, only: snapshot_record_t
  use sph_drive, only: drive_of
  use sph_exact, only: velocity_errors, exact_wall_shear, exact_flow_rate
  use sph_flow_measures, only: wall_shear_estimate, flow_rate_estimate, kinetic_energy
  use sph_stability, only: row_spread
  use sph_solids, only: body, bottom_wall, top_wall
  use sph_reduction, only: output_count
  use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
  implicit none
  private
  public :: measure_snapshot

contains

  !> The measures of the state at its step; u_last, v_last: the fluid's
  !> velocities at the snapshot before (for the change), last: the record
  !> of that snapshot (with a body, for the change; absent at the first),
  !> t_output: the output time asked for; forces and torques: those of the
  !> fluid on each solid at the state's step (the stepping's, sph_solid_forces).
  function measure_snapshot(c, s, u_last, v_last, t_output, forces, torques, last) result(r)
    type(case_t), intent(in) :: c
    type(state_t), intent(in) :: s
    real(dp), intent(in) :: u_last(:), v_last(:), t_output
    real(dp), intent(in) :: forces(:, :), torques(:)
    type(snapshot_record_t), intent(in), optional :: last
    type(snapshot_record_t) :: r
    integer :: nf, k
    real(dp) :: nan

    nf = s%n_fluid
    r%t = s%step * c%dt_used
    r%t_output = t_output
    r%step = s%step
    r%fluid_particles = output_count(c, s, .true.)
    call velocity_errors(drive_of(c), c%v_ref, s%y(:nf), s%u(:nf), r%t, r%l2, r%linf)
    r%change = sqrt(maxval((s%u(:nf) - u_last)**2 + (s%v(:nf) - v_last)**2)) / c%v_ref
    r%spread = 0
    if (c%exact_known) r%spread = row_spread(c, s%u(:nf))   ! (with a body the rows are not full)
    call wall_shear_estimate(c, r%t, s%y(:nf), s%u(:nf), r%tau_bottom, r%tau_top)
    call exact_wall_shear(drive_of(c), r%t, r%tau_bottom_exact, r%tau_top_exact)
    r%tau_bottom_exact = c%rho0 * r%tau_bottom_exact
    r%tau_top_exact = c%rho0 * r%tau_top_exact
    r%flow_rate = flow_rate_estimate(c, s%u(:nf), s%mass(:nf))
    r%flow_rate_exact = exact_flow_rate(drive_of(c), r%t)
    r%tau_error = max(abs(r%tau_bottom - r%tau_bottom_exact), &
      abs(r%tau_top - r%tau_top_exact)) / c%wall_shear_scale
    r%flow_rate_error = abs(r%flow_rate - r%flow_rate_exact) / c%flow_rate_scale
    r%kinetic_energy = kinetic_energy(c, s%u(:nf), s%v(:nf), s%mass(:nf))
    allocate (r%body_forces(2, c%n_bodies), r%body_torques(c%n_bodies), &
      r%wall_forces(2, count(s%solids%kind /= body)))
    do k = 1, size(s%solids)
      select case (s%solids(k)%kind)
      case (body)
        r%body_forces(:, s%solids(k)%number) = forces(:, k)
        r%body_torques(s%solids(k)%number) = torques(k)
      case (bottom_wall)
        r%wall_forces(:, 1) = forces(:, k)
      case (top_wall)
        r%wall_forces(:, 2) = forces(:, k)
      end select
    end do
    nan = ieee_value(1.0_dp, ieee_quiet_nan)
    r%drag_coefficient = nan; r%wall_friction_bottom = nan; r%wall_friction_top = nan
    if (c%exact_known) return
    ! A body: no exact solution, and no flat profile at the walls (docs/physics.md, "Bodies").
    r%l2 = nan; r%linf = nan
    r%tau_bottom = nan; r%tau_top = nan; r%tau_bottom_exact = nan; r%tau_top_exact = nan
    r%flow_rate_exact = nan; r%tau_error = nan; r%flow_rate_error = nan; r%spread = nan
    if (c%n_bodies > 0 .and. .not. c%periodic_y) then
      r%wall_friction_bottom = r%wall_forces(1, 1)
      r%wall_friction_top = r%wall_forces(1, 2)
    end if
    if (c%periodic_y .and. c%n_bodies == 1 .and. .not. c%oscillating .and. .not. c%bodies_move) &
      r%drag_coefficient = c%body_force * c%length * c%height**2 / (c%nu * r%flow_rate)
    ! The change: the largest relative change of the flow rate and of each
    ! body's force over the interval (a particle's own speed keeps changing
    ! along a streamline).
    r%change = 1       ! from rest: the flow rate and the forces were 0
    if (present(last)) then
      r%change = relative_change(r%flow_rate, last%flow_rate)
      do k = 1, c%n_bodies
        if (norm2(r%body_forces(:, k)) > 0) then
          r%change = max(r%change, norm2(r%body_forces(:, k) - last%body_forces(:, k)) &
            / norm2(r%body_forces(:, k)))
        else
          r%change = huge(1.0_dp)
        end if
      end do
    end if

  contains

    !> |a - b| / |a| (huge for a = 0).
    pure real(dp) function relative_change(a, b) result(change)
      real(dp), intent(in) :: a, b
      change = huge(1.0_dp)
      if (abs(a) > 0) change = abs(a - b) / abs(a)
    end function relative_change
  end function measure_snapshot

end module sph_measures
