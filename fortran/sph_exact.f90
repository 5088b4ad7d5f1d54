!> Exact solution of start-up channel flow between parallel plates
!> (Morris, Fox & Zhu 1997, Eqs. 21-22; docs/physics.md, "Exact solution"), for any body force F
!> and wall speeds u_b (bottom, y = 0) and u_t (top, y = L), fluid at rest
!> at t = 0:
!>
!>   u(y, t) = F y (L - y) / (2 nu) + u_b + (u_t - u_b) y / L
!>             - sum_n b_n sin(n pi y / L) exp(-nu (n pi / L)^2 t),
!>   b_n = 4 F L^2 / (nu pi^3 n^3) [n odd] + 2 (u_b - u_t (-1)^n) / (n pi).
module sph_exact
  use sph_kinds, only: dp
  implicit none
  private
  public :: exact_velocity, steady_reference_speed, velocity_errors

  real(dp), parameter :: pi = 3.14159265358979323846_dp
  !> The series is cut where exp(-nu (n pi/L)^2 t) < exp(-decay_cut).
  real(dp), parameter :: decay_cut = 42.0_dp
  integer, parameter :: max_terms = 200000

contains

  !> u(y, t) for the points y (0 <= y <= L).
  pure subroutine exact_velocity(height, nu, body_force, u_bottom, u_top, y, t, u)
    real(dp), intent(in) :: height, nu, body_force, u_bottom, u_top
    real(dp), intent(in) :: y(:)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: u(size(y))
    real(dp) :: k1, b, decay, sign_n
    integer :: n, n_terms, i

    do i = 1, size(y)
      u(i) = body_force * y(i) * (height - y(i)) / (2 * nu) + u_bottom &
        + (u_top - u_bottom) * y(i) / height
    end do
    if (t <= 0) then
      ! At rest inside; the walls keep their speeds.
      where (y > 0 .and. y < height) u = 0
      return
    end if
    k1 = pi / height
    n_terms = min(max_terms, ceiling(sqrt(decay_cut / (nu * t)) / k1) + 1)
    sign_n = 1
    do n = 1, n_terms
      sign_n = -sign_n                      ! (-1)^n
      b = 2 * (u_bottom - u_top * sign_n) / (n * pi)
      if (mod(n, 2) == 1) b = b + 4 * body_force * height**2 / (nu * pi**3 * n**3)
      decay = exp(-nu * (n * k1)**2 * t)
      u = u - b * decay * sin(n * k1 * y)
    end do
  end subroutine exact_velocity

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

  !> Relative L2 (root mean square) and Linf errors of u against the exact
  !> solution at time t, both divided by v_ref (docs/physics.md, "Error norms").
  pure subroutine velocity_errors(height, nu, body_force, u_bottom, u_top, &
      v_ref, y, u, t, l2, linf)
    real(dp), intent(in) :: height, nu, body_force, u_bottom, u_top, v_ref
    real(dp), intent(in) :: y(:), u(:)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: l2, linf
    real(dp) :: u_exact(size(y))

    call exact_velocity(height, nu, body_force, u_bottom, u_top, y, t, u_exact)
    l2 = sqrt(sum((u - u_exact)**2) / size(y)) / v_ref
    linf = maxval(abs(u - u_exact)) / v_ref
  end subroutine velocity_errors

end module sph_exact
