!> Exact solution of start-up channel flow between parallel plates
!> (Morris, Fox & Zhu 1997, Eqs. 21-22, and its extension to oscillating
!> drives; docs/physics.md, "Exact solution" and "Oscillating drive"), fluid
!> at rest at t = 0, for a body force F(t) = F0 + F1 cos(w t) and wall
!> speeds u_b(t) = a0 + a1 cos(w t) (y = 0), u_t(t) = b0 + b1 cos(w t) (y = L).
!>
!> Steady drive (F1 = a1 = b1 = 0), the series of Morris:
!>   u(y, t) = F y (L - y) / (2 nu) + u_b + (u_t - u_b) y / L
!>             - sum_n b_n sin(n pi y / L) exp(-nu (n pi / L)^2 t),
!>   b_n = 4 F L^2 / (nu pi^3 n^3) [n odd] + 2 (u_b - u_t (-1)^n) / (n pi).
!> Oscillating drive: u = u_p + sum_n T_n sin(n pi y / L) exp(-lambda_n t),
!> u_p the periodic state in closed form (the steady profile, Womersley's
!> profile and the walls' Stokes layers), T_n what makes u = 0 in the fluid
!> at t = 0. The wall shear stress and the flow rate follow from the same.
module sph_exact
  use sph_kinds, only: dp
  implicit none
  private
  public :: drive_t, exact_velocity, velocity_errors, steady_reference_speed
  public :: periodic_reference_speed, exact_wall_shear, exact_flow_rate, reference_scales

  real(dp), parameter :: pi = 3.14159265358979323846_dp
  !> The series is cut where exp(-nu (n pi/L)^2 t) < exp(-decay_cut).
  real(dp), parameter :: decay_cut = 42.0_dp
  integer, parameter :: max_terms = 200000

  !> What drives the flow, and the channel.
  type :: drive_t
    real(dp) :: height = 0, nu = 0
    real(dp) :: f0 = 0, f1 = 0      !< body force, steady and amplitude [m/s^2]
    real(dp) :: a0 = 0, a1 = 0      !< bottom wall speed, steady and amplitude [m/s]
    real(dp) :: b0 = 0, b1 = 0      !< top wall speed, steady and amplitude [m/s]
    real(dp) :: omega = 0           !< angular frequency [1/s]
  end type drive_t

contains

  pure logical function oscillating(d)
    type(drive_t), intent(in) :: d
    oscillating = d%f1 /= 0 .or. d%a1 /= 0 .or. d%b1 /= 0
  end function oscillating

  !> u(y, t) for the points y (0 <= y <= L).
  pure subroutine exact_velocity(d, y, t, u)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: y(:)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: u(size(y))
    real(dp) :: k1, b, decay, sign_n
    integer :: n, n_terms, i

    if (t <= 0) then
      ! At rest inside; the walls keep their speeds.
      do i = 1, size(y)
        u(i) = 0
        if (y(i) <= 0) u(i) = d%a0 + d%a1
        if (y(i) >= d%height) u(i) = d%b0 + d%b1
      end do
      return
    end if
    if (oscillating(d)) then
      call periodic_velocity(d, y, t, u)
      k1 = pi / d%height
      do n = 1, terms_needed(d, t)
        u = u + transient_amplitude(d, n) * exp(-d%nu * (n * k1)**2 * t) * sin(n * k1 * y)
      end do
      return
    end if
    do i = 1, size(y)
      u(i) = d%f0 * y(i) * (d%height - y(i)) / (2 * d%nu) + d%a0 &
        + (d%b0 - d%a0) * y(i) / d%height
    end do
    k1 = pi / d%height
    n_terms = min(max_terms, ceiling(sqrt(decay_cut / (d%nu * t)) / k1) + 1)
    sign_n = 1
    do n = 1, n_terms
      sign_n = -sign_n                      ! (-1)^n
      b = 2 * (d%a0 - d%b0 * sign_n) / (n * pi)
      if (mod(n, 2) == 1) b = b + 4 * d%f0 * d%height**2 / (d%nu * pi**3 * n**3)
      decay = exp(-d%nu * (n * k1)**2 * t)
      u = u - b * decay * sin(n * k1 * y)
    end do
  end subroutine exact_velocity

  !> The periodic state u_p(y, t): the steady profile of F0, a0, b0, and
  !> Re[U(y) e^{i w t}] of the oscillating parts, k = (1 + i) sqrt(w / 2 nu):
  !>   force  U = F1 / (i w) (1 - cosh(k (y - L/2)) / cosh(k L / 2))
  !>   walls  U = a1 sinh(k (L - y)) / sinh(k L) + b1 sinh(k y) / sinh(k L)
  !> (the ratios in decaying exponentials, exact for any Womersley number).
  pure subroutine periodic_velocity(d, y, t, u)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: y(:), t
    real(dp), intent(out) :: u(:)
    complex(dp) :: k, phase
    integer :: i
    real(dp) :: L

    L = d%height
    k = wave_number(d)
    phase = exp(cmplx(0, d%omega * t, dp))
    do i = 1, size(y)
      u(i) = d%f0 * y(i) * (L - y(i)) / (2 * d%nu) + d%a0 + (d%b0 - d%a0) * y(i) / L &
        + real((d%f1 / cmplx(0, d%omega, dp) * (1 - cosh_ratio(k, y(i) - L / 2, L / 2)) &
        + d%a1 * sinh_ratio(k, L - y(i), L) + d%b1 * sinh_ratio(k, y(i), L)) * phase, dp)
    end do
  end subroutine periodic_velocity

  !> nu du_p/dy at y = 0 and y = L: the periodic state's wall shear (over rho).
  pure subroutine periodic_wall_shear(d, t, bottom, top)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: t
    real(dp), intent(out) :: bottom, top
    complex(dp) :: k, phase, force
    real(dp) :: L

    L = d%height
    bottom = d%nu * (d%f0 * L / (2 * d%nu) + (d%b0 - d%a0) / L)
    top = d%nu * (-d%f0 * L / (2 * d%nu) + (d%b0 - d%a0) / L)
    if (.not. oscillating(d)) return
    k = wave_number(d)
    phase = exp(cmplx(0, d%omega * t, dp))
    ! d/dy of the force profile is -k sinh(k (y - L/2)) / cosh(k L / 2).
    force = d%f1 / cmplx(0, d%omega, dp) * k * tanh_half(k, L)
    bottom = bottom + d%nu * real((force - d%a1 * k * cosh_sinh_ratio(k, L, L) &
      + d%b1 * k * cosh_sinh_ratio(k, 0.0_dp, L)) * phase, dp)
    top = top + d%nu * real((-force - d%a1 * k * cosh_sinh_ratio(k, 0.0_dp, L) &
      + d%b1 * k * cosh_sinh_ratio(k, L, L)) * phase, dp)
  end subroutine periodic_wall_shear

  !> The periodic state's flow rate, integral of u_p over the channel.
  pure real(dp) function periodic_flow_rate(d, t) result(q)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: t
    complex(dp) :: k
    real(dp) :: L

    L = d%height
    q = d%f0 * L**3 / (12 * d%nu) + (d%a0 + d%b0) * L / 2
    if (.not. oscillating(d)) return
    k = wave_number(d)
    q = q + real((d%f1 / cmplx(0, d%omega, dp) * (L - 2 / k * tanh_half(k, L)) &
      + (d%a1 + d%b1) * tanh_half(k, L) / k) * exp(cmplx(0, d%omega * t, dp)), dp)
  end function periodic_flow_rate

  !> k = (1 + i) sqrt(w / 2 nu) of the oscillating parts.
  pure complex(dp) function wave_number(d) result(k)
    type(drive_t), intent(in) :: d
    k = cmplx(1, 1, dp) * sqrt(d%omega / (2 * d%nu))
  end function wave_number

  !> cosh(k s) / cosh(k b) for |s| <= b, Re k > 0.
  pure complex(dp) function cosh_ratio(k, s, b) result(r)
    complex(dp), intent(in) :: k
    real(dp), intent(in) :: s, b
    r = (exp(k * (s - b)) + exp(-k * (s + b))) / (1 + exp(-2 * k * b))
  end function cosh_ratio

  !> sinh(k s) / sinh(k L) for 0 <= s <= L, Re k > 0.
  pure complex(dp) function sinh_ratio(k, s, L) result(r)
    complex(dp), intent(in) :: k
    real(dp), intent(in) :: s, L
    r = (exp(k * (s - L)) - exp(-k * (s + L))) / (1 - exp(-2 * k * L))
  end function sinh_ratio

  !> cosh(k s) / sinh(k L) for 0 <= s <= L, Re k > 0.
  pure complex(dp) function cosh_sinh_ratio(k, s, L) result(r)
    complex(dp), intent(in) :: k
    real(dp), intent(in) :: s, L
    r = (exp(k * (s - L)) + exp(-k * (s + L))) / (1 - exp(-2 * k * L))
  end function cosh_sinh_ratio

  !> tanh(k L / 2), Re k > 0.
  pure complex(dp) function tanh_half(k, L) result(r)
    complex(dp), intent(in) :: k
    real(dp), intent(in) :: L
    r = (1 - exp(-k * L)) / (1 + exp(-k * L))
  end function tanh_half

  !> T_n: u - u_p is the heat equation's solution that starts at -u_p(y, 0)
  !> in the fluid and vanishes on the walls (both take the walls' speeds).
  !> By mode, with lambda_n = nu (n pi / L)^2, the forcing of mode n is
  !>   g_n(t) = c1 F(t) - c2 u_b'(t) - c3 u_t'(t),
  !> c1 = 4 / (n pi) (n odd, else 0), c2 = 2 / (n pi), c3 = 2 (-1)^(n+1) / (n pi);
  !> its periodic part is G0 / lambda + A cos(w t) + B sin(w t), and the
  !> mode starts at w_n(0) = -(u_b(0) c2 + u_t(0) c3): T_n = w_n(0) - (G0 /
  !> lambda + A).
  pure real(dp) function transient_amplitude(d, n) result(t_n)
    type(drive_t), intent(in) :: d
    integer, intent(in) :: n
    real(dp) :: c1, c2, c3, lambda, g0, gc, gs, a

    c1 = 0
    if (mod(n, 2) == 1) c1 = 4 / (n * pi)
    c2 = 2 / (n * pi)
    c3 = 2 * (-1)**(n + 1) / (n * pi)
    lambda = d%nu * (n * pi / d%height)**2
    g0 = c1 * d%f0
    gc = c1 * d%f1
    gs = (c2 * d%a1 + c3 * d%b1) * d%omega   ! -c2 u_b' - c3 u_t', u' = -a1 w sin
    a = (lambda * gc - d%omega * gs) / (lambda**2 + d%omega**2)
    t_n = -((d%a0 + d%a1) * c2 + (d%b0 + d%b1) * c3) - (g0 / lambda + a)
  end function transient_amplitude

  !> The wall shear stress nu du/dy (over rho) at y = 0 and y = L, exact:
  !> the periodic (or steady) state's and each mode's T_n (n pi / L) e^{-lambda_n t}.
  pure subroutine exact_wall_shear(d, t, bottom, top)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: t
    real(dp), intent(out) :: bottom, top
    real(dp) :: k1, slope
    integer :: n

    call periodic_wall_shear(d, t, bottom, top)
    if (t <= 0) return
    k1 = pi / d%height
    do n = 1, terms_needed(d, t)
      slope = d%nu * mode_amplitude(d, n) * exp(-d%nu * (n * k1)**2 * t) * n * k1
      bottom = bottom + slope
      top = top + slope * (-1)**n
    end do
  end subroutine exact_wall_shear

  !> The flow rate per unit depth, integral of u over 0 <= y <= L, exact
  !> (0 at t = 0: the fluid at rest).
  pure real(dp) function exact_flow_rate(d, t) result(q)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: t
    real(dp) :: k1
    integer :: n

    q = 0
    if (t <= 0) return
    q = periodic_flow_rate(d, t)
    k1 = pi / d%height
    do n = 1, terms_needed(d, t), 2           ! the even modes integrate to 0
      q = q + mode_amplitude(d, n) * exp(-d%nu * (n * k1)**2 * t) * 2 / (n * k1)
    end do
  end function exact_flow_rate

  !> Modes past which exp(-lambda_n t) < exp(-decay_cut).
  pure integer function terms_needed(d, t) result(n_terms)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: t
    n_terms = min(max_terms, ceiling(sqrt(decay_cut / (d%nu * t)) * d%height / pi) + 1)
  end function terms_needed

  !> T_n of the steady drive (-b_n of Morris) or of the oscillating one.
  pure real(dp) function mode_amplitude(d, n) result(t_n)
    type(drive_t), intent(in) :: d
    integer, intent(in) :: n
    if (oscillating(d)) then
      t_n = transient_amplitude(d, n)
    else
      t_n = -2 * (d%a0 - d%b0 * (-1)**n) / (n * pi)
      if (mod(n, 2) == 1) t_n = t_n - 4 * d%f0 * d%height**2 / (d%nu * pi**3 * n**3)
    end if
  end function mode_amplitude

  !> The scales of the wall shear and flow-rate errors: the largest |nu du/dy|
  !> at either wall of the steady or periodic state (over one period, 128
  !> phases), at least nu v_ref / L; and v_ref L.
  pure subroutine reference_scales(d, v_ref, wall_shear, flow_rate)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: v_ref
    real(dp), intent(out) :: wall_shear, flow_rate
    real(dp) :: bottom, top
    integer :: phase

    wall_shear = d%nu * v_ref / d%height
    do phase = 0, merge(127, 0, oscillating(d))
      call periodic_wall_shear(d, 2 * pi / max(d%omega, tiny(1.0_dp)) * phase / 128, &
        bottom, top)
      wall_shear = max(wall_shear, abs(bottom), abs(top))
    end do
    flow_rate = v_ref * d%height
  end subroutine reference_scales

  !> Largest |u| of the steady profile over 0 <= y <= L: the V_ref of the
  !> error measures (docs/physics.md, "Error norms").
  pure real(dp) function steady_reference_speed(height, nu, body_force, &
      u_bottom, u_top) result(v_ref)
    real(dp), intent(in) :: height, nu, body_force, u_bottom, u_top
    real(dp) :: y_peak

    v_ref = max(abs(u_bottom), abs(u_top))
    if (body_force /= 0) then
      ! du/dy = F (L - 2 y) / (2 nu) + (u_t - u_b) / L = 0
      y_peak = height / 2 + nu * (u_top - u_bottom) / (body_force * height)
      if (y_peak > 0 .and. y_peak < height) v_ref = max(v_ref, abs( &
        body_force * y_peak * (height - y_peak) / (2 * nu) + u_bottom &
        + (u_top - u_bottom) * y_peak / height))
    end if
  end function steady_reference_speed

  !> With an oscillating drive: the largest |u| of the periodic state over
  !> the channel (401 points) and one period (128 phases), so that it does
  !> not depend on t_end.
  pure real(dp) function periodic_reference_speed(d) result(v_ref)
    type(drive_t), intent(in) :: d
    real(dp) :: y(401), u(401)
    integer :: i, phase

    y = [(d%height * i / 400.0_dp, i = 0, 400)]
    v_ref = 0
    do phase = 0, 127
      call periodic_velocity(d, y, 2 * pi / d%omega * phase / 128.0_dp, u)
      v_ref = max(v_ref, maxval(abs(u)))
    end do
  end function periodic_reference_speed

  !> Relative L2 (root mean square) and Linf errors of u against the exact
  !> solution at time t, both divided by v_ref (docs/physics.md, "Error norms").
  pure subroutine velocity_errors(d, v_ref, y, u, t, l2, linf)
    type(drive_t), intent(in) :: d
    real(dp), intent(in) :: v_ref
    real(dp), intent(in) :: y(:), u(:)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: l2, linf
    real(dp) :: u_exact(size(y))

    call exact_velocity(d, y, t, u_exact)
    l2 = sqrt(sum((u - u_exact)**2) / size(y)) / v_ref
    linf = maxval(abs(u - u_exact)) / v_ref
  end subroutine velocity_errors

end module sph_exact
