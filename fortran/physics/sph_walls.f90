!> The virtual particles of the solids, walls and bodies alike (the paper's
!> CSPM step; docs/physics.md, "Walls" and "Solids").
!>
!> Each solid particle a takes a Shepard (zeroth-order CSPM) average of its
!> fluid neighbours f, with V_f = m_f / rho_f:
!>   f~_a = sum_f f_f W_af V_f / sum_f W_af V_f,
!> then imposes no-slip, v_a = 2 v_s - v~_a with v_s the velocity of its
!> solid's material there (V + spin x r), takes the pressure
!>   P_a = sum_f (P_f + rho_f (g - a_s) . (x_a - x_f)) W_af V_f / sum_f W_af V_f
!> (Adami, Hu & Adams 2012, Eq. 27: the body force g = F(t) e_x less the
!> acceleration a_s of the solid's material at x_a, rates and centripetal
!> part included, along the whole distance vector; for a solid of any
!> shape and motion this is their generalised wall condition), and the
!> density of the inverse equation of state. A solid particle with no fluid
!> neighbour (the outer layers) keeps its solid's velocity and rho0: a
!> Shepard average over nothing is 0/0.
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
  use sph_particles, only: state_t
  use sph_solids, only: solid_t, set_solid_motion, solid_step, velocity_at, acceleration_at, &
    solid_offset
  use sph_shapes, only: signed_distance
  use sph_drive, only: body_force_at
  use sph_periodic, only: periodic_box_t, separation, wrap_everywhere, wrap_periodic
  implicit none
  private
  public :: update_virtual_particles, move_solids, mirror_factor

