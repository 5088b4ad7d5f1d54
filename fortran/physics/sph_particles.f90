!> The particles and the initial state (docs/physics.md, "Geometry" and
!> "Solids"). The state holds the particles, fluid first: 1..n_fluid, then
!> every solid's particles, solid by solid (sph_solids' order), each
!> carrying its owner. On the lattice the fluid particles sit at
!> ((i - 1/2) dx, (j - 1/2) dx), i = 1..columns, j = 1..ny, row by row; the
!> virtual particles of the bottom wall at y = -(k - 1/2) dx and of the top
!> wall at y = L + (k - 1/2) dx, k = 1..layers, in the same columns; a
!> body's at the lattice points inside it within the kernel support of its
!> surface, row by row (a lattice point inside a body holds no fluid
!> particle), or with body_particles = 'fitted' on its offset curves
!> (sph_body_particles), the fluid then packed around them by the run
!> (sph_packing, sph_packing_store).
!> Every particle has mass rho0 dx^2 (a fitted body's particles rho0 times
!> their areas, the fluid around them its share of the cell less the
!> shapes). columns is nx, or 1 when the run steps one column for the
!> whole lattice (sph_reduction). With
!> periodic_y there are no walls.
!>
!> The counts belong to the state (n_fluid, and size(x) for all): a
!> particle may enter (add_fluid_particles), and whatever is sized by them
!> follows (the time stepping's scratch grows with them).
module sph_particles
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_periodic, only: wrap_periodic
  use sph_periodic, only: cell_box
  use sph_solids, only: solid_t, solids_of, body_holding, set_solid_motion, velocity_at, &
    bottom_wall, top_wall
  use sph_body_particles, only: fitted_points, fitted_layers
  use sph_packing, only: packing_t
  use sph_shapes, only: signed_distance
  use sph_settings, only: body_particles_fitted
  implicit none
  private
  public :: state_t, initial_state, copy_state, particle_kind, add_fluid_particles

  !> The fluid's kind (the `kind` field of the VTK output; a solid's
  !> particles have their solid's kind, sph_solids).
  integer, parameter :: fluid = 0

  real(dp), parameter :: pi = 3.14159265358979323846_dp

  !> Everything a step reads: all particles, fluid first, the solids, and
  !> the rates of the last evaluation (kdk carries them from one step to
  !> the next).
  type :: state_t
    integer :: step = 0
    integer :: n_fluid = 0               !< fluid particles, 1..n_fluid
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), mass(:)
    real(dp), allocatable :: drho(:), ax(:), ay(:)
    integer, allocatable :: owner(:)     !< 0 for a fluid particle, else its solid's id
    integer, allocatable :: wraps(:)     !< periods crossed along x (sph_periodic)
    integer, allocatable :: wraps_y(:)   !< periods crossed along y (periodic_y)
    type(solid_t), allocatable :: solids(:)
    type(packing_t) :: packing           !< what the packing did (fitted bodies)
  end type state_t

