!> The rates of change of the fluid particles (docs/physics.md, "Equations"), with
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
!> lattice correction, viscous_lattice_sum). Equation of state (paper):
!>   P = c^2 (rho - rho0).
!>
!> The sums run over the two relations of the neighbour list: the fluid
!> neighbours (inner_pairs) and the solid ones (contact_pairs). A solid
!> particle j carries the velocity the wall rule gave it (sph_walls) in the
!> viscous term; in the continuity equation a body's particle carries the
!> body's own velocity instead (Adami, Hu & Adams 2012, Sec. 2.3: the
!> rule's 2 v_s - v~ would add a divergence the body does not have), and a
!> flat wall's the virtual one (the paper's rule: along a row-invariant flow
!> it adds none). With wall_rule = 'mirror' a fluid-wall pair uses Morris's
!> rule v_ij = beta (v_i - v_wall), beta = min(beta_max, 1 + d_j / d_i), d
!> the distance to the wall (Morris 1997, Eq. 26, beta_max = 1.5: the
!> setting mirror_beta_max; the wall's particle carries v_wall).
module sph_equations
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_case_type, only: case_t
  use sph_kernels, only: kernel_table_t, table_force, table_interval, kernel_support, &
    kernel_gradient_factors, table_intervals
  use sph_particles, only: state_t
  use sph_solids, only: body, velocity_at
  use sph_neighbours, only: neighbour_list_t
  use sph_periodic, only: periodic_box_t, separation, edge_periods
  use sph_walls, only: mirror_factor
  use sph_settings, only: wall_rule_mirror, continuity_form_volume
  implicit none
  private
  public :: pair_scratch_t, fit_pair_scratch, fluid_rates, pressure_of_density, &
    viscous_lattice_sum, col_weight, term_geo_x, term_geo_y

  !> Columns of the particles the pair passes read (a row a particle, set
  !> each step by fluid_rates): position, velocity, P / rho^2, 1 / rho, m,
  !> the continuity weight w (m, or m / rho for 'volume'), the volume
  !> m / rho, and the velocity in the continuity term (the particle's own;
  !> a body particle's, its body's).
  integer, parameter :: col_x = 1, col_y = 2, col_u = 3, col_v = 4, col_p_rho2 = 5, &
    col_inv_rho = 6, col_mass = 7, col_weight = 8, col_volume = 9, col_u_div = 10, &
    col_v_div = 11, n_columns = 11

  !> Columns of what the inner pass keeps of each pair (i, j > i), by pair
  !> number (sph_neighbours): j's shares of the continuity rate and of the
  !> two accelerations, and the pair geometry F x_ij summed over the images
  !> (kept for the semi-implicit density and shifting). A contact pair
  !> keeps only its geometry (a solid particle takes no share).
  integer, parameter :: term_div = 1, term_ax = 2, term_ay = 3, term_geo_x = 4, &
    term_geo_y = 5, n_terms = 5

  !> The terms of one pair: the continuity term D = v_ij . x_ij F (with the
  !> continuity velocities), the accelerations' A and B, and the geometry
  !> F x_ij (gx, gy), each summed over the images (image_terms).
  type :: pair_t
    real(dp) :: d = 0, a = 0, b = 0, gx = 0, gy = 0
  end type pair_t

  !> The pair passes' scratch, sized by the counts of the state and the list
  !> (fit_pair_scratch): the particles' columns, the inner pairs' terms,
  !> the contact pairs' geometry, and the fluid's concentration gradient
  !> grad C_i = sum_j V_j grad_i W_ij (shifting; zeros without).
  type :: pair_scratch_t
    real(dp), allocatable :: q(:, :)          !< (particles, n_columns)
    real(dp), allocatable :: inner(:, :)      !< (>= inner pairs, n_terms)
    real(dp), allocatable :: contact(:, :)    !< (>= contact pairs, 2): F x_ib
    real(dp), allocatable :: grad_cx(:), grad_cy(:)   !< (fluid particles)
  end type pair_scratch_t

contains

  !> Morris's viscous operator applied to u = y^2 on the infinite initial
  !> lattice, divided by the exact nu d2u/dy2 (docs/physics.md, "Lattice
  !> sums"): 0.9922 for the quintic, h = 1.1 dx, eta = 0.1 h. Lengths in
  !> units of dx.
  real(dp) function viscous_lattice_sum(kernel, h_factor, eta_factor) result(ratio)
    integer, intent(in) :: kernel
    real(dp), intent(in) :: h_factor, eta_factor
    integer :: i, j, reach, m
    real(dp), allocatable :: r2(:), y2(:), f(:)

    reach = ceiling(kernel_support(kernel) * h_factor) + 1
    allocate (r2((2 * reach + 1)**2), y2((2 * reach + 1)**2))
    m = 0
    do j = -reach, reach
      do i = -reach, reach
        if (i == 0 .and. j == 0) cycle
        m = m + 1
        r2(m) = real(i * i + j * j, dp)
        y2(m) = real(j * j, dp)
      end do
    end do
    allocate (f(m))
    call kernel_gradient_factors(kernel, h_factor, m, r2(:m), f)
    ! L u = sum_j V_j 2 nu r^2 F / (r^2 + eta^2) (u_i - u_j), with u_i = 0,
    ! u_j = y_j^2, V_j = 1; the exact value is 2 nu.
    ratio = -sum(f * r2(:m) * y2(:m) / (r2(:m) + (eta_factor * h_factor)**2))
  end function viscous_lattice_sum

  !> Equation of state P = c^2 (rho - rho0).
  pure elemental real(dp) function pressure_of_density(rho, rho0, c) result(p)
    real(dp), intent(in) :: rho, rho0, c
    p = c * c * (rho - rho0)
  end function pressure_of_density

  !> Sizes the scratch for the state's particles and the list's pairs, with
  !> room for 1/8 more pairs so that rebuilt lists rarely reallocate; it
  !> grows when the counts grow.
  subroutine fit_pair_scratch(s, list, scratch)
    type(state_t), intent(in) :: s
    type(neighbour_list_t), intent(in) :: list
    type(pair_scratch_t), intent(inout) :: scratch
    integer :: n_contact

    if (allocated(scratch%q)) then
      if (size(scratch%q, 1) /= size(s%x)) deallocate (scratch%q, scratch%grad_cx, &
        scratch%grad_cy)
    end if
    if (.not. allocated(scratch%q)) allocate (scratch%q(size(s%x), n_columns), &
      scratch%grad_cx(s%n_fluid), scratch%grad_cy(s%n_fluid))
    call fit_rows(scratch%inner, list%n_pairs, n_terms)
    n_contact = list%contact%start(size(list%contact%start)) - 1
    call fit_rows(scratch%contact, n_contact, 2)

  contains

    subroutine fit_rows(a, rows, columns)
      real(dp), allocatable, intent(inout) :: a(:, :)
      integer, intent(in) :: rows, columns
      if (allocated(a)) then
        if (size(a, 1) >= rows) return
        deallocate (a)
      end if
      allocate (a(rows + rows / 8, columns))
    end subroutine fit_rows

  end subroutine fit_pair_scratch

  !> d rho / dt and d v / dt of the fluid particles of s, at the body force
  !> F (its value at the time of the evaluation, sph_drive).
  !>
  !> Each pair is evaluated once. Pass 1, for each fluid i: over its fluid
  !> neighbours j > i (inner_pairs), adding i's share and keeping j's share
  !> in scratch%inner (the terms are symmetric or antisymmetric in i and j),
  !> then over its solid neighbours (contact_pairs). Pass 2, for each fluid
  !> j: adds the shares kept by its fluid neighbours i < j, in list order.
  !> Every thread writes only its own particles and pairs, so the sums do not
  !> depend on the number of threads. With the semi-implicit density or
  !> shifting, pass 1 also keeps each pair's F x_ij summed over its images;
  !> with shifting the two passes also sum the concentration gradient of
  !> the fluid, solid particles included (docs/physics.md, "Particle
  !> shifting").
  subroutine fluid_rates(c, box, table, list, body_force, s, scratch)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: body_force
    type(state_t), intent(inout) :: s        !< its rates drho, ax, ay are set
    type(pair_scratch_t), intent(inout) :: scratch
    integer :: i, j, k, n, nf
    real(dp) :: sums(5)
    logical :: volume_form, gradient

    n = size(s%x)
    nf = s%n_fluid
    volume_form = c%continuity_form_kind == continuity_form_volume
    gradient = c%shift_particles
    call fill_columns(s, volume_form, scratch%q)

    !$omp parallel do schedule(static) private(sums) if (n >= parallel_min_particles)
    do i = 1, nf
      call inner_pairs(c, box, table, list, i, scratch%q, scratch%inner, sums)
      call contact_pairs(c, box, table, list, i, s, scratch%q, scratch%contact, sums)
      s%drho(i) = sums(1); s%ax(i) = sums(2); s%ay(i) = sums(3)
      scratch%grad_cx(i) = sums(4); scratch%grad_cy(i) = sums(5)
    end do
    !$omp end parallel do

    !$omp parallel do schedule(static) private(k, sums) if (n >= parallel_min_particles)
    do j = 1, nf
      sums(:3) = [s%drho(j), s%ax(j), s%ay(j)]
      associate (inner => scratch%inner, rows => list%inner)
        do k = rows%start(j), list%split(j) - 1
          sums(1) = sums(1) + inner(list%partner(k), term_div)
          sums(2) = sums(2) + inner(list%partner(k), term_ax)
          sums(3) = sums(3) + inner(list%partner(k), term_ay)
        end do
        if (volume_form) sums(1) = s%rho(j) * sums(1)
        s%drho(j) = sums(1)
        s%ax(j) = sums(2) + body_force
        s%ay(j) = sums(3)
        if (gradient) then
          ! The pair (i, j) keeps F x_ij = -F x_ji.
          sums(4:5) = [scratch%grad_cx(j), scratch%grad_cy(j)]
          do k = rows%start(j), list%split(j) - 1
            sums(4) = sums(4) - scratch%q(rows%index(k), col_volume) &
              * inner(list%partner(k), term_geo_x)
            sums(5) = sums(5) - scratch%q(rows%index(k), col_volume) &
              * inner(list%partner(k), term_geo_y)
          end do
          scratch%grad_cx(j) = sums(4)
          scratch%grad_cy(j) = sums(5)
        end if
      end associate
    end do
    !$omp end parallel do
  end subroutine fluid_rates

  !> The particles' columns (col_*) from the state.
  subroutine fill_columns(s, volume_form, q)
    type(state_t), intent(in) :: s
    logical, intent(in) :: volume_form
    real(dp), contiguous, intent(inout) :: q(:, :)
    integer :: j

    !$omp parallel do schedule(static) if (size(s%x) >= parallel_min_particles)
    do j = 1, size(s%x)
      q(j, col_x) = s%x(j)
      q(j, col_y) = s%y(j)
      q(j, col_u) = s%u(j)
      q(j, col_v) = s%v(j)
      q(j, col_p_rho2) = s%p(j) / s%rho(j)**2
      q(j, col_inv_rho) = 1.0_dp / s%rho(j)
      q(j, col_mass) = s%mass(j)
      q(j, col_volume) = s%mass(j) / s%rho(j)
      q(j, col_weight) = merge(q(j, col_volume), s%mass(j), volume_form)
      q(j, col_u_div) = s%u(j)
      q(j, col_v_div) = s%v(j)
      if (s%owner(j) > 0) then
        if (s%solids(s%owner(j))%kind == body) call velocity_at(s%solids(s%owner(j)), &
          s%x(j), s%y(j), q(j, col_u_div), q(j, col_v_div))
      end if
    end do
    !$omp end parallel do
  end subroutine fill_columns

  !> Pass 1 of fluid particle i over its fluid neighbours j > i. With
  !> D = v_ij . x_ij F,
  !> A = (P_i/rho_i^2 + P_j/rho_j^2) F dx - nu s (1/rho_i + 1/rho_j) G u_ij
  !> (B likewise along y), each summed over the periodic images of j
  !> (image_terms): i gets (w_j D, -m_j A, -m_j B) and j gets (w_i D, m_i A,
  !> m_i B), with w = m ('mass') or m / rho ('volume'), kept in terms by
  !> pair number. sums: i's continuity rate, accelerations and (with
  !> shifting) concentration gradient so far, from these pairs alone.
  subroutine inner_pairs(c, box, table, list, i, q, terms, sums)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    integer, intent(in) :: i
    real(dp), contiguous, intent(in) :: q(:, :)          !< the particles (fluid_rates)
    real(dp), contiguous, intent(inout) :: terms(:, :)   !< the inner pairs' terms
    real(dp), intent(out) :: sums(5)
    real(dp) :: xi, yi, ui, vi, pi_i, inv_rho_i, mi, wi, nu_s, x_ij, y_ij, period, period_y
    real(dp) :: sum_div, sum_ax, sum_ay, sum_cx, sum_cy, inv_step, beyond
    type(pair_t) :: t
    logical :: nearest, keep_geometry, gradient
    integer :: j, k, kp, k_first

    xi = q(i, col_x); yi = q(i, col_y); ui = q(i, col_u); vi = q(i, col_v)
    pi_i = q(i, col_p_rho2); inv_rho_i = q(i, col_inv_rho); mi = q(i, col_mass)
    wi = q(i, col_weight)
    ! The case's numbers as locals (else read again at every pair).
    nu_s = c%nu * c%viscous_scale
    keep_geometry = c%semi_implicit_density .or. c%shift_particles
    gradient = c%shift_particles
    nearest = box%images == 0
    inv_step = table%inv_step
    beyond = real(table_intervals, dp)
    call edge_periods(box, xi, yi, c%cutoff, period, period_y)
    k_first = list%split(i)
    ! The sums in locals (sums may be the caller's array, which the stores
    ! into terms could alias: they would go through memory).
    sum_div = 0; sum_ax = 0; sum_ay = 0; sum_cx = 0; sum_cy = 0
    associate (nbr => list%inner%index)
      do k = k_first, list%inner%start(i + 1) - 1
        j = nbr(k)
        kp = k + list%upper_base(i) - k_first     ! the pair's number
        call separation(xi, yi, q(j, col_x), q(j, col_y), period, period_y, x_ij, y_ij)
        if (nearest .and. (x_ij * x_ij + y_ij * y_ij) * inv_step >= beyond) then
          ! A pair in the list's skin, beyond the support: the table's last
          ! node, where F = G = 0, so every term is an exact zero and adds
          ! nothing to any sum. Stored as zeros, without the lookups.
          terms(kp, term_div) = 0
          terms(kp, term_ax) = 0
          terms(kp, term_ay) = 0
          if (keep_geometry) then
            terms(kp, term_geo_x) = 0
            terms(kp, term_geo_y) = 0
          end if
          cycle
        end if
        t = image_terms(table, box, x_ij, y_ij, ui - q(j, col_u), vi - q(j, col_v), &
          ui - q(j, col_u), vi - q(j, col_v), pi_i + q(j, col_p_rho2), &
          nu_s * (inv_rho_i + q(j, col_inv_rho)))
        if (keep_geometry) then
          terms(kp, term_geo_x) = t%gx
          terms(kp, term_geo_y) = t%gy
        end if
        if (gradient) then
          sum_cx = sum_cx + q(j, col_volume) * t%gx
          sum_cy = sum_cy + q(j, col_volume) * t%gy
        end if
        sum_div = sum_div + q(j, col_weight) * t%d
        sum_ax = sum_ax - q(j, col_mass) * t%a
        sum_ay = sum_ay - q(j, col_mass) * t%b
        ! j's share.
        terms(kp, term_div) = wi * t%d
        terms(kp, term_ax) = mi * t%a
        terms(kp, term_ay) = mi * t%b
      end do
    end associate
    sums = [sum_div, sum_ax, sum_ay, sum_cx, sum_cy]
  end subroutine inner_pairs

  !> Pass 1 of fluid particle i over its solid neighbours b, continuing
  !> sums (inner_pairs): the same terms, with b's continuity velocity
  !> (col_u_div) in D and, under the mirror rule, v_ib = beta (v_i - v_wall)
  !> (the wall's particle carries v_wall). A solid particle takes no share;
  !> the pair's geometry F x_ib is kept in geometry, by its contact entry
  !> (the semi-implicit density).
  subroutine contact_pairs(c, box, table, list, i, s, q, geometry, sums)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    integer, intent(in) :: i
    type(state_t), intent(in) :: s                        !< the owners and the solids
    real(dp), contiguous, intent(in) :: q(:, :)           !< the particles (fluid_rates)
    real(dp), contiguous, intent(inout) :: geometry(:, :) !< F x_ib of each contact pair
    real(dp), intent(inout) :: sums(5)
    real(dp) :: xi, yi, ui, vi, pi_i, inv_rho_i, nu_s, x_ib, y_ib, period, period_y, beta
    real(dp) :: sum_div, sum_ax, sum_ay, sum_cx, sum_cy, inv_step, beyond
    type(pair_t) :: t
    logical :: keep_geometry, mirror, nearest
    integer :: b, k

    xi = q(i, col_x); yi = q(i, col_y); ui = q(i, col_u); vi = q(i, col_v)
    pi_i = q(i, col_p_rho2); inv_rho_i = q(i, col_inv_rho)
    nu_s = c%nu * c%viscous_scale
    keep_geometry = c%semi_implicit_density
    mirror = c%wall_rule_kind == wall_rule_mirror
    nearest = box%images == 0
    inv_step = table%inv_step
    beyond = real(table_intervals, dp)
    beta = 1
    call edge_periods(box, xi, yi, c%cutoff, period, period_y)
    sum_div = sums(1); sum_ax = sums(2); sum_ay = sums(3); sum_cx = sums(4); sum_cy = sums(5)
    do k = list%contact%start(i), list%contact%start(i + 1) - 1
      b = list%contact%index(k)
      call separation(xi, yi, q(b, col_x), q(b, col_y), period, period_y, x_ib, y_ib)
      if (nearest .and. (x_ib * x_ib + y_ib * y_ib) * inv_step >= beyond) then
        ! In the skin, beyond the support: exact zeros (inner_pairs).
        if (keep_geometry) geometry(k, :) = 0
        cycle
      end if
      if (mirror) beta = mirror_factor(c, box, s%solids(s%owner(b)), xi, yi, q(b, col_x), &
        q(b, col_y))
      ! (beta = 1 but under the mirror rule: multiplying by 1 is exact.)
      t = image_terms(table, box, x_ib, y_ib, beta * (ui - q(b, col_u)), &
        beta * (vi - q(b, col_v)), beta * (ui - q(b, col_u_div)), &
        beta * (vi - q(b, col_v_div)), pi_i + q(b, col_p_rho2), &
        nu_s * (inv_rho_i + q(b, col_inv_rho)))
      if (keep_geometry) then
        geometry(k, 1) = t%gx
        geometry(k, 2) = t%gy
      end if
      if (c%shift_particles) then
        sum_cx = sum_cx + q(b, col_volume) * t%gx
        sum_cy = sum_cy + q(b, col_volume) * t%gy
      end if
      sum_div = sum_div + q(b, col_weight) * t%d
      sum_ax = sum_ax - q(b, col_mass) * t%a
      sum_ay = sum_ay - q(b, col_mass) * t%b
    end do
    sums = [sum_div, sum_ax, sum_ay, sum_cx, sum_cy]
  end subroutine contact_pairs

  !> The terms of one pair from its separation (x_ij, y_ij) to the nearest
  !> image, its velocity differences in the viscous term (u_ij, v_ij) and in
  !> the continuity term (cu_ij, cv_ij), p_sum = P_i/rho_i^2 + P_j/rho_j^2
  !> and visc = nu s (1/rho_i + 1/rho_j), since (mu_i + mu_j) / (rho_i
  !> rho_j) = nu (1/rho_i + 1/rho_j). Over every periodic image m of j with
  !> |m| <= box%images (sph_periodic; those beyond the support add exact
  !> zeros), all carrying j's state, so the sums over the images of F, F dx
  !> and G make the terms. With the nearest image only (the period at least
  !> twice the support), the one-image expressions, which round differently.
  pure function image_terms(table, box, x_ij, y_ij, u_ij, v_ij, cu_ij, cv_ij, p_sum, visc) &
      result(t)
    type(kernel_table_t), intent(in) :: table
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: x_ij, y_ij, u_ij, v_ij, cu_ij, cv_ij, p_sum, visc
    type(pair_t) :: t
    real(dp) :: dx, f, g, sum_f, sum_fdx, sum_g, frac
    integer :: m, node

    if (box%images == 0) then
      call table_force(table, x_ij * x_ij + y_ij * y_ij, f, g)
      t%d = (cu_ij * x_ij + cv_ij * y_ij) * f
      t%a = p_sum * f * x_ij - visc * g * u_ij
      t%b = p_sum * f * y_ij - visc * g * v_ij
      t%gx = f * x_ij
      t%gy = f * y_ij
      return
    end if
    sum_f = 0; sum_fdx = 0; sum_g = 0
    do m = -box%images, box%images
      dx = x_ij + m * box%length
      call table_interval(table, dx * dx + y_ij * y_ij, node, frac)
      f = table%force(1, node) + frac * table%force(2, node)
      sum_f = sum_f + f
      sum_fdx = sum_fdx + f * dx
      ! G's node and slope added to the sum one after the other: the
      ! numbers of the paper's cases, bit for bit, as they were first run.
      sum_g = sum_g + table%force(3, node) + frac * table%force(4, node)
    end do
    t%d = cu_ij * sum_fdx + cv_ij * y_ij * sum_f
    t%a = p_sum * sum_fdx - visc * sum_g * u_ij
    t%b = p_sum * y_ij * sum_f - visc * sum_g * v_ij
    t%gx = sum_fdx
    t%gy = y_ij * sum_f
  end function image_terms

end module sph_equations
