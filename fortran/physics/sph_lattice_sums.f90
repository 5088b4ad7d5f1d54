!> The operators of the method on the infinite initial lattice
!> (docs/physics.md, "Lattice sums"): Morris's viscous term on a quadratic
!> profile, and the density summation, each against its exact value. The
!> case derives its viscous correction and its density scale from them.
module sph_lattice_sums
  use sph_kinds, only: dp
  use sph_kernels, only: kernel_support, kernel_gradient_factors, kernel_values
  implicit none
  private
  public :: viscous_lattice_sum, density_lattice_sum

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

end module sph_lattice_sums
