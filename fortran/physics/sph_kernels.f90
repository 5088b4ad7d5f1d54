!> Smoothing kernels W(r, h) in two dimensions, normalised so that W
!> integrates to one over the plane.
!>
!> The force loops need F(r) = (1/r) dW/dr, so that grad_i W_ij = x_ij F(r_ij)
!> with x_ij = x_i - x_j, and Morris's viscous factor G(r) = r^2 F / (r^2 +
!> eta^2). Both depend on r^2 alone, so the loops read them from a table in
!> r^2 (kernel_table_t) with linear interpolation: no square root and no
!> division per pair. The table has table_intervals steps over [0, support^2];
!> from r = 0.3 h out it matches the exact functions to 4e-8 of their peak
!> (a test holds it to 1e-7).
module sph_kernels
  use sph_kinds, only: dp
  use sph_settings, only: kernel_quintic, kernel_cubic, kernel_wendland
  implicit none
  private
  public :: kernel_name, kernel_support, default_h_factor
  public :: kernel_values, kernel_gradient_factors
  public :: kernel_table_t, build_kernel_table, table_intervals
  public :: table_value, table_force, table_interval

  ! The kernels, the choices of the setting kernel: kernel_quintic (Morris et
  ! al. 1997, support 3h), kernel_cubic (Monaghan & Lattanzio 1985, 2h),
  ! kernel_wendland (Wendland C2, 2h).

  real(dp), parameter :: pi = 3.14159265358979323846_dp

  !> Steps of the kernel table in r^2.
  integer, parameter :: table_intervals = 32768

  !> W, F and G at r^2 = k / inv_step, k = 0..table_intervals, with the
  !> slope to the next node: value(r2) = node(t) + (s - t) slope(t) for
  !> s = r2 inv_step, t = min(int(s), table_intervals). Beyond the support
  !> every node and slope is 0, so no test of r against the support is needed.
  type :: kernel_table_t
    real(dp) :: inv_step = 0
    !> The least r^2 with r2 inv_step >= table_intervals: from it on a
    !> lookup gives the last node (zeros), so a loop may skip the pair.
    real(dp) :: beyond_r2 = 0
    ! Of fixed shape (1.3 MB in all), so that the pair loop's lookups need
    ! no array descriptor: an address computed from t alone.
    real(dp) :: force(4, 0:table_intervals) = 0  !< F, slope, G, slope
    real(dp) :: value(2, 0:table_intervals) = 0  !< W, slope
  end type kernel_table_t

