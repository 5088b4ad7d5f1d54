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
  use sph_kernels, only: kernel_table_t, table_force, table_interval
  use sph_particles, only: state_t
  use sph_solids, only: solid_t, body, velocity_at
  use sph_neighbours, only: neighbour_list_t
  use sph_periodic, only: periodic_box_t, wrapping_t, separation, wrapping_near
  use sph_pair_scratch, only: pair_scratch_t, tabulate_images, col_x, col_y, col_u, col_v, &
    col_p_rho2, col_inv_rho, col_mass, col_weight, col_volume, col_u_div, col_v_div, &
    term_div, term_ax, term_ay, term_geo_x, term_geo_y, contact_beta, contact_fx, contact_fy, &
    contact_moment
  use sph_walls, only: mirror_factor
  use sph_settings, only: wall_rule_mirror, continuity_form_volume
  implicit none
  private
  public :: fluid_rates, pressure_of_density

  !> One pair (i, j): what its terms are made of (its separation x_ij to
  !> the nearest image, its velocity differences in the viscous term and in
  !> the continuity term, p_sum = P_i/rho_i^2 + P_j/rho_j^2 and visc = nu s
  !> (1/rho_i + 1/rho_j), since (mu_i + mu_j) / (rho_i rho_j) = nu (1/rho_i
  !> + 1/rho_j)), and the terms (nearest_terms, image_terms): the continuity
  !> term d = v_ij . x_ij F, the accelerations' a and b (inner_pairs) and the
  !> geometry F x_ij (gx, gy).
  type :: pair_t
    real(dp) :: x = 0, y = 0, u = 0, v = 0, cu = 0, cv = 0, p_sum = 0, visc = 0
    real(dp) :: d = 0, a = 0, b = 0, gx = 0, gy = 0
  end type pair_t

