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
!> With wall_rule = 'mirror' a fluid-virtual pair uses Morris's rule
!> v_ij = beta (v_i - v_wall), beta = min(beta_max, 1 + d_j / d_i), d the
!> distance to the wall (Morris 1997, Eq. 26, beta_max = 1.5: the setting
!> mirror_beta_max; the virtual particle carries v_wall).
module sph_equations
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_case_type, only: case_t
  use sph_kernels, only: kernel_table_t, table_force, table_interval, table_value, &
    kernel_support, kernel_gradient_factors, kernel_values, table_intervals
  use sph_particles, only: state_t
  use sph_neighbours, only: neighbour_list_t
  use sph_periodic, only: minimum_image
  use sph_walls, only: mirror_factor
  use sph_settings, only: wall_rule_mirror, continuity_form_volume
  implicit none
  private
  public :: fluid_rates, continuity_increment, summation_density
  public :: pressure_of_density, size_pair_scratch, n_columns, col_volume
  public :: viscous_lattice_sum, density_lattice_sum

  !> Columns of the particles the pair pass reads (n_total rows, set each
  !> step by fluid_rates): position, velocity, P / rho^2, 1 / rho, m, the
  !> continuity weight w (m, or m / rho for 'volume') and the volume m / rho.
  integer, parameter :: col_x = 1, col_y = 2, col_u = 3, col_v = 4, col_p_rho2 = 5, &
    col_inv_rho = 6, col_mass = 7, col_weight = 8, col_volume = 9, n_columns = 9

  !> Columns of what pass 1 keeps of each pair (i, j > i), by pair number
  !> (sph_neighbours): j's shares of the continuity rate and of the two
  !> accelerations, and the pair geometry F x_ij summed over the images
  !> (kept for the semi-implicit density and shifting).
  integer, parameter :: term_div = 1, term_ax = 2, term_ay = 3, term_geo_x = 4, &
    term_geo_y = 5, n_terms = 5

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

  !> d rho / dt and d v / dt of the fluid particles 1..n_fluid.
  !>
  !> Each pair is evaluated once. Pass 1, for each fluid i over its
  !> neighbours j > i (pair_pass): adds i's share and keeps j's share in
  !> terms (the terms are symmetric or antisymmetric in i and j). Pass 2,
  !> for each fluid j: adds the shares kept by its neighbours i < j, in list
  !> order. Every thread writes only its own particles and pairs, so the sums
  !> do not depend on the number of threads. With keep_geometry (the
  !> semi-implicit density, shifting) pass 1 also keeps each pair's F x_ij
  !> summed over its images (columns term_geo_x, term_geo_y).
  !> With shifting the two passes also sum the concentration gradient
  !> grad C_i = sum_j V_j grad_i W_ij of the fluid (docs/physics.md,
  !> "Particle shifting"), virtual particles included, into grad_cx, grad_cy.
  !> particles (n_total, n_columns) and terms (>= list%n_pairs, n_terms)
  !> are scratch (size_pair_scratch).
  subroutine fluid_rates(c, table, list, body_force, s, particles, terms, grad_cx, grad_cy)
    type(case_t), intent(in) :: c
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: body_force   !< F at the time of the evaluation (sph_drive)
    type(state_t), intent(inout) :: s    !< its rates drho, ax, ay are set
    real(dp), contiguous, intent(inout) :: particles(:, :), terms(:, :)
    real(dp), intent(inout) :: grad_cx(:), grad_cy(:)   !< n_fluid; zeros without shifting
    integer :: i, j, k, n
    real(dp) :: sum_div, sum_ax, sum_ay, sum_cx, sum_cy
    logical :: keep_geometry, volume_form, nearest, mirror, gradient

    n = c%n_total
    volume_form = c%continuity_form_kind == continuity_form_volume
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do j = 1, n
      particles(j, col_x) = s%x(j)
      particles(j, col_y) = s%y(j)
      particles(j, col_u) = s%u(j)
      particles(j, col_v) = s%v(j)
      particles(j, col_p_rho2) = s%p(j) / s%rho(j)**2
      particles(j, col_inv_rho) = 1.0_dp / s%rho(j)
      particles(j, col_mass) = s%mass(j)
      particles(j, col_volume) = s%mass(j) / s%rho(j)
      particles(j, col_weight) = merge(particles(j, col_volume), s%mass(j), volume_form)
    end do
    !$omp end parallel do

    keep_geometry = c%semi_implicit_density .or. c%shift_particles
    gradient = c%shift_particles
    nearest = c%images == 0
    mirror = c%wall_rule_kind == wall_rule_mirror
    if (nearest .and. .not. (keep_geometry .or. mirror .or. c%periodic_y)) then
      ! The common case, passed as constants, so that the compiler makes a
      ! copy of the pass without the branches of the others (a quarter
      ! fewer instructions: callgrind).
      !$omp parallel do schedule(static) if (n >= parallel_min_particles)
      do i = 1, c%n_fluid
        call pair_pass(c, table, list, i, particles, terms, .true., .false., .false., &
          .false., .false., s%drho(i), s%ax(i), s%ay(i), grad_cx(i), grad_cy(i))
      end do
      !$omp end parallel do
    else if (nearest .and. .not. (keep_geometry .or. mirror)) then
      ! An array of bodies (periodic across y): its own copy likewise.
      !$omp parallel do schedule(static) if (n >= parallel_min_particles)
      do i = 1, c%n_fluid
        call pair_pass(c, table, list, i, particles, terms, .true., .false., .false., &
          .true., .false., s%drho(i), s%ax(i), s%ay(i), grad_cx(i), grad_cy(i))
      end do
      !$omp end parallel do
    else if (nearest .and. gradient .and. .not. (mirror .or. c%periodic_y)) then
      ! A channel with shifting (the defaults at high Re): its own copy.
      !$omp parallel do schedule(static) if (n >= parallel_min_particles)
      do i = 1, c%n_fluid
        call pair_pass(c, table, list, i, particles, terms, .true., .true., .false., &
          .false., .true., s%drho(i), s%ax(i), s%ay(i), grad_cx(i), grad_cy(i))
      end do
      !$omp end parallel do
    else
      !$omp parallel do schedule(static) if (n >= parallel_min_particles)
      do i = 1, c%n_fluid
        call pair_pass(c, table, list, i, particles, terms, nearest, keep_geometry, mirror, &
          c%periodic_y, gradient, s%drho(i), s%ax(i), s%ay(i), grad_cx(i), grad_cy(i))
      end do
      !$omp end parallel do
    end if

    if (c%n_body > 0) call body_continuity(c, table, list, particles, s%drho)

    !$omp parallel do schedule(static) private(k, sum_div, sum_ax, sum_ay, sum_cx, sum_cy) &
    !$omp&   if (n >= parallel_min_particles)
    do j = 1, c%n_fluid
      sum_div = s%drho(j); sum_ax = s%ax(j); sum_ay = s%ay(j)
      do k = list%start(j), list%split(j) - 1
        sum_div = sum_div + terms(list%partner(k), term_div)
        sum_ax = sum_ax + terms(list%partner(k), term_ax)
        sum_ay = sum_ay + terms(list%partner(k), term_ay)
      end do
      if (volume_form) sum_div = s%rho(j) * sum_div
      s%drho(j) = sum_div
      s%ax(j) = sum_ax + body_force
      s%ay(j) = sum_ay
      if (gradient) then
        ! The pair (i, j) keeps F x_ij = -F x_ji.
        sum_cx = grad_cx(j); sum_cy = grad_cy(j)
        do k = list%start(j), list%split(j) - 1
          sum_cx = sum_cx - particles(list%index(k), col_volume) &
            * terms(list%partner(k), term_geo_x)
          sum_cy = sum_cy - particles(list%index(k), col_volume) &
            * terms(list%partner(k), term_geo_y)
        end do
        grad_cx(j) = sum_cx
        grad_cy(j) = sum_cy
      end if
    end do
    !$omp end parallel do
  end subroutine fluid_rates

  !> Pass 1 for fluid particle i over its neighbours j > i. With
  !> D = v_ij . x_ij F,
  !> A = (P_i/rho_i^2 + P_j/rho_j^2) F dx - nu s (1/rho_i + 1/rho_j) G u_ij
  !> (B likewise along y), each summed over the periodic images of j within
  !> the support (image_terms): i gets (w_j D, -m_j A, -m_j B) and a fluid j
  !> gets (w_i D, m_i A, m_i B), with w = m ('mass') or m / rho ('volume').
  !> With mirror (wall_rule = 'mirror') the virtual neighbours (last in the
  !> sorted list) take v_ij = beta (v_i - v_wall) instead, and keep no share.
  !> nearest: the nearest image only (c%images = 0); periodic_y: the nearest
  !> image along y too (the period along y is at least twice the support).
  !> The separations are taken to the nearest image only for a particle i
  !> within the support of a periodic boundary. For the others it changes no
  !> term: the positions lie in [0, period), so a j within the support of i
  !> is at x_i - x_j already; a pair that the wrap would change is beyond
  !> the support both wrapped and not (the period is at least twice the
  !> support), and adds exact zeros either way (the table is zero there).
  !> That saves the pair loop a tenth of its instructions.
  subroutine pair_pass(c, table, list, i, q, terms, nearest, keep_geometry, mirror, &
      periodic_y, gradient, div_i, ax_i, ay_i, cx_i, cy_i)
    type(case_t), intent(in) :: c
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    integer, intent(in) :: i
    real(dp), contiguous, intent(in) :: q(:, :)          !< the particles (fluid_rates)
    real(dp), contiguous, intent(inout) :: terms(:, :)   !< the pairs' terms
    logical, value :: nearest, keep_geometry, mirror, periodic_y, gradient
    real(dp), intent(out) :: div_i, ax_i, ay_i
    real(dp), intent(out) :: cx_i, cy_i   !< i's share of grad C over j > i (0 without gradient)
    real(dp) :: xi, yi, ui, vi, pi_i, inv_rho_i, mi, wi, nu_s, beta, support2, period
    real(dp) :: uij, vij, d, pa, pb, gx, gy, sum_div, sum_ax, sum_ay, x_ij, y_ij, period_y
    real(dp) :: sum_cx, sum_cy
    real(dp) :: margin, inv_step, beyond
    logical :: wrap_x, wrap_y
    integer :: j, k, kp, k_first, k_last, k_mirror

    k_first = list%split(i)
    k_last = list%start(i + 1) - 1
    xi = q(i, col_x); yi = q(i, col_y); ui = q(i, col_u); vi = q(i, col_v)
    pi_i = q(i, col_p_rho2); inv_rho_i = q(i, col_inv_rho); mi = q(i, col_mass)
    wi = q(i, col_weight)
    ! The case's numbers as locals (else read again at every pair).
    nu_s = c%nu * c%viscous_scale
    support2 = c%cutoff**2
    period = c%period
    period_y = c%period_y
    margin = c%cutoff
    inv_step = table%inv_step
    beyond = real(table_intervals, dp)
    wrap_x = .not. nearest .or. xi < margin .or. xi > period - margin
    wrap_y = periodic_y .and. (yi < margin .or. yi > period_y - margin)
    k_mirror = k_last + 1
    associate (nbr => list%index)
      if (mirror) then
        do k = k_last, k_first, -1
          if (nbr(k) <= c%n_fluid) exit
          k_mirror = k
        end do
      end if
      ! The sums in locals (div_i, ... may be the caller's arrays, which the
      ! stores into terms could alias: they would go through memory).
      sum_div = 0; sum_ax = 0; sum_ay = 0; sum_cx = 0; sum_cy = 0
      do k = k_first, k_last
        j = nbr(k)
        kp = k + list%upper_base(i) - k_first     ! the pair's number
        uij = ui - q(j, col_u)
        vij = vi - q(j, col_v)
        if (mirror .and. k >= k_mirror) then
          ! A virtual particle under Morris's mirror rule: v_ij = beta (v_i - v_wall).
          beta = mirror_factor(c, yi, q(j, col_y))
          uij = beta * uij
          vij = beta * vij
        end if
        x_ij = xi - q(j, col_x)
        if (wrap_x) x_ij = minimum_image(x_ij, period)
        y_ij = yi - q(j, col_y)
        if (wrap_y) y_ij = minimum_image(y_ij, period_y)
        if (nearest .and. (x_ij * x_ij + y_ij * y_ij) * inv_step >= beyond) then
          ! A pair in the list's skin, beyond the support: the table's last
          ! node, where F = G = 0, so every term is an exact zero and adds
          ! nothing to any sum. Stored as zeros, without the lookups.
          if (keep_geometry) then
            terms(kp, term_geo_x) = 0
            terms(kp, term_geo_y) = 0
          end if
          if (.not. mirror .or. k < k_mirror) then
            terms(kp, term_div) = 0
            terms(kp, term_ax) = 0
            terms(kp, term_ay) = 0
          end if
          cycle
        end if
        call image_terms(table, nearest, period, support2, x_ij, y_ij, &
          uij, vij, pi_i + q(j, col_p_rho2), nu_s * (inv_rho_i + q(j, col_inv_rho)), d, pa, &
          pb, gx, gy)
        if (keep_geometry) then
          terms(kp, term_geo_x) = gx
          terms(kp, term_geo_y) = gy
        end if
        if (gradient) then
          sum_cx = sum_cx + q(j, col_volume) * gx
          sum_cy = sum_cy + q(j, col_volume) * gy
        end if
        sum_div = sum_div + q(j, col_weight) * d
        sum_ax = sum_ax - q(j, col_mass) * pa
        sum_ay = sum_ay - q(j, col_mass) * pb
        if (.not. mirror .or. k < k_mirror) then
          ! j's share (the mirror rule's virtual particles need none).
          terms(kp, term_div) = wi * d
          terms(kp, term_ax) = mi * pa
          terms(kp, term_ay) = mi * pb
        end if
      end do
    end associate
    div_i = sum_div
    ax_i = sum_ax
    ay_i = sum_ay
    cx_i = sum_cx
    cy_i = sum_cy
  end subroutine pair_pass

  !> The continuity rate of the fluid next to a body with the body's own
  !> velocity (at rest) in place of the wall rule's, Adami, Hu & Adams
  !> (2012, Sec. 2.3): the wall rule's velocity 2 v_body - v~ makes the
  !> no-slip of the viscous term; in the continuity equation it would make
  !> a divergence that the body does not have. Pass 1 added
  !> w_j (v_i - v_j) . x_ij F for each body particle j; this adds
  !> w_j v_j . x_ij F, leaving w_j v_i . x_ij F. The body particles are the
  !> last in every sorted list. (The flat walls keep the paper's rule, the
  !> virtual velocity in both terms: along a row-invariant flow it adds no
  !> divergence.)
  subroutine body_continuity(c, table, list, q, drho)
    type(case_t), intent(in) :: c
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), contiguous, intent(in) :: q(:, :)     !< the particles (fluid_rates)
    real(dp), intent(inout) :: drho(:)
    integer :: i, j, k, first_body
    real(dp) :: dx, dy, f, g, sum_div

    first_body = c%n_total - c%n_body + 1
    !$omp parallel do schedule(static) private(j, k, dx, dy, f, g, sum_div) &
    !$omp&   if (c%n_total >= parallel_min_particles)
    do i = 1, c%n_fluid
      sum_div = 0
      do k = list%start(i + 1) - 1, list%split(i), -1
        j = list%index(k)
        if (j < first_body) exit
        dx = minimum_image(q(i, col_x) - q(j, col_x), c%period)
        dy = q(i, col_y) - q(j, col_y)
        if (c%periodic_y) dy = minimum_image(dy, c%period_y)
        call table_force(table, dx * dx + dy * dy, f, g)
        sum_div = sum_div + q(j, col_weight) * (q(j, col_u) * dx + q(j, col_v) * dy) * f
      end do
      drho(i) = drho(i) + sum_div
    end do
    !$omp end parallel do
  end subroutine body_continuity

  !> The terms of one pair from its distance along x (to the nearest
  !> periodic image, x_ij) and y: D = v_ij . grad_i W_ij and A, B (pair_pass),
  !> from p_sum = P_i/rho_i^2 + P_j/rho_j^2 and visc = nu s (1/rho_i +
  !> 1/rho_j), since (mu_i + mu_j) / (rho_i rho_j) = nu (1/rho_i + 1/rho_j);
  !> and the pair geometry (gx, gy) = F x_ij. Over every periodic image
  !> within the support (docs/physics.md, "Periodic images"): those with
  !> |dx0 + m period| below the support's half-width at dy, all carrying
  !> j's state, so the sums over the images of F, F dx and G make the terms.
  !> With the nearest image only (nearest: the period is at least twice the
  !> support), the one-image expressions, which round differently.
  pure subroutine image_terms(table, nearest, period, support2, x_ij, dy, uij, vij, p_sum, &
      visc, d, pa, pb, gx, gy)
    type(kernel_table_t), intent(in) :: table
    logical, intent(in) :: nearest
    real(dp), intent(in) :: period, support2, x_ij, dy, uij, vij, p_sum, visc
    real(dp), intent(out) :: d, pa, pb, gx, gy
    real(dp) :: dx0, dx, f, g, sum_f, sum_fdx, sum_g, half_width2, half_width, inv_period
    real(dp) :: frac
    integer :: m, t

    dx0 = x_ij
    if (nearest) then
      call table_force(table, dx0 * dx0 + dy * dy, f, g)
      d = (uij * dx0 + vij * dy) * f
      pa = p_sum * f * dx0 - visc * g * uij
      pb = p_sum * f * dy - visc * g * vij
      gx = f * dx0
      gy = f * dy
      return
    end if
    sum_f = 0; sum_fdx = 0; sum_g = 0
    half_width2 = support2 - dy * dy
    if (half_width2 > 0) then
      half_width = sqrt(half_width2)
      inv_period = 1 / period
      do m = ceiling((-half_width - dx0) * inv_period), floor((half_width - dx0) * inv_period)
        dx = dx0 + m * period
        call table_interval(table, dx * dx + dy * dy, t, frac)
        f = table%force(1, t) + frac * table%force(2, t)
        sum_f = sum_f + f
        sum_fdx = sum_fdx + f * dx
        ! G's node and slope added to the sum one after the other: the
        ! numbers of the paper's cases, bit for bit, as they were first run.
        sum_g = sum_g + table%force(3, t) + frac * table%force(4, t)
      end do
    end if
    d = uij * sum_fdx + vij * dy * sum_f
    pa = p_sum * sum_fdx - visc * sum_g * uij
    pb = p_sum * dy * sum_f - visc * sum_g * vij
    gx = sum_fdx
    gy = dy * sum_f
  end subroutine image_terms

  !> The continuity rate at the velocities v + dv, from the rate at v that
  !> fluid_rates gave (drho): the rate is linear in the velocities, so
  !>   drho_i(v + dv) = drho_i(v) + sum_j w_j dv_ij . F_ij x_ij
  !> with the pair geometry F x_ij that fluid_rates kept (docs/physics.md,
  !> "Time stepping"). dv is the fluid's, zeros for the virtual particles
  !> (n_total): they keep their velocities, and du_i - 0 = du_i exactly, so
  !> one expression serves every pair but the mirror rule's. share
  !> (list%n_pairs) and increment (n_fluid) are scratch.
  subroutine continuity_increment(c, list, du, dv, s, weight, terms, share, increment)
    type(case_t), intent(in) :: c
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: du(:), dv(:), weight(:)
    type(state_t), intent(inout) :: s          !< its drho is incremented
    real(dp), intent(in) :: terms(:, :)
    real(dp), intent(inout) :: share(:), increment(:)
    integer :: i, j, k, kp, nf
    real(dp) :: d, sum_d, beta
    logical :: mirror

    nf = c%n_fluid
    mirror = c%wall_rule_kind == wall_rule_mirror
    !$omp parallel do schedule(static) private(j, k, kp, d, sum_d, beta) &
    !$omp&   if (c%n_total >= parallel_min_particles)
    do i = 1, nf
      sum_d = 0
      do k = list%split(i), list%start(i + 1) - 1
        j = list%index(k)
        kp = k + list%upper_base(i) - list%split(i)
        if (mirror .and. j > nf) then
          beta = mirror_factor(c, s%y(i), s%y(j))
          d = beta * (du(i) * terms(kp, term_geo_x) + dv(i) * terms(kp, term_geo_y))
        else
          d = (du(i) - du(j)) * terms(kp, term_geo_x) + (dv(i) - dv(j)) * terms(kp, term_geo_y)
        end if
        sum_d = sum_d + weight(j) * d
        share(kp) = weight(i) * d
      end do
      increment(i) = sum_d
    end do
    !$omp end parallel do
    !$omp parallel do schedule(static) private(k, sum_d) &
    !$omp&   if (c%n_total >= parallel_min_particles)
    do j = 1, nf
      sum_d = increment(j)
      do k = list%start(j), list%split(j) - 1
        sum_d = sum_d + share(list%partner(k))
      end do
      if (c%continuity_form_kind == continuity_form_volume) sum_d = s%rho(j) * sum_d
      s%drho(j) = s%drho(j) + sum_d
    end do
    !$omp end parallel do
  end subroutine continuity_increment

  !> Sizes the particles' columns for n particles and the pair terms for at
  !> least n_pairs pairs, with room for 1/8 more, so that rebuilt lists
  !> rarely reallocate.
  subroutine size_pair_scratch(n, n_pairs, particles, terms)
    integer, intent(in) :: n, n_pairs
    real(dp), allocatable, intent(inout) :: particles(:, :), terms(:, :)
    if (.not. allocated(particles)) allocate (particles(n, n_columns))
    if (allocated(terms)) then
      if (size(terms, 1) >= n_pairs) return
      deallocate (terms)
    end if
    allocate (terms(n_pairs + n_pairs / 8, n_terms))
  end subroutine size_pair_scratch

  !> sum_j W_ij dx^2 over the infinite initial lattice, self included: the
  !> density summation's value on the lattice over rho0 (1 to within 1e-4).
  real(dp) function density_lattice_sum(kernel, h_factor) result(total)
    integer, intent(in) :: kernel
    real(dp), intent(in) :: h_factor
    integer :: i, j, reach
    real(dp) :: w(1)
    reach = ceiling(kernel_support(kernel) * h_factor) + 1
    total = 0
    do j = -reach, reach
      do i = -reach, reach
        call kernel_values(kernel, h_factor, [real(i * i + j * j, dp)], w)
        total = total + w(1)
      end do
    end do
  end function density_lattice_sum

  !> The density of the fluid particles from their arrangement (docs/physics.md,
  !> "Density re-initialisation"): the summation sum_j m_j W_ij, j = i and
  !> its images included, divided by its value on the initial lattice, so
  !> that the lattice has rho0 exactly. (Shepard's normalised form, sum m_j
  !> W_ij / sum V_j W_ij, keeps a drifted mean density; this does not.)
  subroutine summation_density(case, table, list, x, y, mass, new_rho)
    type(case_t), intent(in) :: case
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: x(:), y(:), mass(:)
    real(dp), intent(out) :: new_rho(:)
    integer :: i, j, k, m
    real(dp) :: w, dx0, dx, dy, sum_m

    !$omp parallel do schedule(static) private(j, k, m, w, dx0, dx, dy, sum_m) &
    !$omp&   if (case%n_total >= parallel_min_particles)
    do i = 1, case%n_fluid
      sum_m = mass(i) * table_value(table, 0.0_dp)
      ! The particle's own images (cancelling in the forces) count here.
      do m = 1, case%images
        sum_m = sum_m + 2 * mass(i) * table_value(table, (m * case%period)**2)
      end do
      do k = list%start(i), list%start(i + 1) - 1
        j = list%index(k)
        dx0 = minimum_image(x(i) - x(j), case%period)
        dy = y(i) - y(j)
        if (case%periodic_y) dy = minimum_image(dy, case%period_y)
        do m = -case%images, case%images
          dx = dx0 + m * case%period
          sum_m = sum_m + mass(j) * table_value(table, dx * dx + dy**2)
        end do
      end do
      new_rho(i) = sum_m * case%density_sum_scale
    end do
    !$omp end parallel do
  end subroutine summation_density

end module sph_equations
