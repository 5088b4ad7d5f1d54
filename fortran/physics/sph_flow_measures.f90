!> The wall shear stress and the flow rate of the particles, for comparison
!> with the exact values (sph_exact; docs/physics.md, "Wall shear stress and
!> flow rate").
!>
!> Wall shear stress tau_w = rho0 nu du/dy at the wall: a least-squares fit
!> u - u_w = b d + c d^2 over the fluid particles within a depth D of the
!> wall (d their distance to it, u_w the wall's speed now), tau_w = rho0 nu b
!> (bottom) or -rho0 nu b (top, where d = L - y). The fit is exact for the
!> steady profiles (quadratic in y), where more rows average more of the
!> particles' noise; in a boundary layer of thickness l its error grows as
!> (D / l)^2. So D = max(3 dx, min(L / 10, l / 4)), l the smaller of the
!> start-up diffusion length sqrt(nu t) and the Stokes layer sqrt(2 nu / w).
!> Flow rate per unit depth Q = integral of u dy = sum_i m_i u_i / (rho0 P),
!> P the periodic length stepped (the x momentum per length over rho0).
!> Kinetic energy per unit depth E = sum_i m_i (u_i^2 + v_i^2) / 2 and the
!> momentum per unit depth sum_i m_i v_i over the case's nx columns (the
!> columns stepped, times nx / columns).
module sph_flow_measures
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_drive, only: bottom_wall, top_wall, wall_speed_at
  implicit none
  private
  public :: wall_shear_estimate, flow_rate_estimate, kinetic_energy, fluid_momentum

  !> The fewest rows of particles in the wall-shear fit (it has two unknowns).
  real(dp), parameter :: min_rows = 3

contains

  !> tau_w [Pa] at both walls from the fluid particles at time t.
  pure subroutine wall_shear_estimate(c, t, y, u, bottom, top)
    type(case_t), intent(in) :: c
    real(dp), intent(in) :: t
    real(dp), intent(in) :: y(:), u(:)     !< the fluid particles
    real(dp), intent(out) :: bottom, top
    real(dp) :: layer, depth

    layer = sqrt(c%nu * t)
    if (c%oscillating) layer = min(layer, sqrt(2 * c%nu / c%omega))
    depth = max(min_rows * c%dx, min(c%height / 10, layer / 4))
    bottom = c%rho0 * c%nu * wall_slope(y, u - wall_speed_at(c, bottom_wall, t))
    top = -c%rho0 * c%nu * wall_slope(c%height - y, u - wall_speed_at(c, top_wall, t))

  contains

    !> b of the least-squares fit r = b d + c d^2 over 0 < d < depth.
    pure real(dp) function wall_slope(d, r) result(b)
      real(dp), intent(in) :: d(:), r(:)
      real(dp) :: s2, s3, s4, r1, r2, det
      logical :: near(size(d))

      near = d > 0 .and. d < depth
      s2 = sum(d**2, mask=near); s3 = sum(d**3, mask=near); s4 = sum(d**4, mask=near)
      r1 = sum(d * r, mask=near); r2 = sum(d**2 * r, mask=near)
      det = s2 * s4 - s3**2
      b = 0
      if (det > 0) b = (r1 * s4 - r2 * s3) / det
    end function wall_slope

  end subroutine wall_shear_estimate

  !> Q [m^2/s] from the fluid particles.
  pure real(dp) function flow_rate_estimate(c, u, mass) result(q)
    type(case_t), intent(in) :: c
    real(dp), intent(in) :: u(:), mass(:)  !< the fluid particles
    q = sum(mass * u) / (c%rho0 * c%period)
  end function flow_rate_estimate

  !> E [J/m] from the fluid particles.
  pure real(dp) function kinetic_energy(c, u, v, mass) result(e)
    type(case_t), intent(in) :: c
    real(dp), intent(in) :: u(:), v(:), mass(:)  !< the fluid particles
    e = 0.5_dp * sum(mass * (u**2 + v**2)) * (real(c%nx, dp) / c%columns)
  end function kinetic_energy

  !> The fluid's momentum per unit depth, (p_x, p_y) = sum_i m_i (u_i, v_i)
  !> [kg/(m s)].
  pure subroutine fluid_momentum(c, u, v, mass, p_x, p_y)
    type(case_t), intent(in) :: c
    real(dp), intent(in) :: u(:), v(:), mass(:)  !< the fluid particles
    real(dp), intent(out) :: p_x, p_y
    p_x = sum(mass * u) * (real(c%nx, dp) / c%columns)
    p_y = sum(mass * v) * (real(c%nx, dp) / c%columns)
  end subroutine fluid_momentum

end module sph_flow_measures