contains


  pure function kernel_name(kernel) result(name)
    integer, intent(in) :: kernel
    character(len=8) :: name
    select case (kernel)
    case (kernel_quintic)
      name = 'quintic'
    case (kernel_cubic)
      name = 'cubic'
    case (kernel_wendland)
      name = 'wendland'
    case default
      name = 'none'  ! (only the three kernels are passed here)
    end select
  end function kernel_name

  !> h / dx when h_factor = 0: 1.1 for the splines (the paper's, support 3.3 dx
  !> for the quintic), 2 for the Wendland C2, whose support 2h needs more
  !> than the splines' 1.1 dx to resolve the viscous term (docs/physics.md,
  !> "Kernels": Poiseuille flow at 20 x 40, L2 2.5 % at h = 1.1 dx, 0.12 %
  !> at 2 dx, as the quintic's at 1.1 dx).
  pure real(dp) function default_h_factor(kernel)
    integer, intent(in) :: kernel
    if (kernel == kernel_wendland) then
      default_h_factor = 2.0_dp
    else
      default_h_factor = 1.1_dp
    end if
  end function default_h_factor

  !> Support radius in units of h: W = 0 for r >= kernel_support * h.
  pure real(dp) function kernel_support(kernel)
    integer, intent(in) :: kernel
    if (kernel == kernel_quintic) then
      kernel_support = 3.0_dp
    else
      kernel_support = 2.0_dp
    end if
  end function kernel_support

  !> W(r) for the squared distances r2.
  pure subroutine kernel_values(kernel, h, r2, w)
    integer, intent(in) :: kernel
    real(dp), intent(in) :: h
    real(dp), intent(in) :: r2(:)
    real(dp), intent(out) :: w(:)
    real(dp) :: sigma, q, a, b, c
    integer :: k

    select case (kernel)
    case (kernel_quintic)
      sigma = 7.0_dp / (478.0_dp * pi * h * h)
      do k = 1, size(r2)
        q = sqrt(r2(k)) / h
        a = max(3.0_dp - q, 0.0_dp)
        b = max(2.0_dp - q, 0.0_dp)
        c = max(1.0_dp - q, 0.0_dp)
        w(k) = sigma * (a**5 - 6.0_dp * b**5 + 15.0_dp * c**5)
      end do
    case (kernel_cubic)
      sigma = 10.0_dp / (7.0_dp * pi * h * h)
      do k = 1, size(r2)
        q = sqrt(r2(k)) / h
        a = max(2.0_dp - q, 0.0_dp)
        c = max(1.0_dp - q, 0.0_dp)
        w(k) = 0.25_dp * sigma * (a**3 - 4.0_dp * c**3)
      end do
    case default
      sigma = 7.0_dp / (4.0_dp * pi * h * h)
      do k = 1, size(r2)
        q = sqrt(r2(k)) / h
        a = max(1.0_dp - 0.5_dp * q, 0.0_dp)
        w(k) = sigma * a**4 * (2.0_dp * q + 1.0_dp)
      end do
    end select
  end subroutine kernel_values

  !> F(r) = (1/r) dW/dr for the m squared distances r2 (all > 0). F <= 0.
  !> Explicit-shape and branch-free (max instead of if): the loops vectorise.
  pure subroutine kernel_gradient_factors(kernel, h, m, r2, f)
    integer, intent(in) :: kernel
    real(dp), intent(in) :: h
    integer, intent(in) :: m
    real(dp), intent(in) :: r2(m)
    real(dp), intent(out) :: f(m)
    real(dp) :: scale, inv_h, r, q, a, b, c
    integer :: k

    inv_h = 1.0_dp / h
    select case (kernel)
    case (kernel_quintic)
      ! dW/dq = -5 sigma [(3-q)^4 - 6 (2-q)^4 + 15 (1-q)^4], dW/dr = dW/dq / h
      scale = -5.0_dp * 7.0_dp / (478.0_dp * pi * h**3)
      do k = 1, m
        r = sqrt(r2(k))
        q = r * inv_h
        a = max(3.0_dp - q, 0.0_dp)
        b = max(2.0_dp - q, 0.0_dp)
        c = max(1.0_dp - q, 0.0_dp)
        a = a * a; b = b * b; c = c * c
        f(k) = scale * (a * a - 6.0_dp * b * b + 15.0_dp * c * c) / r
      end do
    case (kernel_cubic)
      ! dW/dq = sigma/4 [-3 (2-q)^2 + 12 (1-q)^2]
      scale = 0.25_dp * 10.0_dp / (7.0_dp * pi * h**3)
      do k = 1, m
        r = sqrt(r2(k))
        q = r * inv_h
        a = max(2.0_dp - q, 0.0_dp)
        c = max(1.0_dp - q, 0.0_dp)
        f(k) = scale * (12.0_dp * c * c - 3.0_dp * a * a) / r
      end do
    case default
      ! dW/dq = -5 sigma q (1 - q/2)^3, so F = -5 sigma (1 - q/2)^3 / h^2
      scale = -5.0_dp * 7.0_dp / (4.0_dp * pi * h**4)
      do k = 1, m
        q = sqrt(r2(k)) * inv_h
        a = max(1.0_dp - 0.5_dp * q, 0.0_dp)
        f(k) = scale * a * a * a
      end do
    end select
  end subroutine kernel_gradient_factors

  !> W at squared distance r2, from the table.
  pure real(dp) function table_value(table, r2) result(w)
    type(kernel_table_t), intent(in) :: table
    real(dp), intent(in) :: r2
    real(dp) :: frac
    integer :: t
    call table_interval(table, r2, t, frac)
    w = table%value(1, t) + frac * table%value(2, t)
  end function table_value

  !> F and G at squared distance r2, from the table.
  pure subroutine table_force(table, r2, f, g)
    type(kernel_table_t), intent(in) :: table
    real(dp), intent(in) :: r2
    real(dp), intent(out) :: f, g
    real(dp) :: frac
    integer :: t
    call table_interval(table, r2, t, frac)
    f = table%force(1, t) + frac * table%force(2, t)
    g = table%force(3, t) + frac * table%force(4, t)
  end subroutine table_force

  !> The node t below r2 and the fraction of the interval past it:
  !> value(r2) = node(t) + frac slope(t). Beyond the support, the last node
  !> (all zero).
  pure subroutine table_interval(table, r2, t, frac)
    type(kernel_table_t), intent(in) :: table
    real(dp), intent(in) :: r2
    integer, intent(out) :: t
    real(dp), intent(out) :: frac
    real(dp) :: s
    s = r2 * table%inv_step
    ! Clamped before the conversion: the pair loop may look up a pair far
    ! beyond the support (its separation left unwrapped, sph_equations),
    ! whose s would overflow the integer.
    t = max(0, int(min(s, real(table_intervals, dp))))
    frac = s - t
  end subroutine table_interval

  !> Tabulates W, F and G = r^2 F / (r^2 + eta2) for a kernel and h.
  pure subroutine build_kernel_table(kernel, h, eta2, table)
    integer, intent(in) :: kernel
    real(dp), intent(in) :: h, eta2
    type(kernel_table_t), intent(out) :: table
    integer, parameter :: n = table_intervals
    real(dp), allocatable :: r2(:), w(:), f(:), g(:)
    real(dp) :: step
    integer :: k

    allocate (r2(0:n), w(0:n), f(0:n), g(0:n))
    step = (kernel_support(kernel) * h)**2 / n
    table%inv_step = 1.0_dp / step
    do k = 0, n
      r2(k) = k * step
    end do
    ! F is finite at r = 0; take its value a hair away to avoid 0/0.
    r2(0) = 1.0e-6_dp * step
    call kernel_values(kernel, h, r2, w)
    call kernel_gradient_factors(kernel, h, n + 1, r2, f)
    f(n) = 0
    w(n) = 0
    g = r2 * f / (r2 + eta2)
    table%force(1, :) = f
    table%force(3, :) = g
    table%value(1, :) = w
    table%force(2, :n - 1) = f(1:) - f(:n - 1)
    table%force(4, :n - 1) = g(1:) - g(:n - 1)
    table%value(2, :n - 1) = w(1:) - w(:n - 1)
    table%force(2, n) = 0
    table%force(4, n) = 0
    table%value(2, n) = 0
    ! Rounded multiplication is monotonic: every r2 >= beyond_r2 looks up
    ! the last node; an r2 below it may too (adding exact zeros).
    table%beyond_r2 = n * step
    do while (table%beyond_r2 * table%inv_step < n)
      table%beyond_r2 = nearest(table%beyond_r2, 1.0_dp)
    end do
  end subroutine build_kernel_table

end module sph_kernels
