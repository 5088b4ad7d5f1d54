!> The density beyond the rates of a step (docs/physics.md, "Time stepping"
!> and "Density re-initialisation"): the continuity rate at the kicked
!> velocities (the semi-implicit density), and the density from the
!> particles' arrangement (summation, scaled by its value on the lattice:
!> sph_lattice_sums).
module sph_density
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_case_type, only: case_t
  use sph_kernels, only: kernel_table_t, table_value
  use sph_particles, only: state_t
  use sph_neighbours, only: neighbour_list_t
  use sph_periodic, only: periodic_box_t, separation, wrap_everywhere
  use sph_pair_scratch, only: pair_scratch_t, col_weight, term_geo_x, term_geo_y, contact_beta
  use sph_settings, only: wall_rule_mirror, continuity_form_volume
  implicit none
  private
  public :: continuity_increment, summation_density

contains

  !> The continuity rate at the velocities v + dv, from the rate at v that
  !> fluid_rates gave (drho): the rate is linear in the velocities, so
  !>   drho_i(v + dv) = drho_i(v) + sum_j w_j dv_ij . F_ij x_ij
  !> with the pair geometry F x_ij that fluid_rates kept (docs/physics.md,
  !> "Time stepping"). dv is the fluid's (n_fluid): a solid particle keeps
  !> its velocity, so a contact pair's dv_ib is dv_i (times beta under the
  !> mirror rule). share (>= the inner pairs) and increment (n_fluid) are
  !> scratch.
  subroutine continuity_increment(c, list, du, dv, s, scratch, share, increment)
    type(case_t), intent(in) :: c
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: du(:), dv(:)
    type(state_t), intent(inout) :: s          !< its drho is incremented
    type(pair_scratch_t), intent(in) :: scratch
    real(dp), intent(inout) :: share(:), increment(:)
    integer :: i, j, k, kp
    real(dp) :: d, sum_d
    logical :: mirror

    mirror = c%wall_rule_kind == wall_rule_mirror
    associate (weight => scratch%q(:, col_weight), terms => scratch%inner, &
        inner => list%inner, contact => list%contact)
      !$omp parallel do schedule(static) private(j, k, kp, d, sum_d) &
      !$omp&   if (size(s%x) >= parallel_min_particles)
      do i = 1, s%n_fluid
        sum_d = 0
        do k = list%split(i), inner%start(i + 1) - 1
          j = inner%index(k)
          kp = k + list%upper_base(i) - list%split(i)
          d = (du(i) - du(j)) * terms(kp, term_geo_x) + (dv(i) - dv(j)) * terms(kp, term_geo_y)
          sum_d = sum_d + weight(j) * d
          share(kp) = weight(i) * d
        end do
        do k = contact%start(i), contact%start(i + 1) - 1
          d = du(i) * scratch%contact(k, 1) + dv(i) * scratch%contact(k, 2)
          if (mirror) d = scratch%contact(k, contact_beta) * d   ! (contact_pairs' beta)
          sum_d = sum_d + weight(contact%index(k)) * d
        end do
        increment(i) = sum_d
      end do
      !$omp end parallel do
      !$omp parallel do schedule(static) private(k, sum_d) &
      !$omp&   if (size(s%x) >= parallel_min_particles)
      do j = 1, s%n_fluid
        sum_d = increment(j)
        do k = inner%start(j), list%split(j) - 1
          sum_d = sum_d + share(list%partner(k))
        end do
        if (c%continuity_form_kind == continuity_form_volume) sum_d = s%rho(j) * sum_d
        s%drho(j) = s%drho(j) + sum_d
      end do
      !$omp end parallel do
    end associate
  end subroutine continuity_increment

  !> The density of the fluid particles from their arrangement (docs/physics.md,
  !> "Density re-initialisation"): the summation sum_j m_j W_ij over the
  !> fluid and solid neighbours, j = i and its images included, divided by
  !> its value on the initial lattice, so that the lattice has rho0
  !> exactly. (Shepard's normalised form, sum m_j W_ij / sum V_j W_ij, keeps
  !> a drifted mean density; this does not.)
  subroutine summation_density(case, box, table, list, s, new_rho)
    type(case_t), intent(in) :: case
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    type(state_t), intent(in) :: s
    real(dp), intent(out) :: new_rho(:)
    integer :: i, j, k, m
    real(dp) :: sum_m, dx0, dx, dy

    !$omp parallel do schedule(static) private(j, k, m, sum_m, dx0, dx, dy) &
    !$omp&   if (size(s%x) >= parallel_min_particles)
    do i = 1, s%n_fluid
      sum_m = s%mass(i) * table_value(table, 0.0_dp)
      ! The particle's own images (cancelling in the forces) count here.
      do m = 1, box%images
        sum_m = sum_m + 2 * s%mass(i) * table_value(table, (m * box%length)**2)
      end do
      ! Every neighbour, fluid and solid alike.
      associate (rows => list%all)
        do k = rows%start(i), rows%start(i + 1) - 1
          j = rows%index(k)
          call separation(box, wrap_everywhere(box), s%x(i), s%y(i), s%x(j), s%y(j), dx0, dy)
          do m = -box%images, box%images
            dx = dx0 + m * box%length
            sum_m = sum_m + s%mass(j) * table_value(table, dx * dx + dy**2)
          end do
        end do
      end associate
      new_rho(i) = sum_m * case%density_sum_scale
    end do
    !$omp end parallel do
  end subroutine summation_density

end module sph_density
