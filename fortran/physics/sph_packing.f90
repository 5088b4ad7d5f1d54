!> The fluid packed around fitted bodies before the run (docs/physics.md,
!> "Packing the fluid").
!>
!> With body_particles = 'fitted' the lattice's fluid points next to a
!> body are out of place: the body's particles lie on its offset curves,
!> not on the lattice. The packing relaxes the fluid particles, the solids'
!> particles held fixed, towards a uniform distribution: the state where
!> the kernel sum of every fluid particle's neighbours' volumes has no
!> gradient,
!>
!>   g_i = sum_j V_j grad_i W_ij = 0,
!>
!> the background-pressure relaxation of the transport-velocity
!> formulation (Adami, Hu & Adams 2013) that SPHinXsys packs bodies with
!> (Zhu, Zhang, Hu & Adams 2021, "A CAD-compatible body-fitted particle
!> generator"), and PySPH's packer (Negi & Ramachandran 2021). Each
!> iteration moves every fluid particle by
!>
!>   delta_i = -beta h^2 g_i,   |delta_i| <= step_limit dx,
!>
!> from the positions of the iteration before (all particles at once, so
!> the result does not depend on the order or the threads), keeps it at
!> least dx/4 outside a body and inside the walls, and stops when the
!> largest h |g_i| is below `settled`, or after max_iterations.
!> The solids are the fixed frame: the walls' lattice and the bodies'
!> fitted layers with their areas. A particle's volume V_j is its mass over
!> rho0.
module sph_packing
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_periodic, only: periodic_box_t, cell_box, separation, wrap_everywhere, wrap_periodic, &
    wrapping_t
  use sph_cell_search, only: cell_grid_t, bin_particles, scan_particle
  use sph_kernels, only: kernel_gradient_factors, kernel_values
  use sph_shapes, only: shape_t, signed_distance
  implicit none
  private
  public :: packing_t, pack_fluid

  !> The relaxation's rate, the largest step of an iteration (in dx), when
  !> it has settled (the largest h |g_i|: from about 0.15 on the lattice
  !> next to a body, 1e-3 is reached in a few hundred iterations; past it
  !> the lattice far from the body drifts slowly towards a closer packing,
  !> which the flow does not need) and how long it may take.
  real(dp), parameter :: beta = 0.25_dp, step_limit = 0.05_dp, settled = 1.0e-3_dp
  integer, parameter :: max_iterations = 1000
  !> The neighbours a particle's row holds at first (the support holds about
  !> 35; a larger crowd is scanned again into a longer row).
  integer, parameter :: max_neighbours = 128

  !> What a packing did (the run report's packing line and summary.json).
  type :: packing_t
    logical :: done = .false.
    logical :: stored = .false.      !< read from the store of packings, not packed
    integer :: iterations = 0
    real(dp) :: residual_start = 0   !< max h |g_i| over the fluid on the lattice
    real(dp) :: residual = 0         !< max h |g_i| at the end
    real(dp) :: largest_step = 0     !< the last iteration's largest step / dx
    real(dp) :: seconds = 0
    !> After it, the largest |rho_i / rho0 - 1| of the density summation
    !> sum_j m_j W_ij over the fluid (its value on the lattice taken as 1).
    real(dp) :: density_deviation = 0
  end type packing_t

contains

  !> Packs the fluid particles 1..n_fluid of (x, y), the others held
  !> fixed; volume(j) is particle j's volume, bodies(:) the bodies' shapes.
  subroutine pack_fluid(c, x, y, n_fluid, volume, bodies, packing)
    type(case_t), intent(in) :: c
    real(dp), intent(inout) :: x(:), y(:)
    integer, intent(in) :: n_fluid
    real(dp), intent(in) :: volume(:)
    type(shape_t), intent(in) :: bodies(:)
    type(packing_t), intent(out) :: packing
    type(periodic_box_t) :: box
    type(cell_grid_t) :: grid
    real(dp), allocatable :: step_x(:), step_y(:), residual(:)
    real(dp) :: length_y, largest
    integer :: iteration, i, crossed
    integer(8) :: t0, t1, rate

    call system_clock(t0, rate)
    box = cell_box(c)
    length_y = 0
    if (c%periodic_y) length_y = c%height
    allocate (step_x(n_fluid), step_y(n_fluid), residual(n_fluid))
    do iteration = 1, max_iterations
      call bin_particles(c%period, length_y, c%cutoff, x, y, n_fluid, grid)
      !$omp parallel do schedule(static)
      do i = 1, n_fluid
        call relaxation_step(i, step_x(i), step_y(i), residual(i))
      end do
      !$omp end parallel do
      if (iteration == 1) packing%residual_start = maxval(residual)
      largest = maxval(hypot(step_x, step_y)) / c%dx
      packing%residual = maxval(residual)
      packing%iterations = iteration
      packing%largest_step = largest
      if (packing%residual <= settled) exit
      do i = 1, n_fluid
        x(i) = x(i) + step_x(i)
        y(i) = y(i) + step_y(i)
        call keep_clear(x(i), y(i))
        crossed = 0
        call wrap_periodic(x(i), c%period, crossed)
        if (c%periodic_y) call wrap_periodic(y(i), c%height, crossed)
      end do
    end do
    packing%done = .true.
    call bin_particles(c%period, length_y, c%cutoff, x, y, n_fluid, grid)
    !$omp parallel do schedule(static)
    do i = 1, n_fluid
      residual(i) = abs(summed_density(i) - 1)
    end do
    !$omp end parallel do
    packing%density_deviation = maxval(residual)
    call system_clock(t1)
    packing%seconds = real(t1 - t0, dp) / real(rate, dp)

  contains

    !> Particle i's neighbours within the support (a crowd larger than
    !> max_neighbours is scanned again into a row that holds it).
    subroutine neighbours_of(i, row, found)
      integer, intent(in) :: i
      integer, allocatable, intent(out) :: row(:)
      integer, intent(out) :: found
      allocate (row(max_neighbours))
      found = scan_particle(i, .false., grid, c%period, length_y, c%cutoff, x, y, n_fluid, row)
      if (found > size(row)) then
        deallocate (row)
        allocate (row(found))
        found = scan_particle(i, .false., grid, c%period, length_y, c%cutoff, x, y, n_fluid, row)
      end if
    end subroutine neighbours_of

    !> sum_j V_j W_ij over i's neighbours and itself, over the lattice's.
    real(dp) function summed_density(i) result(ratio)
      integer, intent(in) :: i
      integer, allocatable :: row(:)
      integer :: found, k
      real(dp) :: dx, dy, w(1)
      type(wrapping_t) :: wrap
      wrap = wrap_everywhere(box)
      call neighbours_of(i, row, found)
      call kernel_values(c%kernel_id, c%h, [0.0_dp], w)
      ratio = volume(i) * w(1)
      do k = 1, found
        call separation(box, wrap, x(i), y(i), x(row(k)), y(row(k)), dx, dy)
        call kernel_values(c%kernel_id, c%h, [dx * dx + dy * dy], w)
        ratio = ratio + volume(row(k)) * w(1)
      end do
      ratio = ratio * c%density_sum_scale
    end function summed_density

    !> Particle i's step -beta h^2 g_i (limited) and h |g_i|.
    subroutine relaxation_step(i, sx, sy, res)
      integer, intent(in) :: i
      real(dp), intent(out) :: sx, sy, res
      integer, allocatable :: row(:)
      integer :: found, k, j
      real(dp) :: dx, dy, r2(1), f(1), gx, gy, size_step
      type(wrapping_t) :: wrap
      wrap = wrap_everywhere(box)
      call neighbours_of(i, row, found)
      gx = 0; gy = 0
      do k = 1, found
        j = row(k)
        call separation(box, wrap, x(i), y(i), x(j), y(j), dx, dy)
        r2(1) = dx * dx + dy * dy
        if (.not. r2(1) > 0) cycle
        call kernel_gradient_factors(c%kernel_id, c%h, 1, r2, f)
        gx = gx + volume(j) * f(1) * dx
        gy = gy + volume(j) * f(1) * dy
      end do
      res = c%h * hypot(gx, gy)
      sx = -beta * c%h**2 * gx
      sy = -beta * c%h**2 * gy
      size_step = hypot(sx, sy)
      if (size_step > step_limit * c%dx) then
        sx = sx * (step_limit * c%dx / size_step)
        sy = sy * (step_limit * c%dx / size_step)
      end if
    end subroutine relaxation_step

    !> At least dx/4 outside every body and inside the walls: the
    !> particles' repulsion keeps them further; this only stops a particle
    !> that a large first step would carry across.
    subroutine keep_clear(px, py)
      real(dp), intent(inout) :: px, py
      real(dp) :: d, nx, ny, gap
      integer :: k
      gap = 0.25_dp * c%dx
      do k = 1, size(bodies)
        call signed_distance(bodies(k), box, px, py, d, nx, ny)
        if (d < gap) then
          px = px + (gap - d) * nx
          py = py + (gap - d) * ny
        end if
      end do
      if (.not. c%periodic_y) py = min(max(py, gap), c%height - gap)
    end subroutine keep_clear

  end subroutine pack_fluid

end module sph_packing