contains

  !> Fluid at rest (or at the uniform initial_u, initial_v) at uniform
  !> density; virtual particles carry their solid's velocity until the wall
  !> rule sets them. `jitter` displaces the
  !> fluid particles by up to jitter dx in each direction (a reproducible
  !> sequence).
  subroutine initial_state(case, state)
    type(case_t), intent(in) :: case
    type(state_t), intent(out) :: state
    integer :: i, j, k, n, owner, n_particles
    integer(8) :: random_state
    integer, allocatable :: owner_of(:, :)     !< the body of each lattice point, 0 for none
    real(dp), allocatable :: depth_of(:, :)    !< how deep inside it
    real(dp), allocatable :: fitted_x(:), fitted_y(:), fitted_area(:), mass_of(:)

    state%solids = solids_of(case)
    call set_solid_motion(case, state%solids, 0.0_dp)
    allocate (owner_of(case%columns, case%ny), depth_of(case%columns, case%ny))
    do j = 1, case%ny
      do i = 1, case%columns
        call body_holding(state%solids, cell_box(case), (i - 0.5_dp) * case%dx, &
          (j - 0.5_dp) * case%dx, owner_of(i, j), depth_of(i, j))
      end do
    end do
    state%n_fluid = count(owner_of == 0)
    ! The case counted the lattice by the same rule (sph_solids, count_lattice).
    n_particles = case%n_stepped
    call allocate_particles(state, n_particles)
    allocate (mass_of(n_particles))
    mass_of = 0   ! 0: the lattice's rho0 dx^2
    state%step = 0
    random_state = 88172645463325252_8 + case%seed
    n = 0
    do j = 1, case%ny
      do i = 1, case%columns
        if (owner_of(i, j) > 0) cycle
        n = n + 1
        state%x(n) = (i - 0.5_dp) * case%dx + case%jitter * case%dx * uniform_sym()
        state%y(n) = (j - 0.5_dp) * case%dx + case%jitter * case%dx * uniform_sym()
        if (case%body_particles_kind == body_particles_fitted) call clear_of_bodies(state%x(n), &
          state%y(n))
        call wrap_periodic(state%x(n), case%period, state%wraps(n))
        if (case%periodic_y) call wrap_periodic(state%y(n), case%height, state%wraps_y(n))
      end do
    end do
    do owner = 1, size(state%solids)
      associate (solid => state%solids(owner))
        select case (solid%kind)
        case (bottom_wall, top_wall)
          do k = 1, case%layers
            do i = 1, case%columns
              n = n + 1
              state%x(n) = (i - 0.5_dp) * case%dx
              state%y(n) = -(k - 0.5_dp) * case%dx
              if (solid%kind == top_wall) state%y(n) = case%height + (k - 0.5_dp) * case%dx
              state%owner(n) = owner
            end do
          end do
        case default
          if (case%body_particles_kind == body_particles_fitted) then
            call fitted_points(solid%shape, cell_box(case), case%dx, &
              fitted_layers(case%dx, case%cutoff), fitted_x, fitted_y, fitted_area)
            do k = 1, size(fitted_x)
              n = n + 1
              state%x(n) = fitted_x(k)
              state%y(n) = fitted_y(k)
              call wrap_periodic(state%x(n), case%period, state%wraps(n))
              if (case%periodic_y) call wrap_periodic(state%y(n), case%height, state%wraps_y(n))
              state%wraps(n) = 0; state%wraps_y(n) = 0
              state%owner(n) = owner
              mass_of(n) = case%rho0 * fitted_area(k)
            end do
            cycle
          end if
          do j = 1, case%ny
            do i = 1, case%columns
              if (owner_of(i, j) /= owner .or. depth_of(i, j) >= case%cutoff) cycle
              n = n + 1
              state%x(n) = (i - 0.5_dp) * case%dx
              state%y(n) = (j - 0.5_dp) * case%dx
              state%owner(n) = owner
            end do
          end do
        end select
      end associate
    end do
    if (n /= n_particles) error stop 'sph_particles: the lattice holds other counts than the case'
    ! The fluid at rest (or at initial_u, initial_v), the solids at their
    ! speeds at t = 0 (sph_drive: u_wall + u_wall_amplitude cos 0; a body's
    ! material at its point, sph_solids).
    state%u(:state%n_fluid) = case%initial_u
    state%v(:state%n_fluid) = case%initial_v
    do n = state%n_fluid + 1, n_particles
      call velocity_at(state%solids(state%owner(n)), cell_box(case), state%x(n), state%y(n), &
        state%u(n), state%v(n))
    end do
    ! A seeded perturbation for stability studies (zero at the walls; a
    ! seed, not a solution of the equations).
    if (case%perturbation_amplitude > 0) then
      do n = 1, state%n_fluid
        state%v(n) = state%v(n) + case%perturbation_amplitude * case%v_ref &
          * sin(2 * pi * case%perturbation_wavenumber * state%x(n) / case%length) &
          * sin(pi * state%y(n) / case%height)
      end do
    end if
    state%rho = case%rho0
    state%p = 0
    state%mass = merge(mass_of, case%rho0 * case%dx**2, mass_of > 0)
    ! With fitted bodies the fluid fills the cell less the shapes' areas
    ! exactly (phi_eff = phi); the run then packs it (sph_packing_store).
    if (case%body_particles_kind == body_particles_fitted .and. case%n_bodies > 0) &
      state%mass(:state%n_fluid) = case%rho0 * case%length * case%height &
        * (1 - case%solid_fraction) / state%n_fluid

  contains

    !> A fluid point nearer a body's surface than dx/2 (as near as its
    !> first layer of fitted particles lies inside it) moved out along the
    !> normal to dx/2.
    subroutine clear_of_bodies(x, y)
      real(dp), intent(inout) :: x, y
      real(dp) :: d, nx, ny
      integer :: k
      do k = 1, size(state%solids)
        if (state%solids(k)%kind == bottom_wall .or. state%solids(k)%kind == top_wall) cycle
        call signed_distance(state%solids(k)%shape, cell_box(case), x, y, d, nx, ny)
        if (d >= 0 .and. d < 0.5_dp * case%dx) then
          x = x + (0.5_dp * case%dx - d) * nx
          y = y + (0.5_dp * case%dx - d) * ny
        end if
      end do
    end subroutine clear_of_bodies

    !> Uniform in [-1, 1) from a xorshift64 generator (Marsaglia 2003).
    real(dp) function uniform_sym()
      random_state = ieor(random_state, ishft(random_state, 13))
      random_state = ieor(random_state, ishft(random_state, -7))
      random_state = ieor(random_state, ishft(random_state, 17))
      uniform_sym = 2.0_dp * (real(ishft(random_state, -11), dp) / 2.0_dp**53) - 1.0_dp
    end function uniform_sym

  end subroutine initial_state

  !> The particles' arrays for n particles, zeroed (owners 0: fluid).
  subroutine allocate_particles(state, n)
    type(state_t), intent(inout) :: state
    integer, intent(in) :: n
    allocate (state%x(n), state%y(n), state%u(n), state%v(n), state%rho(n), state%p(n), &
      state%mass(n), state%drho(n), state%ax(n), state%ay(n), source=0.0_dp)
    allocate (state%owner(n), state%wraps(n), state%wraps_y(n), source=0)
  end subroutine allocate_particles

  !> The kind of particle a (the VTK output's `kind`): fluid, or its solid's.
  pure integer function particle_kind(state, a) result(kind)
    type(state_t), intent(in) :: state
    integer, intent(in) :: a
    kind = fluid
    if (state%owner(a) > 0) kind = state%solids(state%owner(a))%kind
  end function particle_kind

  !> Fluid particles entering the state, after its fluid and before the
  !> solids' particles: at (x, y) with velocity (u, v), density rho0 and
  !> mass m. Their rates are zero until the next evaluation.
  subroutine add_fluid_particles(state, x, y, u, v, rho0, m)
    type(state_t), intent(inout) :: state
    real(dp), intent(in) :: x(:), y(:), u(:), v(:), rho0, m
    type(state_t) :: old
    integer :: nf, added, n

    old = state
    nf = old%n_fluid
    added = size(x)
    n = size(old%x) + added
    deallocate (state%x, state%y, state%u, state%v, state%rho, state%p, state%mass, &
      state%drho, state%ax, state%ay, state%owner, state%wraps, state%wraps_y)
    call allocate_particles(state, n)
    state%n_fluid = nf + added
    call insert(state%x, old%x, x); call insert(state%y, old%y, y)
    call insert(state%u, old%u, u); call insert(state%v, old%v, v)
    call insert(state%rho, old%rho, spread(rho0, 1, added))
    call insert(state%p, old%p, spread(0.0_dp, 1, added))
    call insert(state%mass, old%mass, spread(m, 1, added))
    call insert(state%drho, old%drho, spread(0.0_dp, 1, added))
    call insert(state%ax, old%ax, spread(0.0_dp, 1, added))
    call insert(state%ay, old%ay, spread(0.0_dp, 1, added))
    state%owner = [old%owner(:nf), spread(0, 1, added), old%owner(nf + 1:)]
    state%wraps = [old%wraps(:nf), spread(0, 1, added), old%wraps(nf + 1:)]
    state%wraps_y = [old%wraps_y(:nf), spread(0, 1, added), old%wraps_y(nf + 1:)]

  contains

    subroutine insert(to, from, new)
      real(dp), intent(out) :: to(:)
      real(dp), intent(in) :: from(:), new(:)
      to = [from(:nf), new, from(nf + 1:)]
    end subroutine insert

  end subroutine add_fluid_particles

  !> to = from, for states of the same particles (copies in place, no
  !> allocation once `to` has been given its arrays of that size).
  subroutine copy_state(from, to)
    type(state_t), intent(in) :: from
    type(state_t), intent(inout) :: to
    if (allocated(to%x)) then
      if (size(to%x) /= size(from%x)) deallocate (to%x)
    end if
    if (.not. allocated(to%x)) then
      to = from
      return
    end if
    to%step = from%step
    to%n_fluid = from%n_fluid
    to%x(:) = from%x; to%y(:) = from%y; to%u(:) = from%u; to%v(:) = from%v
    to%rho(:) = from%rho; to%p(:) = from%p; to%mass(:) = from%mass
    to%drho(:) = from%drho; to%ax(:) = from%ax; to%ay(:) = from%ay
    to%owner(:) = from%owner; to%wraps(:) = from%wraps; to%wraps_y(:) = from%wraps_y
    to%solids(:) = from%solids
    to%packing = from%packing
  end subroutine copy_state

end module sph_particles
