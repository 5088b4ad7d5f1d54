!> The force and torque of the fluid on every solid at a rate evaluation
!> that asks for them (docs/physics.md, "Solids"), from the pairs the
!> momentum equation evaluates (sph_equations' contact_pairs keeps each
!> contact pair's force on its solid particle b):
!>   F_s = sum_b sum_f m_b m_f [ (P_f/rho_f^2 + P_b/rho_b^2) F_fb x_fb
!>                               - nu s (1/rho_f + 1/rho_b) G_fb v_fb ],
!>   T_s = sum_b (x_b - X_s) x F_b   (about the solid's reference point),
!> G_fb = x_fb . grad W / (r^2 + eta^2) (Morris's viscous term), over every
!> periodic image of f, with the virtual values the wall rule gave b. By the
!> pairs' antisymmetry the fluid receives exactly -F_s, so the forces on the
!> solids and the change of the fluid's momentum balance the body force on
!> the fluid at every step. On the one-column lattice a wall's column
!> stands for the nx columns: its force is scaled by nx.
module sph_solid_forces
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_neighbours, only: neighbour_list_t
  use sph_particles, only: state_t
  use sph_periodic, only: periodic_box_t
  use sph_solids, only: solid_offset, body
  use sph_shapes, only: shape_area
  use sph_pair_scratch, only: pair_scratch_t, contact_fx, contact_fy, contact_moment
  implicit none
  private
  public :: solid_forces

contains

  !> forces(:, k) = [F_x, F_y] [N/m] and torques(k) [N m/m] on solid k,
  !> from the contact pairs of the last rate evaluation (fluid_rates): each
  !> solid particle's force summed in the list's order, then each solid's
  !> over its particles, one thread: the same sums whatever the threads. A
  !> wall's torque is left 0 (it does not turn).
  subroutine solid_forces(c, box, list, s, scratch, forces, torques)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(neighbour_list_t), intent(in) :: list
    type(state_t), intent(in) :: s
    type(pair_scratch_t), intent(in) :: scratch
    real(dp), intent(out) :: forces(:, :), torques(:)
    real(dp), allocatable :: on_particle(:, :)
    real(dp) :: rx, ry, scale
    integer :: i, k, b, owner

    allocate (on_particle(3, s%n_fluid + 1:size(s%x)), source=0.0_dp)
    associate (contact => list%contact)
      do i = 1, s%n_fluid
        do k = contact%start(i), contact%start(i + 1) - 1
          b = contact%index(k)
          on_particle(1, b) = on_particle(1, b) + scratch%contact(k, contact_fx)
          on_particle(2, b) = on_particle(2, b) + scratch%contact(k, contact_fy)
          on_particle(3, b) = on_particle(3, b) + scratch%contact(k, contact_moment)
        end do
      end do
    end associate
    forces = 0
    torques = 0
    do b = s%n_fluid + 1, size(s%x)
      owner = s%owner(b)
      forces(:, owner) = forces(:, owner) + on_particle(1:2, b)
      if (s%solids(owner)%kind /= body) cycle
      call solid_offset(s%solids(owner), box, s%x(b), s%y(b), rx, ry)
      torques(owner) = torques(owner) + rx * on_particle(2, b) - ry * on_particle(1, b) &
        + on_particle(3, b)
    end do
    ! Morris's viscous term is nu times the Laplacian of v: its pairs give
    ! the force of the viscous stress but, on a turning solid, not its
    ! torque, which lacks mu (grad v)^T . n over the surface; on a rigid
    ! no-slip surface that is -mu spin x n, whose torque is -2 mu spin A
    ! (A the solid's area; docs/physics.md, "Moving solids").
    do k = 1, size(s%solids)
      if (s%solids(k)%kind == body .and. s%solids(k)%spin /= 0) torques(k) = torques(k) &
        - 2 * c%rho0 * c%nu * s%solids(k)%spin * shape_area(s%solids(k)%shape)
    end do
    scale = real(c%nx, dp) / c%columns
    if (scale /= 1) then
      forces = scale * forces
      torques = scale * torques
    end if
  end subroutine solid_forces

end module sph_solid_forces
