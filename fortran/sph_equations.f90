!> The rates of change of the fluid particles (PHYSICS.md), with
!> x_ij = x_i - x_j, v_ij = v_i - v_j, grad_i W_ij = x_ij F(r_ij):
!>
!> continuity ('mass', the standard form):
!>   d rho_i / dt = sum_j m_j v_ij . grad_i W_ij
!> or ('volume', the paper's Eq. 3 read with v_ij = v_i - v_j):
!>   d rho_i / dt = rho_i sum_j (m_j / rho_j) v_ij . grad_i W_ij
!> momentum, the symmetric pressure gradient (paper's Eq. 4 without its
!> extra 1/rho_j) and Morris's viscous term (Morris 1997, Eq. 8):
!>   d v_i / dt = - sum_j m_j (P_i / rho_i^2 + P_j / rho_j^2) grad_i W_ij
!>                + s sum_j m_j (mu_i + mu_j) x_ij . grad_i W_ij
!>                      / (rho_i rho_j (r_ij^2 + eta^2)) v_ij  + F e_x
!> with mu = rho nu, eta = eta_factor h and s the viscous scale (1, or the
!> lattice correction of sph_case). Equation of state (paper):
!>   P = c^2 (rho - rho0).
!>
!> With wall_rule = 'mirror' a fluid-virtual pair uses Morris's rule
!> v_ij = beta (v_i - v_wall), beta = min(beta_max, 1 + d_j / d_i), d the
!> distance to the wall (Morris 1997, Eq. 26, beta_max = 1.5: the setting
!> mirror_beta_max; the virtual particle carries v_wall).
module sph_equations
  use sph_kinds, only: dp
  use sph_case, only: case_t, wall_rule_mirror, continuity_volume
  use sph_kernels, only: kernel_table_t, table_intervals
  use sph_neighbours, only: neighbour_list_t
  use sph_particles, only: bottom_wall
  implicit none
  private
  public :: fluid_rates, pressure_of_density, n_packed

  !> Rows of the packed particle data: x, y, u, v, P/rho^2, 1/rho, m, m/rho.
  integer, parameter :: n_packed = 8

contains

  !> Equation of state P = c^2 (rho - rho0).
  pure elemental real(dp) function pressure_of_density(rho, rho0, c) result(p)
    real(dp), intent(in) :: rho, rho0, c
    p = c * c * (rho - rho0)
  end function pressure_of_density

  !> d rho / dt and d v / dt of the fluid particles 1..n_fluid.
  !> packed is scratch of (n_packed, n_total): the per-particle factors of
  !> the sums, gathered once a step so that a neighbour costs one cache line.
  subroutine fluid_rates(case, table, list, x, y, u, v, rho, p, mass, kind, &
      drho, ax, ay, packed)
    type(case_t), intent(in) :: case
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: x(:), y(:), u(:), v(:), rho(:), p(:), mass(:)
    integer, intent(in) :: kind(:)
    real(dp), intent(inout) :: drho(:), ax(:), ay(:)
    real(dp), intent(inout) :: packed(:, :)
    integer :: i, j

    !$omp parallel do schedule(static)
    do j = 1, case%n_total
      packed(1, j) = x(j)
      packed(2, j) = y(j)
      packed(3, j) = u(j)
      packed(4, j) = v(j)
      packed(5, j) = p(j) / rho(j)**2
      packed(6, j) = 1.0_dp / rho(j)
      packed(7, j) = mass(j)
      packed(8, j) = mass(j) / rho(j)
    end do
    !$omp end parallel do

    !$omp parallel do schedule(static)
    do i = 1, case%n_fluid
      call particle_rates(case, table%inv_step, table%force, i, list%start(i), &
        list%start(i + 1) - 1, list%index, size(packed, 2), packed, kind, &
        drho(i), ax(i), ay(i))
    end do
    !$omp end parallel do
  end subroutine fluid_rates

  !> The sums of fluid particle i over its neighbours nbr(first:last).
  !> force is the kernel table (F, slope, G, slope; sph_kernels).
  subroutine particle_rates(case, inv_step, force, i, first, last, nbr, n, &
      packed, kind, drho_i, ax_i, ay_i)
    type(case_t), intent(in) :: case
    real(dp), intent(in) :: inv_step
    real(dp), intent(in) :: force(4, 0:table_intervals)
    integer, intent(in) :: i, first, last, n
    integer, intent(in) :: nbr(:)
    real(dp), intent(in) :: packed(n_packed, n)
    integer, intent(in) :: kind(n)
    real(dp), intent(out) :: drho_i, ax_i, ay_i
    real(dp) :: xi, yi, ui, vi, pi_i, inv_rho_i, length, half, height
    real(dp) :: sum_div, sum_px, sum_py, sum_vx, sum_vy
    real(dp) :: dx, dy, r2, s, frac, f, g, uij, vij, mj, press, visc
    real(dp) :: beta, beta_max, d_i, d_j
    integer :: j, k, t, weight_row, n_fluid
    logical :: mirror

    xi = packed(1, i); yi = packed(2, i); ui = packed(3, i); vi = packed(4, i)
    pi_i = packed(5, i); inv_rho_i = packed(6, i)
    length = case%length
    half = 0.5_dp * length
    height = case%height
    n_fluid = case%n_fluid
    mirror = case%wall_rule_kind == wall_rule_mirror
    beta_max = case%mirror_beta_max
    weight_row = 7
    if (case%continuity_kind == continuity_volume) weight_row = 8

    sum_div = 0; sum_px = 0; sum_py = 0; sum_vx = 0; sum_vy = 0
    do k = first, last
      j = nbr(k)
      dx = xi - packed(1, j)
      ! Minimum image along the periodic x.
      dx = dx - merge(length, 0.0_dp, dx > half) + merge(length, 0.0_dp, dx < -half)
      dy = yi - packed(2, j)
      r2 = dx * dx + dy * dy
      ! F and G from the table (0 beyond the support).
      s = r2 * inv_step
      t = max(0, min(int(s), table_intervals))
      frac = s - t
      f = force(1, t) + frac * force(2, t)
      g = force(3, t) + frac * force(4, t)
      uij = ui - packed(3, j)
      vij = vi - packed(4, j)
      if (mirror .and. j > n_fluid) then
        if (kind(j) == bottom_wall) then
          d_i = yi; d_j = -packed(2, j)
        else
          d_i = height - yi; d_j = packed(2, j) - height
        end if
        beta = beta_max
        if (d_i > 0) beta = min(beta_max, 1 + d_j / d_i)
        uij = beta * uij
        vij = beta * vij
      end if
      mj = packed(7, j)
      ! m_j v_ij . grad_i W_ij (or V_j v_ij . grad_i W_ij)
      sum_div = sum_div + packed(weight_row, j) * (uij * dx + vij * dy) * f
      ! m_j (P_i/rho_i^2 + P_j/rho_j^2) F_ij x_ij
      press = mj * (pi_i + packed(5, j)) * f
      sum_px = sum_px + press * dx
      sum_py = sum_py + press * dy
      ! (mu_i + mu_j) / (rho_i rho_j) = nu (1/rho_i + 1/rho_j), times G_ij
      visc = mj * (inv_rho_i + packed(6, j)) * g
      sum_vx = sum_vx + visc * uij
      sum_vy = sum_vy + visc * vij
    end do

    if (weight_row == 8) then
      drho_i = sum_div / inv_rho_i
    else
      drho_i = sum_div
    end if
    ax_i = -sum_px + case%nu * case%viscous_scale * sum_vx + case%body_force
    ay_i = -sum_py + case%nu * case%viscous_scale * sum_vy
  end subroutine particle_rates

end module sph_equations
