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
  use sph_kernels, only: kernel_table_t, table_intervals, table_force, table_value, &
    kernel_support, kernel_gradient_factors, kernel_values
  use sph_neighbours, only: neighbour_list_t
  use sph_periodic, only: minimum_image
  use sph_walls, only: mirror_factor
  use sph_settings, only: wall_rule_mirror, continuity_form_volume
  implicit none
  private
  public :: fluid_rates, continuity_increment, concentration_gradient, summation_density
  public :: pressure_of_density
  public :: n_packed
  public :: viscous_lattice_sum, density_lattice_sum

  !> Columns of the per-step particle factors: P/rho^2, 1/rho, m/rho.
  integer, parameter :: n_packed = 3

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
  !> neighbours j > i: adds i's share and stores j's share in pair_terms
  !> (the terms are symmetric or antisymmetric in i and j). Pass 2, for each
  !> fluid j: adds the shares stored by its neighbours i < j, in list order.
  !> Every thread writes only its own particles and pairs, so the sums do
  !> not depend on the number of threads.
  !> packed (n_total, n_packed) and pair_terms (list%n_pairs, 5) are
  !> scratch; for the semi-implicit density and for shifting the pair
  !> geometry F x_ij (summed over the images) is kept in columns 4 and 5
  !> (continuity_increment, concentration_gradient).
  subroutine fluid_rates(case, table, list, body_force, x, y, u, v, rho, p, mass, kind, &
      drho, ax, ay, packed, pair_terms)
    type(case_t), intent(in) :: case
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: body_force   !< F at the time of the evaluation (sph_drive)
    real(dp), intent(in) :: x(:), y(:), u(:), v(:), rho(:), p(:), mass(:)
    integer, intent(in) :: kind(:)
    real(dp), intent(inout) :: drho(:), ax(:), ay(:)
    real(dp), intent(inout) :: packed(:, :)
    real(dp), intent(inout) :: pair_terms(:, :)
    integer :: i, j, k, n, n_pairs
    real(dp) :: sum_div, sum_ax, sum_ay
    logical :: geometry

    n = case%n_total
    n_pairs = size(pair_terms, 1)
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do j = 1, n
      packed(j, 1) = p(j) / rho(j)**2
      packed(j, 2) = 1.0_dp / rho(j)
      packed(j, 3) = mass(j) / rho(j)
    end do
    !$omp end parallel do

    geometry = case%semi_implicit_density .or. case%shift_particles
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do i = 1, case%n_fluid
      call pair_pass(case, table, table%inv_step, table%force, i, list%split(i), &
        list%start(i + 1) - 1, list%index, n, x, y, u, v, packed(:, 1), &
        packed(:, 2), mass, packed(:, 3), kind, n_pairs, &
        list%upper_base(i) - list%split(i), size(list%index), pair_terms(:, 1), &
        pair_terms(:, 2), pair_terms(:, 3), geometry, pair_terms(:, 4), pair_terms(:, 5), &
        drho(i), ax(i), ay(i))
    end do
    !$omp end parallel do

    !$omp parallel do schedule(static) private(k, sum_div, sum_ax, sum_ay) &
    !$omp&   if (n >= parallel_min_particles)
    do j = 1, case%n_fluid
      sum_div = drho(j); sum_ax = ax(j); sum_ay = ay(j)
      do k = list%start(j), list%split(j) - 1
        sum_div = sum_div + pair_terms(list%partner(k), 1)
        sum_ax = sum_ax + pair_terms(list%partner(k), 2)
        sum_ay = sum_ay + pair_terms(list%partner(k), 3)
      end do
      if (case%continuity_form_kind == continuity_form_volume) sum_div = rho(j) * sum_div
      drho(j) = sum_div
      ax(j) = sum_ax + body_force
      ay(j) = sum_ay
    end do
    !$omp end parallel do
  end subroutine fluid_rates

  !> Pass 1 for fluid particle i over the entries k_first..k_last of its
  !> list (all neighbours j > i). With D = v_ij . x_ij F,
  !> A = (P_i/rho_i^2 + P_j/rho_j^2) F dx - nu s (1/rho_i + 1/rho_j) G u_ij
  !> (B likewise along y): i gets (w_j D, -m_j A, -m_j B) and a fluid j gets
  !> (w_i D, m_i A, m_i B), with w = m ('mass') or m / rho ('volume').
  !> force is the kernel table (F, slope, G, slope; sph_kernels).
  subroutine pair_pass(case, table, inv_step, force, i, k_first, k_last, nbr, n, &
      x, y, u, v, p_rho2, inv_rho, mass, volume, kind, n_pairs, pair_offset, &
      n_entries, share_div, share_ax, share_ay, geometry, geo_x, geo_y, div_i, ax_i, ay_i)
    type(case_t), intent(in) :: case
    type(kernel_table_t), intent(in) :: table
    real(dp), intent(in) :: inv_step
    real(dp), intent(in) :: force(4, 0:table_intervals)
    integer, intent(in) :: i, k_first, k_last, n, n_pairs, n_entries
    integer, intent(in) :: pair_offset   !< pair number of entry k is k + pair_offset
    integer, intent(in) :: nbr(n_entries)
    real(dp), intent(in) :: x(n), y(n), u(n), v(n), p_rho2(n), inv_rho(n)
    real(dp), intent(in) :: mass(n), volume(n)
    integer, intent(in) :: kind(n)
    real(dp), intent(inout) :: share_div(n_pairs), share_ax(n_pairs)
    real(dp), intent(inout) :: share_ay(n_pairs)
    logical, intent(in) :: geometry    !< keep F x_ij of each pair in geo_x, geo_y
    real(dp), intent(inout) :: geo_x(n_pairs), geo_y(n_pairs)
    real(dp), intent(out) :: div_i, ax_i, ay_i
    real(dp) :: xi, yi, ui, vi, pi_i, inv_rho_i, mi, wi, period
    real(dp) :: nu_s, dx0, dx, dy, r2, s, frac, f, g, uij, vij, d, pa, pb, wj
    real(dp) :: p_sum, visc, d_m, pa_m, pb_m, beta
    real(dp) :: support2, inv_period, half_width, half_width2, sum_f, sum_fdx, sum_g
    integer :: j, k, t, k_wall, m, images, k_first_general
    logical :: volume_form

    xi = x(i); yi = y(i); ui = u(i); vi = v(i)
    pi_i = p_rho2(i); inv_rho_i = inv_rho(i); mi = mass(i)
    volume_form = case%continuity_form_kind == continuity_form_volume
    wi = merge(volume(i), mass(i), volume_form)
    period = case%period
    images = case%images
    inv_period = 1 / period
    support2 = case%cutoff**2
    nu_s = case%nu * case%viscous_scale
    k_wall = k_last + 1
    if (case%wall_rule_kind == wall_rule_mirror) then
      do k = k_last, k_first, -1
        if (nbr(k) <= case%n_fluid) exit
        k_wall = k
      end do
    end if

    div_i = 0; ax_i = 0; ay_i = 0
    if (images == 0 .and. .not. geometry) then
      ! The common case, the nearest image only and no pair geometry kept,
      ! in a loop of its own: the general loop below costs it a quarter more
      ! instructions (callgrind), a few per cent of the run.
      do k = k_first, k_wall - 1
        j = nbr(k)
        dx = minimum_image(xi - x(j), period)
        dy = yi - y(j)
        r2 = dx * dx + dy * dy
        ! F and G from the table (0 beyond the support).
        s = r2 * inv_step
        t = max(0, min(int(s), table_intervals))
        frac = s - t
        f = force(1, t) + frac * force(2, t)
        g = force(3, t) + frac * force(4, t)
        call one_pair(dx, dy, ui - u(j), vi - v(j), f, pi_i + p_rho2(j), &
          nu_s * (inv_rho_i + inv_rho(j)) * g, d, pa, pb)
        wj = merge(volume(j), mass(j), volume_form)
        div_i = div_i + wj * d
        ax_i = ax_i - mass(j) * pa
        ay_i = ay_i - mass(j) * pb
        share_div(k + pair_offset) = wi * d
        share_ax(k + pair_offset) = mi * pa
        share_ay(k + pair_offset) = mi * pb
      end do
      k_first_general = k_wall
    else
      k_first_general = k_first
    end if
    do k = k_first_general, k_wall - 1
      j = nbr(k)
      dx0 = minimum_image(xi - x(j), period)
      dy = yi - y(j)
      uij = ui - u(j)
      vij = vi - v(j)
      p_sum = pi_i + p_rho2(j)
      visc = nu_s * (inv_rho_i + inv_rho(j))
      if (images == 0) then
        ! The nearest image only: the period is at least twice the support.
        dx = dx0
        r2 = dx * dx + dy * dy
        ! F and G from the table (0 beyond the support).
        s = r2 * inv_step
        t = max(0, min(int(s), table_intervals))
        frac = s - t
        f = force(1, t) + frac * force(2, t)
        g = force(3, t) + frac * force(4, t)
        call one_pair(dx, dy, uij, vij, f, p_sum, visc * g, d, pa, pb)
        if (geometry) then
          geo_x(k + pair_offset) = f * dx
          geo_y(k + pair_offset) = f * dy
        end if
      else
        ! Every periodic image within the support (docs/physics.md,
        ! "Periodic images"): those with |dx0 + m period| below the support's
        ! half-width at dy. They all carry j's state, so the sums over the
        ! images of F, F dx and G make the pair's terms (one_pair's, summed).
        sum_f = 0; sum_fdx = 0; sum_g = 0
        half_width2 = support2 - dy * dy
        if (half_width2 > 0) then
          half_width = sqrt(half_width2)
          do m = ceiling((-half_width - dx0) * inv_period), &
              floor((half_width - dx0) * inv_period)
            dx = dx0 + m * period
            s = (dx * dx + dy * dy) * inv_step
            t = max(0, min(int(s), table_intervals))
            frac = s - t
            f = force(1, t) + frac * force(2, t)
            sum_f = sum_f + f
            sum_fdx = sum_fdx + f * dx
            sum_g = sum_g + force(3, t) + frac * force(4, t)
          end do
        end if
        d = uij * sum_fdx + vij * dy * sum_f
        pa = p_sum * sum_fdx - visc * sum_g * uij
        pb = p_sum * dy * sum_f - visc * sum_g * vij
        if (geometry) then
          geo_x(k + pair_offset) = sum_fdx
          geo_y(k + pair_offset) = dy * sum_f
        end if
      end if
      wj = merge(volume(j), mass(j), volume_form)
      div_i = div_i + wj * d
      ax_i = ax_i - mass(j) * pa
      ay_i = ay_i - mass(j) * pb
      share_div(k + pair_offset) = wi * d
      share_ax(k + pair_offset) = mi * pa
      share_ay(k + pair_offset) = mi * pb
    end do

    ! Virtual particles with Morris's mirror rule: v_ij = beta (v_i - v_wall).
    do k = k_wall, k_last
      j = nbr(k)
      beta = mirror_factor(case, yi, y(j), kind(j))
      dx0 = minimum_image(xi - x(j), period)
      dy = yi - y(j)
      uij = beta * (ui - u(j))
      vij = beta * (vi - v(j))
      p_sum = pi_i + p_rho2(j)
      visc = nu_s * (inv_rho_i + inv_rho(j))
      d = 0; pa = 0; pb = 0
      sum_fdx = 0; sum_f = 0
      do m = -images, images
        dx = dx0 + m * period
        call table_force(table, dx * dx + dy * dy, f, g)
        call one_pair(dx, dy, uij, vij, f, p_sum, visc * g, d_m, pa_m, pb_m)
        d = d + d_m; pa = pa + pa_m; pb = pb + pb_m
        sum_fdx = sum_fdx + f * dx; sum_f = sum_f + f
      end do
      if (geometry) then
        geo_x(k + pair_offset) = sum_fdx
        geo_y(k + pair_offset) = dy * sum_f
      end if
      div_i = div_i + merge(volume(j), mass(j), volume_form) * d
      ax_i = ax_i - mass(j) * pa
      ay_i = ay_i - mass(j) * pb
    end do
  end subroutine pair_pass

  !> The continuity rate at the velocities v + dv, from the rate at v that
  !> fluid_rates gave (drho): the rate is linear in the velocities, so
  !>   drho_i(v + dv) = drho_i(v) + sum_j w_j dv_ij . F_ij x_ij
  !> with the pair geometry F x_ij fluid_rates kept in pair_terms(:, 4:5)
  !> (docs/physics.md, "Time stepping"). dv is given for the fluid; the
  !> virtual particles keep their velocities. share (list%n_pairs) is scratch.
  subroutine continuity_increment(case, list, du, dv, y, kind, rho, weight, pair_terms, &
      share, increment, drho)
    type(case_t), intent(in) :: case
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: du(:), dv(:), y(:), rho(:), weight(:)
    integer, intent(in) :: kind(:)
    real(dp), intent(in) :: pair_terms(:, :)
    real(dp), intent(inout) :: share(:), increment(:)
    real(dp), intent(inout) :: drho(:)
    integer :: i, j, k, kp, nf
    real(dp) :: d, sum_d, beta

    nf = case%n_fluid
    !$omp parallel do schedule(static) private(j, k, kp, d, sum_d, beta) &
    !$omp&   if (case%n_total >= parallel_min_particles)
    do i = 1, nf
      sum_d = 0
      do k = list%split(i), list%start(i + 1) - 1
        j = list%index(k)
        kp = k + list%upper_base(i) - list%split(i)
        if (j <= nf) then
          d = (du(i) - du(j)) * pair_terms(kp, 4) + (dv(i) - dv(j)) * pair_terms(kp, 5)
        else if (case%wall_rule_kind == wall_rule_mirror) then
          beta = mirror_factor(case, y(i), y(j), kind(j))
          d = beta * (du(i) * pair_terms(kp, 4) + dv(i) * pair_terms(kp, 5))
        else
          d = du(i) * pair_terms(kp, 4) + dv(i) * pair_terms(kp, 5)
        end if
        sum_d = sum_d + weight(j) * d
        share(kp) = weight(i) * d
      end do
      increment(i) = sum_d
    end do
    !$omp end parallel do
    !$omp parallel do schedule(static) private(k, sum_d) &
    !$omp&   if (case%n_total >= parallel_min_particles)
    do j = 1, nf
      sum_d = increment(j)
      do k = list%start(j), list%split(j) - 1
        sum_d = sum_d + share(list%partner(k))
      end do
      if (case%continuity_form_kind == continuity_form_volume) sum_d = rho(j) * sum_d
      drho(j) = drho(j) + sum_d
    end do
    !$omp end parallel do
  end subroutine continuity_increment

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
  subroutine summation_density(case, table, list, x, y, rho, mass, new_rho)
    type(case_t), intent(in) :: case
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: x(:), y(:), rho(:), mass(:)
    real(dp), intent(out) :: new_rho(:)
    integer :: i, j, k, m
    real(dp) :: w, dx0, dx, sum_m

    !$omp parallel do schedule(static) private(j, k, m, w, dx0, dx, sum_m) &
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
        do m = -case%images, case%images
          dx = dx0 + m * case%period
          sum_m = sum_m + mass(j) * table_value(table, dx * dx + (y(i) - y(j))**2)
        end do
      end do
      new_rho(i) = sum_m * case%density_sum_scale
    end do
    !$omp end parallel do
  end subroutine summation_density

  !> The concentration gradient grad C_i = sum_j V_j grad_i W_ij of the fluid
  !> particles (docs/physics.md, "Particle shifting"), virtual particles
  !> included, from the pair geometry F x_ij fluid_rates kept.
  subroutine concentration_gradient(case, list, volume, pair_terms, gx, gy)
    type(case_t), intent(in) :: case
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: volume(:), pair_terms(:, :)
    real(dp), intent(out) :: gx(:), gy(:)
    integer :: i, j, k, kp
    real(dp) :: sx, sy

    !$omp parallel do schedule(static) private(j, k, kp, sx, sy) &
    !$omp&   if (case%n_total >= parallel_min_particles)
    do i = 1, case%n_fluid
      sx = 0; sy = 0
      do k = list%split(i), list%start(i + 1) - 1
        j = list%index(k)
        kp = k + list%upper_base(i) - list%split(i)
        sx = sx + volume(j) * pair_terms(kp, 4)
        sy = sy + volume(j) * pair_terms(kp, 5)
      end do
      ! The pair (j, i) holds F x_ji = -F x_ij.
      do k = list%start(i), list%split(i) - 1
        j = list%index(k)
        sx = sx - volume(j) * pair_terms(list%partner(k), 4)
        sy = sy - volume(j) * pair_terms(list%partner(k), 5)
      end do
      gx(i) = sx
      gy(i) = sy
    end do
    !$omp end parallel do
  end subroutine concentration_gradient

  !> The terms of one pair (pair_pass): D = v_ij . grad_i W_ij and A, B,
  !> from p_sum = P_i/rho_i^2 + P_j/rho_j^2 and
  !> visc = nu s (1/rho_i + 1/rho_j) G, since
  !> (mu_i + mu_j) / (rho_i rho_j) = nu (1/rho_i + 1/rho_j).
  pure subroutine one_pair(dx, dy, uij, vij, f, p_sum, visc, d, pa, pb)
    real(dp), intent(in) :: dx, dy, uij, vij, f, p_sum, visc
    real(dp), intent(out) :: d, pa, pb
    d = (uij * dx + vij * dy) * f
    pa = p_sum * f * dx - visc * uij
    pb = p_sum * f * dy - visc * vij
  end subroutine one_pair

end module sph_equations