contains

  !> Equation of state P = c^2 (rho - rho0).
  pure elemental real(dp) function pressure_of_density(rho, rho0, c) result(p)
    real(dp), intent(in) :: rho, rho0, c
    p = c * c * (rho - rho0)
  end function pressure_of_density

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
  !> with shifting the two passes also sum from them the concentration
  !> gradient of the fluid, solid particles included (own_gradient,
  !> partners_gradient; docs/physics.md, "Particle shifting").
  subroutine fluid_rates(c, box, table, list, body_force, s, scratch)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: body_force
    type(state_t), intent(inout) :: s        !< its rates drho, ax, ay are set
    type(pair_scratch_t), intent(inout) :: scratch
    integer :: i, j, k, n, nf
    real(dp) :: sums(3), sum_div, sum_ax, sum_ay
    logical :: volume_form
    type(wrapping_t) :: wrap

    n = size(s%x)
    nf = s%n_fluid
    volume_form = c%continuity_form_kind == continuity_form_volume
    call fill_columns(box, s, volume_form, scratch%q)
    if (box%images > 0) call tabulate_images(box, table, list, scratch)

    !$omp parallel do schedule(static) private(sums, wrap) if (n >= parallel_min_particles)
    do i = 1, nf
      wrap = wrapping_near(box, s%x(i), s%y(i), c%cutoff)
      call inner_pairs(c, box, wrap, table, list, i, scratch%q, scratch%inner, &
        scratch%inner_images, sums)
      call contact_pairs(c, box, wrap, table, list, i, s%owner, s%solids, scratch%q, &
        scratch%contact, scratch%contact_images, scratch%keep_forces, sums)
      s%drho(i) = sums(1); s%ax(i) = sums(2); s%ay(i) = sums(3)
      ! (While i's pairs' geometry is in the cache.)
      if (c%shift_particles) call own_gradient(list, i, scratch%q, scratch%inner, &
        scratch%contact, scratch%grad_cx, scratch%grad_cy)
    end do
    !$omp end parallel do

    !$omp parallel do schedule(static) private(k, sum_div, sum_ax, sum_ay) &
    !$omp&   if (n >= parallel_min_particles)
    do j = 1, nf
      sum_div = s%drho(j); sum_ax = s%ax(j); sum_ay = s%ay(j)
      associate (inner => scratch%inner, rows => list%inner)
        do k = rows%start(j), list%split(j) - 1
          sum_div = sum_div + inner(list%partner(k), term_div)
          sum_ax = sum_ax + inner(list%partner(k), term_ax)
          sum_ay = sum_ay + inner(list%partner(k), term_ay)
        end do
      end associate
      if (volume_form) sum_div = s%rho(j) * sum_div
      s%drho(j) = sum_div
      s%ax(j) = sum_ax + body_force
      s%ay(j) = sum_ay
      if (c%shift_particles) call partners_gradient(list, j, scratch%q, scratch%inner, &
        scratch%grad_cx, scratch%grad_cy)
    end do
    !$omp end parallel do
  end subroutine fluid_rates

  !> The concentration gradient grad C_i = sum_j V_j grad_i W_ij of fluid
  !> particle i over its fluid and solid neighbours, from the pair geometry
  !> F x_ij the pass kept (shifting): own_gradient, in pass 1, over its own
  !> pairs (i, j > i) and its contact pairs; partners_gradient, in pass 2,
  !> the pairs (j, i) its neighbours j < i keep (F x_ji = -F x_ij).
  subroutine own_gradient(list, i, q, inner, contact, grad_cx, grad_cy)
    type(neighbour_list_t), intent(in) :: list
    integer, intent(in) :: i
    real(dp), contiguous, intent(in) :: q(:, :), inner(:, :), contact(:, :)
    real(dp), intent(inout) :: grad_cx(:), grad_cy(:)
    real(dp) :: sum_cx, sum_cy
    integer :: k, kp
    sum_cx = 0; sum_cy = 0
    associate (rows => list%inner, solids => list%contact)
      do k = list%split(i), rows%start(i + 1) - 1
        kp = k + list%upper_base(i) - list%split(i)
        sum_cx = sum_cx + q(rows%index(k), col_volume) * inner(kp, term_geo_x)
        sum_cy = sum_cy + q(rows%index(k), col_volume) * inner(kp, term_geo_y)
      end do
      do k = solids%start(i), solids%start(i + 1) - 1
        sum_cx = sum_cx + q(solids%index(k), col_volume) * contact(k, 1)
        sum_cy = sum_cy + q(solids%index(k), col_volume) * contact(k, 2)
      end do
    end associate
    grad_cx(i) = sum_cx
    grad_cy(i) = sum_cy
  end subroutine own_gradient

  subroutine partners_gradient(list, i, q, inner, grad_cx, grad_cy)
    type(neighbour_list_t), intent(in) :: list
    integer, intent(in) :: i
    real(dp), contiguous, intent(in) :: q(:, :), inner(:, :)
    real(dp), intent(inout) :: grad_cx(:), grad_cy(:)
    real(dp) :: sum_cx, sum_cy
    integer :: k
    sum_cx = grad_cx(i); sum_cy = grad_cy(i)
    associate (rows => list%inner)
      do k = rows%start(i), list%split(i) - 1
        sum_cx = sum_cx - q(rows%index(k), col_volume) * inner(list%partner(k), term_geo_x)
        sum_cy = sum_cy - q(rows%index(k), col_volume) * inner(list%partner(k), term_geo_y)
      end do
    end associate
    grad_cx(i) = sum_cx
    grad_cy(i) = sum_cy
  end subroutine partners_gradient

  !> The particles' columns (col_*) from the state (the continuity velocity
  !> of the solid particles only: the fluid's is its velocity, which the
  !> pair loops read).
  subroutine fill_columns(box, s, volume_form, q)
    type(periodic_box_t), intent(in) :: box
    type(state_t), intent(in) :: s
    logical, intent(in) :: volume_form
    real(dp), contiguous, intent(inout) :: q(:, :)
    integer :: j

    !$omp parallel if (size(s%x) >= parallel_min_particles)
    !$omp do schedule(static)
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
    end do
    !$omp end do nowait
    !$omp do schedule(static)
    do j = s%n_fluid + 1, size(s%x)
      associate (solid => s%solids(s%owner(j)))
        q(j, col_u_div) = s%u(j)
        q(j, col_v_div) = s%v(j)
        if (solid%kind == body) call velocity_at(solid, box, s%x(j), s%y(j), &
          q(j, col_u_div), q(j, col_v_div))
      end associate
    end do
    !$omp end do nowait
    !$omp end parallel
  end subroutine fill_columns

  !> Pass 1 of fluid particle i over its fluid neighbours j > i. With
  !> D = v_ij . x_ij F,
  !> A = (P_i/rho_i^2 + P_j/rho_j^2) F dx - nu s (1/rho_i + 1/rho_j) G u_ij
  !> (B likewise along y), each over the periodic images of j
  !> (nearest_terms, image_terms): i gets (w_j D, -m_j A, -m_j B) and j gets
  !> (w_i D, m_i A, m_i B), with w = m ('mass') or m / rho ('volume'), kept
  !> in terms by pair number (with the geometry F x_ij where the
  !> semi-implicit density or shifting needs it). sums: i's continuity rate
  !> and accelerations from these pairs.
  subroutine inner_pairs(c, box, wrap, table, list, i, q, terms, images, sums)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(wrapping_t), intent(in) :: wrap   !< i's (wrapping_near)
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    integer, intent(in) :: i
    real(dp), contiguous, intent(in) :: q(:, :)          !< the particles (fluid_rates)
    real(dp), contiguous, intent(inout) :: terms(:, :)   !< the inner pairs' terms
    real(dp), contiguous, intent(in) :: images(:, :)     !< their image sums (tabulate_images)
    real(dp), intent(out) :: sums(3)
    real(dp) :: xi, yi, ui, vi, pi_i, inv_rho_i, mi, wi, nu_s, x_ij, y_ij, f, g
    real(dp) :: sum_div, sum_ax, sum_ay, beyond_r2
    type(pair_t) :: p
    logical :: keep_geometry, one_image
    integer :: j, k, kp, k_first

    xi = q(i, col_x); yi = q(i, col_y); ui = q(i, col_u); vi = q(i, col_v)
    pi_i = q(i, col_p_rho2); inv_rho_i = q(i, col_inv_rho); mi = q(i, col_mass)
    wi = q(i, col_weight)
    ! The case's numbers as locals (else read again at every pair).
    nu_s = c%nu * c%viscous_scale
    keep_geometry = c%semi_implicit_density .or. c%shift_particles
    one_image = box%images == 0
    beyond_r2 = table%beyond_r2
    k_first = list%split(i)
    ! The sums in locals (sums may be the caller's array, which the stores
    ! into terms could alias: they would go through memory).
    sum_div = 0; sum_ax = 0; sum_ay = 0
    associate (nbr => list%inner%index)
      do k = k_first, list%inner%start(i + 1) - 1
        j = nbr(k)
        kp = k + list%upper_base(i) - k_first     ! the pair's number
        call separation(box, wrap, xi, yi, q(j, col_x), q(j, col_y), x_ij, y_ij)
        if (x_ij * x_ij + y_ij * y_ij >= beyond_r2) then
          ! A pair in the list's skin, beyond the support: the table's last
          ! node, where F = G = 0, so every term is an exact zero and adds
          ! nothing to any sum (nor do its further images, which lie
          ! farther). Stored as zeros, without the lookups.
          terms(kp, term_div) = 0
          terms(kp, term_ax) = 0
          terms(kp, term_ay) = 0
          if (keep_geometry) then
            terms(kp, term_geo_x) = 0
            terms(kp, term_geo_y) = 0
          end if
          cycle
        end if
        p%x = x_ij; p%y = y_ij
        p%u = ui - q(j, col_u); p%v = vi - q(j, col_v); p%cu = p%u; p%cv = p%v
        p%p_sum = pi_i + q(j, col_p_rho2)
        p%visc = nu_s * (inv_rho_i + q(j, col_inv_rho))
        if (one_image) then
          call table_force(table, x_ij * x_ij + y_ij * y_ij, f, g)
          call nearest_terms(f, g, p)
        else
          call image_terms(images(kp, 1), images(kp, 2), images(kp, 3), p)
        end if
        if (keep_geometry) then
          terms(kp, term_geo_x) = p%gx
          terms(kp, term_geo_y) = p%gy
        end if
        sum_div = sum_div + q(j, col_weight) * p%d
        sum_ax = sum_ax - q(j, col_mass) * p%a
        sum_ay = sum_ay - q(j, col_mass) * p%b
        ! j's share.
        terms(kp, term_div) = wi * p%d
        terms(kp, term_ax) = mi * p%a
        terms(kp, term_ay) = mi * p%b
      end do
    end associate
    sums = [sum_div, sum_ax, sum_ay]
  end subroutine inner_pairs

  !> Pass 1 of fluid particle i over its solid neighbours b, continuing
  !> sums (inner_pairs): the same terms, with b's continuity velocity
  !> (col_u_div) in D and, under the mirror rule, v_ib = beta (v_i - v_wall)
  !> (the wall's particle carries v_wall). A solid particle takes no share
  !> of the rates; kept in geometry, by the pair's contact entry: with
  !> keep_forces, the force on it, m_i m_b (A, B), and its moment (the
  !> solids' forces and torques sum them, sph_solid_forces),
  !> the pair's geometry F x_ib where the semi-implicit density or shifting
  !> needs it, and beta under the mirror rule (the semi-implicit density's
  !> increment reuses it).
  subroutine contact_pairs(c, box, wrap, table, list, i, owner, solids, q, geometry, images, &
      keep_forces, sums)
    type(case_t), intent(in) :: c
    type(periodic_box_t), intent(in) :: box
    type(wrapping_t), intent(in) :: wrap   !< i's (wrapping_near)
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    integer, intent(in) :: i
    integer, intent(in) :: owner(:)                       !< the particles' owners
    type(solid_t), intent(in) :: solids(:)                !< the state's solids
    real(dp), contiguous, intent(in) :: q(:, :)           !< the particles (fluid_rates)
    real(dp), contiguous, intent(inout) :: geometry(:, :) !< F x_ib of each contact pair
    real(dp), contiguous, intent(in) :: images(:, :)      !< their image sums (tabulate_images)
    logical, intent(in) :: keep_forces                    !< keep each pair's force on b
    real(dp), intent(inout) :: sums(3)
    real(dp) :: xi, yi, ui, vi, pi_i, inv_rho_i, mi, nu_s, x_ib, y_ib, beta, f, g
    real(dp) :: sum_div, sum_ax, sum_ay, beyond_r2
    type(pair_t) :: p
    logical :: keep_geometry, mirror
    integer :: b, k

    if (list%contact%start(i + 1) == list%contact%start(i)) return   ! (most particles)
    xi = q(i, col_x); yi = q(i, col_y); ui = q(i, col_u); vi = q(i, col_v)
    pi_i = q(i, col_p_rho2); inv_rho_i = q(i, col_inv_rho); mi = q(i, col_mass)
    nu_s = c%nu * c%viscous_scale
    keep_geometry = c%semi_implicit_density .or. c%shift_particles
    mirror = c%wall_rule_kind == wall_rule_mirror
    beyond_r2 = table%beyond_r2
    beta = 1
    sum_div = sums(1); sum_ax = sums(2); sum_ay = sums(3)
    do k = list%contact%start(i), list%contact%start(i + 1) - 1
      b = list%contact%index(k)
      call separation(box, wrap, xi, yi, q(b, col_x), q(b, col_y), x_ib, y_ib)
      if (x_ib * x_ib + y_ib * y_ib >= beyond_r2) then
        ! In the skin, beyond the support: exact zeros (inner_pairs).
        if (keep_forces) geometry(k, contact_fx:contact_moment) = 0
        if (keep_geometry) geometry(k, 1:contact_beta) = 0
        cycle
      end if
      if (mirror) then
        beta = mirror_factor(c, box, solids(owner(b)), xi, yi, q(b, col_x), q(b, col_y))
        geometry(k, contact_beta) = beta
      end if
      ! (beta = 1 but under the mirror rule: multiplying by 1 is exact.)
      p%x = x_ib; p%y = y_ib
      p%u = beta * (ui - q(b, col_u)); p%v = beta * (vi - q(b, col_v))
      p%cu = beta * (ui - q(b, col_u_div)); p%cv = beta * (vi - q(b, col_v_div))
      p%p_sum = pi_i + q(b, col_p_rho2)
      p%visc = nu_s * (inv_rho_i + q(b, col_inv_rho))
      if (box%images == 0) then
        call table_force(table, x_ib * x_ib + y_ib * y_ib, f, g)
        call nearest_terms(f, g, p)
      else
        call image_terms(images(k, 1), images(k, 2), images(k, 3), p)
      end if
      if (keep_geometry) then
        geometry(k, 1) = p%gx
        geometry(k, 2) = p%gy
      end if
      sum_div = sum_div + q(b, col_weight) * p%d
      sum_ax = sum_ax - q(b, col_mass) * p%a
      sum_ay = sum_ay - q(b, col_mass) * p%b
      if (keep_forces) then
        geometry(k, contact_fx) = mi * q(b, col_mass) * p%a
        geometry(k, contact_fy) = mi * q(b, col_mass) * p%b
        geometry(k, contact_moment) = 0.5_dp * (x_ib * geometry(k, contact_fy) &
          - y_ib * geometry(k, contact_fx))
      end if
    end do
    sums = [sum_div, sum_ax, sum_ay]
  end subroutine contact_pairs

  !> A pair's terms from F and G at its separation, where only the nearest
  !> image counts (the period at least twice the support).
  pure subroutine nearest_terms(f, g, p)
    real(dp), intent(in) :: f, g
    type(pair_t), intent(inout) :: p
    p%d = (p%cu * p%x + p%cv * p%y) * f
    p%a = p%p_sum * f * p%x - p%visc * g * p%u
    p%b = p%p_sum * f * p%y - p%visc * g * p%v
    p%gx = f * p%x
    p%gy = f * p%y
  end subroutine nearest_terms

  !> A pair's terms on the one-column lattice, from the sums over its
  !> periodic images, all carrying j's state (docs/physics.md, "Periodic
  !> images"), of F, F dx and G (tabulate_images). They round otherwise
  !> than nearest_terms, which the full lattice keeps.
  pure subroutine image_terms(sum_f, sum_fdx, sum_g, p)
    real(dp), intent(in) :: sum_f, sum_fdx, sum_g
    type(pair_t), intent(inout) :: p
    p%d = p%cu * sum_fdx + p%cv * p%y * sum_f
    p%a = p%p_sum * sum_fdx - p%visc * sum_g * p%u
    p%b = p%p_sum * p%y * sum_f - p%visc * sum_g * p%v
    p%gx = sum_fdx
    p%gy = p%y * sum_f
  end subroutine image_terms


end module sph_equations
