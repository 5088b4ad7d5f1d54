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
  implicit none
  private
  public :: measure_snapshot

contains

  !> The measures of the state at its step; u_last, v_last: the fluid's
  !> velocities at the snapshot before (for the change), t_output: the
  !> output time asked for.
  function measure_snapshot(c, s, u_last, v_last, t_output) result(r)
    type(case_t), intent(in) :: c
    type(state_t), intent(in) :: s
    real(dp), intent(in) :: u_last(:), v_last(:), t_output
    type(snapshot_record_t) :: r
    integer :: nf

    nf = c%n_fluid
    r%t = s%step * c%dt_used
    r%t_output = t_output
    r%step = s%step
    call velocity_errors(drive_of(c), c%v_ref, s%y(:nf), s%u(:nf), r%t, r%l2, r%linf)
    r%change = sqrt(maxval((s%u(:nf) - u_last)**2 + (s%v(:nf) - v_last)**2)) / c%v_ref
    r%spread = row_spread(c, s%u(:nf))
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
  end function measure_snapshot

end module sph_measures
