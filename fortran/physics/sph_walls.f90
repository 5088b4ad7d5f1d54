!> Virtual wall particles (the paper's CSPM step; docs/physics.md, "Walls").
!>
!> Each virtual particle a takes a Shepard (zeroth-order CSPM) average of its
!> fluid neighbours f, with V_f = m_f / rho_f:
!>   f~_a = sum_f f_f W_af V_f / sum_f W_af V_f,
!> then imposes no-slip, v_a = 2 v_wall - v~_a, takes the pressure
!>   P_a = sum_f (P_f + rho_f (F - a_w) (x_a - x_f)) W_af V_f / sum_f W_af V_f
!> (Adami, Hu & Adams 2012, Eq. 27: the body force F(t) less the wall's
!> acceleration a_w(t), both along x), and the density of the inverse
!> equation of state. The particles of a body take the same rule with
!> v_wall = 0 and a_w = 0, x_a - x_f in both x and y being the
!> generalised wall condition of Adami et al. for a wall of any shape. A virtual
!> particle with no fluid neighbour (the outer layers) keeps the wall's
!> speed and rho0: a Shepard average over nothing is 0/0.
!>
!> With wall_rule = 'mirror' the velocity is not averaged here: the
!> equations use Morris's pairwise rule instead (sph_equations).
module sph_walls
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_case_type, only: case_t
  use sph_settings, only: wall_rule_shepard
  use sph_kernels, only: kernel_table_t, table_value
  use sph_neighbours, only: neighbour_list_t
  use sph_particles, only: bottom_wall, top_wall, body
  use sph_drive, only: body_force_at, wall_speed_at, wall_acceleration_at, &
    wall_displacement, walls_move
  use sph_periodic, only: minimum_image, wrap_periodic
  implicit none
  private
  public :: update_virtual_particles, move_walls, mirror_factor

contains


  !> Sets velocity, pressure and density of every virtual particle from the
  !> fluid, at time t.
  subroutine update_virtual_particles(case, table, list, t, x, y, u, v, rho, p, &
      mass, kind)
    type(case_t), intent(in) :: case
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: t
    real(dp), intent(in) :: x(:), y(:), mass(:)
    real(dp), intent(inout) :: u(:), v(:), rho(:), p(:)
    integer, intent(in) :: kind(:)
    real(dp) :: sum_w, sum_u, sum_v, sum_p, dx0, dx, dy, r2, vw, wall_u, force
    real(dp) :: speed(bottom_wall:body), relative_force(bottom_wall:body)
    integer :: a, j, k, m, w

    ! A body is held at rest: u = 0, a_w = 0 (wall_speed_at is 0 for it).
    do w = bottom_wall, body
      speed(w) = wall_speed_at(case, w, t)
      relative_force(w) = body_force_at(case, t) - wall_acceleration_at(case, w, t)
    end do
    !$omp parallel do schedule(static) private(sum_w, sum_u, sum_v, sum_p, &
    !$omp&   dx0, dx, dy, r2, vw, wall_u, force, j, k, m) if (case%n_total >= parallel_min_particles)
    do a = case%n_fluid + 1, case%n_total
      force = relative_force(kind(a))
      sum_w = 0; sum_u = 0; sum_v = 0; sum_p = 0
      do k = list%start(a), list%start(a + 1) - 1
        j = list%index(k)
        dx0 = minimum_image(x(a) - x(j), case%period)
        dy = y(a) - y(j)
        if (case%periodic_y) dy = minimum_image(dy, case%period_y)
        ! Every periodic image of j within the support (sph_equations).
        do m = -case%images, case%images
          dx = dx0 + m * case%period
          r2 = dx * dx + dy**2
          ! W_aj V_j
          vw = table_value(table, r2) * mass(j) / rho(j)
          sum_w = sum_w + vw
          sum_u = sum_u + u(j) * vw
          sum_v = sum_v + v(j) * vw
          sum_p = sum_p + (p(j) + rho(j) * force * dx) * vw
        end do
      end do
      wall_u = speed(kind(a))
      if (sum_w > 0) then
        p(a) = sum_p / sum_w
        if (case%wall_rule_kind == wall_rule_shepard) then
          u(a) = 2 * wall_u - sum_u / sum_w
          v(a) = -sum_v / sum_w
        else
          u(a) = wall_u
          v(a) = 0
        end if
      else
        p(a) = 0
        u(a) = wall_u
        v(a) = 0
      end if
      rho(a) = case%rho0 + p(a) / case%c**2
    end do
    !$omp end parallel do
  end subroutine update_virtual_particles

  !> Morris's mirror factor (Eq. 26) of a fluid particle at y_i and a virtual
  !> particle at y_j: beta = min(mirror_beta_max, 1 + d_j / d_i), d the
  !> distances to the wall between them (the bottom wall's for y_j < 0).
  pure real(dp) function mirror_factor(case, y_i, y_j) result(beta)
    type(case_t), intent(in) :: case
    real(dp), intent(in) :: y_i, y_j
    real(dp) :: d_i, d_j
    if (y_j < 0) then
      d_i = y_i; d_j = -y_j
    else
      d_i = case%height - y_i; d_j = y_j - case%height
    end if
    beta = case%mirror_beta_max
    if (d_i > 0) beta = min(case%mirror_beta_max, 1 + d_j / d_i)
  end function mirror_factor

  !> Moves the virtual particles of moving walls with their wall from t to
  !> t + dt; walls at rest are skipped.
  subroutine move_walls(case, t, dt, x, kind, wraps)
    type(case_t), intent(in) :: case
    real(dp), intent(in) :: t, dt
    real(dp), intent(inout) :: x(:)
    integer, intent(in) :: kind(:)
    integer, intent(inout) :: wraps(:)
    integer :: a, w
    real(dp) :: distance(bottom_wall:body)

    if (.not. walls_move(case)) return
    do w = bottom_wall, body
      distance(w) = wall_displacement(case, w, t, dt)
    end do
    do a = case%n_fluid + 1, case%n_total
      if (distance(kind(a)) == 0) cycle
      x(a) = x(a) + distance(kind(a))
      call wrap_periodic(x(a), case%period, wraps(a))
    end do
  end subroutine move_walls

end module sph_walls
