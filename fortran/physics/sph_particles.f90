!> Particle layout and the initial state (docs/physics.md, "Geometry"):
!> fluid particles at ((i - 1/2) dx, (j - 1/2) dx), i = 1..columns,
!> j = 1..ny, stored first, row by row; then the virtual particles of the
!> bottom wall at y = -(k - 1/2) dx and of the top wall at y = L + (k - 1/2) dx,
!> k = 1..layers, in the same columns; then the particles of the bodies,
!> body by body, row by row (sph_bodies: a lattice point inside a body
!> holds no fluid particle). Every particle has mass rho0 dx^2.
!> columns is nx, or 1 when the run steps one column for the whole lattice
!> (sph_reduction). With periodic_y there are no walls (layers = 0).
module sph_particles
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_periodic, only: wrap_periodic
  use sph_bodies, only: body_at
  implicit none
  private
  public :: fluid, bottom_wall, top_wall, body, state_t, initial_state, copy_state

  !> Particle kinds (also the `kind` field of the VTK output).
  integer, parameter :: fluid = 0
  integer, parameter :: bottom_wall = 1
  integer, parameter :: top_wall = 2
  integer, parameter :: body = 3          !< a particle of a cylinder (sph_bodies)

  real(dp), parameter :: pi = 3.14159265358979323846_dp

  !> Everything a step reads: all particles, fluid first, and the rates of
  !> the last evaluation (kdk carries them from one step to the next).
  type :: state_t
    integer :: step = 0
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), mass(:)
    real(dp), allocatable :: drho(:), ax(:), ay(:)
    integer, allocatable :: kind(:)
    integer, allocatable :: wraps(:)   !< periods crossed along x (sph_periodic)
    integer, allocatable :: wraps_y(:) !< periods crossed along y (periodic_y)
  end type state_t

contains

  !> Fluid at rest at uniform density; virtual particles carry their wall's
  !> speed until the wall rule sets them. `jitter` displaces the fluid
  !> particles by up to jitter dx in each direction (a reproducible sequence).
  subroutine initial_state(case, state)
    type(case_t), intent(in) :: case
    type(state_t), intent(out) :: state
    integer :: i, j, k, n, owner
    integer(8) :: random_state
    real(dp) :: depth
    integer, allocatable :: owner_of(:, :)     !< the body of each lattice point, 0 for none
    real(dp), allocatable :: depth_of(:, :)    !< how deep inside it

    associate (nt => case%n_total)
      allocate (state%x(nt), state%y(nt), state%u(nt), state%v(nt), state%rho(nt), &
        state%p(nt), state%mass(nt), state%drho(nt), state%ax(nt), state%ay(nt), &
        state%kind(nt), state%wraps(nt), state%wraps_y(nt))
    end associate
    state%drho = 0
    state%ax = 0
    state%ay = 0
    state%wraps = 0
    state%wraps_y = 0
    state%step = 0
    associate (x => state%x, y => state%y, u => state%u, v => state%v, &
        rho => state%rho, p => state%p, mass => state%mass, kind => state%kind)
      random_state = 88172645463325252_8 + case%seed
      allocate (owner_of(case%columns, case%ny), depth_of(case%columns, case%ny))
      owner_of = 0
      depth_of = 0
      if (case%n_bodies > 0) then
        do j = 1, case%ny
          do i = 1, case%columns
            call body_at(case, (i - 0.5_dp) * case%dx, (j - 0.5_dp) * case%dx, owner, depth)
            owner_of(i, j) = owner
            depth_of(i, j) = depth
          end do
        end do
      end if
      n = 0
      do j = 1, case%ny
        do i = 1, case%columns
          if (owner_of(i, j) > 0) cycle
          n = n + 1
          x(n) = (i - 0.5_dp) * case%dx + case%jitter * case%dx * uniform_sym()
          y(n) = (j - 0.5_dp) * case%dx + case%jitter * case%dx * uniform_sym()
          call wrap_periodic(x(n), case%period, state%wraps(n))
          if (case%periodic_y) call wrap_periodic(y(n), case%height, state%wraps_y(n))
          kind(n) = fluid
        end do
      end do
      do k = 1, case%layers
        do i = 1, case%columns
          n = n + 1
          x(n) = (i - 0.5_dp) * case%dx
          y(n) = -(k - 0.5_dp) * case%dx
          kind(n) = bottom_wall
        end do
      end do
      do k = 1, case%layers
        do i = 1, case%columns
          n = n + 1
          x(n) = (i - 0.5_dp) * case%dx
          y(n) = case%height + (k - 0.5_dp) * case%dx
          kind(n) = top_wall
        end do
      end do
      do k = 1, case%n_bodies
        do j = 1, case%ny
          do i = 1, case%columns
            if (owner_of(i, j) /= k .or. depth_of(i, j) >= case%cutoff) cycle
            n = n + 1
            x(n) = (i - 0.5_dp) * case%dx
            y(n) = (j - 0.5_dp) * case%dx
            kind(n) = body
          end do
        end do
      end do
      ! The fluid at rest, the walls at their speeds at t = 0 (sph_drive:
      ! u_wall + u_wall_amplitude cos 0).
      u = 0
      where (kind == bottom_wall) u = case%u_bottom + case%u_bottom_amplitude
      where (kind == top_wall) u = case%u_top + case%u_top_amplitude
      v = 0
      ! A seeded perturbation for stability studies (zero at the walls; a
      ! seed, not a solution of the equations).
      if (case%perturbation_amplitude > 0) then
        do n = 1, case%n_fluid
          v(n) = case%perturbation_amplitude * case%v_ref &
            * sin(2 * pi * case%perturbation_wavenumber * x(n) / case%length) &
            * sin(pi * y(n) / case%height)
        end do
      end if
      rho = case%rho0
      p = 0
      mass = case%rho0 * case%dx**2
    end associate

  contains

    !> Uniform in [-1, 1) from a xorshift64 generator (Marsaglia 2003).
    real(dp) function uniform_sym()
      random_state = ieor(random_state, ishft(random_state, 13))
      random_state = ieor(random_state, ishft(random_state, -7))
      random_state = ieor(random_state, ishft(random_state, 17))
      uniform_sym = 2.0_dp * (real(ishft(random_state, -11), dp) / 2.0_dp**53) - 1.0_dp
    end function uniform_sym

  end subroutine initial_state

  !> to = from, for states of the same case (copies in place, no allocation
  !> once `to` has been given its arrays).
  subroutine copy_state(from, to)
    type(state_t), intent(in) :: from
    type(state_t), intent(inout) :: to
    if (.not. allocated(to%x)) then
      to = from
      return
    end if
    to%step = from%step
    to%x(:) = from%x; to%y(:) = from%y; to%u(:) = from%u; to%v(:) = from%v
    to%rho(:) = from%rho; to%p(:) = from%p; to%mass(:) = from%mass
    to%drho(:) = from%drho; to%ax(:) = from%ax; to%ay(:) = from%ay
    to%kind(:) = from%kind; to%wraps(:) = from%wraps; to%wraps_y(:) = from%wraps_y
  end subroutine copy_state

end module sph_particles