contains

  !> Sets velocity, pressure and density of every solid particle of s from
  !> the fluid, with the solids' motion at time t (set here).
  subroutine update_virtual_particles(case, box, table, list, t, s)
    type(case_t), intent(in) :: case
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: t
    type(state_t), intent(inout) :: s
    real(dp) :: sum_w, sum_u, sum_v, sum_p, sum_x, sum_y, dx0, dx, dy, r2, vw
    real(dp) :: u_solid, v_solid, body_force, force_x, force_y, a_x, a_y
    integer :: a, j, k, m, nf
    logical :: turning

    call set_solid_motion(case, s%solids, t)
    body_force = body_force_at(case, t)
    nf = s%n_fluid
    !$omp parallel do schedule(static) private(sum_w, sum_u, sum_v, sum_p, sum_x, sum_y, dx0, &
    !$omp&   dx, dy, r2, vw, u_solid, v_solid, force_x, force_y, a_x, a_y, j, k, m, turning) &
    !$omp&   if (size(s%x) >= parallel_min_particles)
    do a = nf + 1, size(s%x)
      associate (solid => s%solids(s%owner(a)), rows => list%of_solid)
        turning = solid%spin /= 0
        call acceleration_at(solid, box, s%x(a), s%y(a), a_x, a_y)
        force_x = body_force - a_x
        force_y = -a_y
        sum_w = 0; sum_u = 0; sum_v = 0; sum_p = 0; sum_x = 0; sum_y = 0
        do k = rows%start(a - nf), rows%start(a - nf + 1) - 1
          j = rows%index(k)
          call separation(box, wrap_everywhere(box), s%x(a), s%y(a), s%x(j), s%y(j), dx0, dy)
          ! Every periodic image of j within the support (sph_periodic).
          do m = -box%images, box%images
            dx = dx0 + m * box%length
            r2 = dx * dx + dy**2
            ! W_aj V_j
            vw = table_value(table, r2) * s%mass(j) / s%rho(j)
            sum_w = sum_w + vw
            sum_u = sum_u + s%u(j) * vw
            sum_v = sum_v + s%v(j) * vw
            ! (rho F) dx, the order of the flat channel's first runs.
            sum_p = sum_p + (s%p(j) + s%rho(j) * force_x * dx + s%rho(j) * force_y * dy) * vw
          end do
        end do
        ! The solid's velocity at the mirror point, half way from the
        ! particle to its fluid neighbours' centroid x~ (x_a - x~ = sum dx W V /
        ! sum W V): there 2 v_s - v~ is exact for any rigid motion of the
        ! fluid with the solid (a turning solid's velocity varies across its
        ! particles' depth; a translation's does not: the point is then moot,
        ! and not looked for).
        if (turning .and. sum_w > 0) then
          do k = rows%start(a - nf), rows%start(a - nf + 1) - 1
            j = rows%index(k)
            call separation(box, wrap_everywhere(box), s%x(a), s%y(a), s%x(j), s%y(j), dx0, dy)
            do m = -box%images, box%images
              dx = dx0 + m * box%length
              vw = table_value(table, dx * dx + dy**2) * s%mass(j) / s%rho(j)
              sum_x = sum_x + dx * vw
              sum_y = sum_y + dy * vw
            end do
          end do
          call velocity_at(solid, box, s%x(a) - 0.5_dp * sum_x / sum_w, &
            s%y(a) - 0.5_dp * sum_y / sum_w, u_solid, v_solid)
        else
          call velocity_at(solid, box, s%x(a), s%y(a), u_solid, v_solid)
        end if
        if (sum_w > 0) then
          s%p(a) = sum_p / sum_w
          if (case%wall_rule_kind == wall_rule_shepard) then
            s%u(a) = 2 * u_solid - sum_u / sum_w
            s%v(a) = 2 * v_solid - sum_v / sum_w
          else
            s%u(a) = u_solid
            s%v(a) = v_solid
          end if
        else
          s%p(a) = 0
          s%u(a) = u_solid
          s%v(a) = v_solid
        end if
        s%rho(a) = case%rho0 + s%p(a) / case%c**2
      end associate
    end do
    !$omp end parallel do
  end subroutine update_virtual_particles

  !> Morris's mirror factor (Eq. 26) of a fluid particle at (x_i, y_i) and a
  !> particle of a wall: beta = min(mirror_beta_max, 1 + d_j / d_i), d_i the
  !> fluid particle's distance to the wall's surface, d_j the wall
  !> particle's depth below it.
  pure real(dp) function mirror_factor(case, box, wall, x_i, y_i, x_j, y_j) result(beta)
    type(case_t), intent(in) :: case
    type(periodic_box_t), intent(in) :: box
    type(solid_t), intent(in) :: wall
    real(dp), intent(in) :: x_i, y_i, x_j, y_j
    real(dp) :: d_i, d_j, nx, ny
    call signed_distance(wall%shape, box, x_i, y_i, d_i, nx, ny)
    call signed_distance(wall%shape, box, x_j, y_j, d_j, nx, ny)
    beta = case%mirror_beta_max
    if (d_i > 0) beta = min(case%mirror_beta_max, 1 - d_j / d_i)
  end function mirror_factor

  !> Moves the particles of moving solids with their solid from t to
  !> t + dt, rigidly: each by its solid's step of the reference point and
  !> its turn about it (solid_step); solids at rest are skipped. Then the
  !> solids' place and motion at t + dt.
  subroutine move_solids(case, box, t, dt, s)
    type(case_t), intent(in) :: case
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: t, dt
    type(state_t), intent(inout) :: s
    integer :: a, k
    real(dp) :: step_x(size(s%solids)), step_y(size(s%solids)), turn(size(s%solids))
    real(dp) :: rx, ry, c_turn, s_turn

    do k = 1, size(s%solids)
      call solid_step(case, s%solids(k), t, dt, step_x(k), step_y(k), turn(k))
    end do
    if (all(step_x == 0 .and. step_y == 0 .and. turn == 0)) return
    do a = s%n_fluid + 1, size(s%x)
      k = s%owner(a)
      if (step_x(k) == 0 .and. step_y(k) == 0 .and. turn(k) == 0) cycle
      if (turn(k) /= 0) then
        ! r -> R r about the reference point where it is at t.
        call solid_offset(s%solids(k), box, s%x(a), s%y(a), rx, ry)
        c_turn = cos(turn(k)); s_turn = sin(turn(k))
        s%x(a) = s%x(a) + (c_turn - 1) * rx - s_turn * ry
        s%y(a) = s%y(a) + s_turn * rx + (c_turn - 1) * ry
      end if
      s%x(a) = s%x(a) + step_x(k)
      s%y(a) = s%y(a) + step_y(k)
      call wrap_periodic(s%x(a), case%period, s%wraps(a))
      if (case%periodic_y) call wrap_periodic(s%y(a), case%period_y, s%wraps_y(a))
    end do
    call set_solid_motion(case, s%solids, t + dt)
  end subroutine move_solids

end module sph_walls
