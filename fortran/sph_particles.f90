!> Particle layout and the initial state (PHYSICS.md geometry convention):
!> fluid particles at ((i - 1/2) dx, (j - 1/2) dx), i = 1..nx, j = 1..ny,
!> stored first, row by row; then the virtual particles of the bottom wall at
!> y = -(k - 1/2) dx and of the top wall at y = L + (k - 1/2) dx, k = 1..layers,
!> in the same columns. Every particle has mass rho0 dx^2.
module sph_particles
  use sph_kinds, only: dp
  use sph_case, only: case_t
  implicit none
  private
  public :: fluid, bottom_wall, top_wall, initial_state, wall_speed

  integer, parameter :: fluid = 0
  integer, parameter :: bottom_wall = 1
  integer, parameter :: top_wall = 2

contains

  !> Fluid at rest at uniform density; virtual particles carry their wall's
  !> speed until the wall rule sets them. `jitter` displaces the fluid
  !> particles by up to jitter dx in each direction (a reproducible sequence).
  subroutine initial_state(case, x, y, u, v, rho, p, mass, kind)
    type(case_t), intent(in) :: case
    real(dp), intent(out) :: x(:), y(:), u(:), v(:), rho(:), p(:), mass(:)
    integer, intent(out) :: kind(:)
    integer :: i, j, k, n
    integer(8) :: random_state

    random_state = 88172645463325252_8 + case%seed
    n = 0
    do j = 1, case%ny
      do i = 1, case%nx
        n = n + 1
        x(n) = (i - 0.5_dp) * case%dx + case%jitter * case%dx * uniform_sym()
        y(n) = (j - 0.5_dp) * case%dx + case%jitter * case%dx * uniform_sym()
        x(n) = modulo(x(n), case%length)
        kind(n) = fluid
      end do
    end do
    do k = 1, case%layers
      do i = 1, case%nx
        n = n + 1
        x(n) = (i - 0.5_dp) * case%dx
        y(n) = -(k - 0.5_dp) * case%dx
        kind(n) = bottom_wall
      end do
    end do
    do k = 1, case%layers
      do i = 1, case%nx
        n = n + 1
        x(n) = (i - 0.5_dp) * case%dx
        y(n) = case%height + (k - 0.5_dp) * case%dx
        kind(n) = top_wall
      end do
    end do
    do n = 1, case%n_total
      u(n) = wall_speed(case, kind(n))
    end do
    v = 0
    rho = case%rho0
    p = 0
    mass = case%rho0 * case%dx**2

  contains

    !> Uniform in [-1, 1) from a xorshift64 generator (Marsaglia 2003).
    real(dp) function uniform_sym()
      random_state = ieor(random_state, ishft(random_state, 13))
      random_state = ieor(random_state, ishft(random_state, -7))
      random_state = ieor(random_state, ishft(random_state, 17))
      uniform_sym = 2.0_dp * (real(ishft(random_state, -11), dp) / 2.0_dp**53) - 1.0_dp
    end function uniform_sym

  end subroutine initial_state

  !> Speed along x of the wall a particle belongs to (0 for fluid).
  pure real(dp) function wall_speed(case, kind)
    type(case_t), intent(in) :: case
    integer, intent(in) :: kind
    select case (kind)
    case (bottom_wall)
      wall_speed = case%u_bottom
    case (top_wall)
      wall_speed = case%u_top
    case default
      wall_speed = 0
    end select
  end function wall_speed

end module sph_particles
