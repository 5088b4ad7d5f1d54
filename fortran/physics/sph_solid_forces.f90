!> The force of the fluid on every solid (docs/physics.md, "Solids"): the
!> sum over the solid's particles b and their fluid neighbours f of the
!> pair forces the momentum equation applies (sph_equations), with the
!> virtual values the wall rule gives the solid's particles from the fluid
!> now (sph_walls):
!>   F_s = sum_b sum_f m_b m_f [ (P_f/rho_f^2 + P_b/rho_b^2) F_fb x_fb
!>                               - nu s (1/rho_f + 1/rho_b) G_fb v_fb ],
!> G_fb = x_fb . grad W / (r^2 + eta^2) (Morris's viscous term), over every
!> periodic image of f (sph_periodic). By the pairs' antisymmetry the fluid
!> receives exactly -F_s, so at steady state the forces on the solids
!> balance the body force on the fluid (F times the fluid's mass).
module sph_solid_forces
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_kernels, only: kernel_table_t, table_force
  use sph_neighbours, only: neighbour_list_t
  use sph_particles, only: state_t
  use sph_walls, only: update_virtual_particles
  use sph_periodic, only: periodic_box_t, separation, wrap_everywhere
  implicit none
  private
  public :: solid_forces

contains

  !> forces(:, k) = [F_x, F_y] [N/m] on solid k of the state at time t. The
  !> state is not changed: the virtual values are set on a copy.
  subroutine solid_forces(c, box, table, list, t, s, forces)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: t
    type(state_t), intent(in) :: s
    real(dp), intent(out) :: forces(2, size(s%solids))
    type(state_t) :: now
    real(dp) :: dx0, dx, dy, f, g, p_sum, visc
    integer :: b, j, k, m, nf

    ! Each pair adds to its solid's sum directly, in the order of the pairs.
    forces = 0
    now = s
    call update_virtual_particles(c, box, table, list, t, now)
    nf = s%n_fluid
    associate (rows => list%of_solid, u => now%u, v => now%v, rho => now%rho, p => now%p)
      do b = nf + 1, size(s%x)
        do k = rows%start(b - nf), rows%start(b - nf + 1) - 1
          j = rows%index(k)
          ! x_fb, v_fb: from the solid particle b to the fluid particle j.
          call separation(box, wrap_everywhere(box), s%x(j), s%y(j), s%x(b), s%y(b), dx0, dy)
          p_sum = p(j) / rho(j)**2 + p(b) / rho(b)**2
          visc = c%nu * c%viscous_scale * (1 / rho(j) + 1 / rho(b))
          do m = -box%images, box%images
            dx = dx0 + m * box%length
            call table_force(table, dx * dx + dy * dy, f, g)
            associate (force => forces(:, s%owner(b)))
              force(1) = force(1) + s%mass(b) * s%mass(j) * (p_sum * f * dx - visc * g &
                * (u(j) - u(b)))
              force(2) = force(2) + s%mass(b) * s%mass(j) * (p_sum * f * dy - visc * g &
                * (v(j) - v(b)))
            end associate
          end do
        end do
      end do
    end associate
  end subroutine solid_forces

end module sph_solid_forces
