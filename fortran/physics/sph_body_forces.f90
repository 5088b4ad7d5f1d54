!> The force of the fluid on each body and on each wall (docs/physics.md,
!> "Bodies"): the sum over the solid's virtual particles b and their fluid
!> neighbours f of the pair forces the momentum equation applies
!> (sph_equations), with the virtual values the wall rule gives the virtual
!> particles from the fluid now (sph_walls):
!>   F_b = sum_b sum_f m_b m_f [ (P_f/rho_f^2 + P_b/rho_b^2) F_fb x_fb
!>                               - nu s (1/rho_f + 1/rho_b) G_fb v_fb ],
!> G_fb = x_fb . grad W / (r^2 + eta^2) (Morris's viscous term). By the
!> pairs' antisymmetry the fluid receives exactly -F_b, so at steady state
!> the forces on the bodies and the walls balance the body force on the
!> fluid (F times the fluid's mass).
module sph_body_forces
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_kernels, only: kernel_table_t, table_force
  use sph_neighbours, only: neighbour_list_t
  use sph_particles, only: state_t, body, bottom_wall
  use sph_walls, only: update_virtual_particles
  use sph_bodies, only: body_at
  use sph_periodic, only: minimum_image
  implicit none
  private
  public :: solid_forces

contains

  !> on_bodies(:, k) = [F_x, F_y] [N/m] on body k, on_walls(:, 1) and
  !> on_walls(:, 2) on the bottom and the top wall, from the state at time
  !> t. The state is not changed: the virtual values are set on a copy.
  subroutine solid_forces(c, table, list, t, s, on_bodies, on_walls)
    type(case_t), intent(in) :: c
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: t
    type(state_t), intent(in) :: s
    real(dp), intent(out) :: on_bodies(:, :), on_walls(2, 2)
    real(dp), allocatable :: u(:), v(:), rho(:), p(:), sums(:, :)
    real(dp) :: dx, dy, f, g, p_sum, visc, depth
    integer :: b, j, k, solid, n

    ! sums(:, k): body k; then the bottom and the top wall. Each pair adds
    ! to its solid's sum directly (the order of the sums of a body is that
    ! of the pairs, as when only the bodies were summed).
    n = size(on_bodies, 2)
    allocate (sums(2, n + 2), source=0.0_dp)
    u = s%u; v = s%v; rho = s%rho; p = s%p
    call update_virtual_particles(c, table, list, t, s%x, s%y, u, v, rho, p, s%mass, s%kind)
    do b = c%n_fluid + 1, c%n_total
      select case (s%kind(b))
      case (body)
        call body_at(c, s%x(b), s%y(b), solid, depth)
      case (bottom_wall)
        solid = n + 1
      case default
        solid = n + 2
      end select
      do k = list%start(b), list%start(b + 1) - 1
        j = list%index(k)        ! a fluid particle (virtual particles list only those)
        ! x_fb, v_fb: from the virtual particle b to the fluid particle j.
        dx = minimum_image(s%x(j) - s%x(b), c%period)
        dy = s%y(j) - s%y(b)
        if (c%periodic_y) dy = minimum_image(dy, c%period_y)
        call table_force(table, dx * dx + dy * dy, f, g)
        p_sum = p(j) / rho(j)**2 + p(b) / rho(b)**2
        visc = c%nu * c%viscous_scale * (1 / rho(j) + 1 / rho(b))
        sums(1, solid) = sums(1, solid) + s%mass(b) * s%mass(j) &
          * (p_sum * f * dx - visc * g * (u(j) - u(b)))
        sums(2, solid) = sums(2, solid) + s%mass(b) * s%mass(j) &
          * (p_sum * f * dy - visc * g * (v(j) - v(b)))
      end do
    end do
    on_bodies = sums(:, :n)
    on_walls = sums(:, n + 1:)
  end subroutine solid_forces

end module sph_body_forces
