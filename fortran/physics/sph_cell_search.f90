!> The neighbour search (docs/physics.md, "Neighbour search"): the
!> particles binned into cells, and each particle's neighbours within a
!> reach, by the cells around its own or (the paper's search) by all
!> particles. A fluid particle's neighbours are every particle within
!> reach; a solid particle's, the fluid particles only (all the wall rule
!> and the forces need). Both searches find the same neighbours.
module sph_cell_search
  use sph_kinds, only: dp
  use sph_periodic, only: periodic_box_t, wrapping_t, separation, wrap_everywhere
  implicit none
  private
  public :: cell_grid_t, bin_particles, scan_particle, sort_ints

  !> The cells of the search are at least reach / cells_along_x wide and
  !> reach / cells_along_y high, and a particle's neighbours lie in the
  !> (2 cells_along_x + 1) x (2 cells_along_y + 1) cells around its own:
  !> small cells fit the circle of reach closer, and rows of cells lower
  !> than the lattice spacing (reach / 6 is about 0.57 dx) hold one lattice
  !> row at most, so that the neighbours come out nearly in index order (the
  !> lattice is numbered row by row) and their sort has little to do. On a
  !> sheared 20 x 40 lattice a build costs about a third of what cells reach
  !> wide did (docs/physics.md, "Neighbour search").
  integer, parameter :: cells_along_x = 2, cells_along_y = 6

  !> The cell grid of a build: ncx x ncy cells (at least reach /
  !> cells_along_x by reach / cells_along_y), the cell of each particle and
  !> each cell's members.
  type :: cell_grid_t
    integer :: ncx = 1, ncy = 1
    real(dp) :: cell_w = 0, cell_h = 0, y_min = 0
    logical :: wrap_y = .false.          !< the rows of cells wrap along y
    integer, allocatable :: cell_of(:), cell_start(:), cell_members(:)
    !> The members' positions and whether they are fluid, in the members'
    !> order: a row of cells is then one stretch of memory.
    real(dp), allocatable :: member_x(:), member_y(:)
    logical, allocatable :: member_fluid(:)
  end type cell_grid_t

contains

  !> The cells (at least reach / cells_along_x by reach / cells_along_y) each
  !> particle is in, and the members of
  !> each cell in index order.
  subroutine bin_particles(length, length_y, reach, x, y, n_fluid, grid)
    real(dp), intent(in) :: length, length_y, reach
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: n_fluid          !< particles 1..n_fluid are fluid
    type(cell_grid_t), intent(out) :: grid
    integer :: k, c, cx, cy, n
    integer, allocatable :: fill(:)
    real(dp) :: rows_spanned

    n = size(x)
    associate (ncx => grid%ncx, ncy => grid%ncy)
      ncx = max(1, int(cells_along_x * length / reach))
      grid%cell_w = length / ncx
      grid%wrap_y = length_y > 0
      if (grid%wrap_y) then
        grid%y_min = 0
        ncy = max(1, int(cells_along_y * length_y / reach))
        grid%cell_h = length_y / ncy
      else
        grid%y_min = minval(y)
        grid%cell_h = reach / cells_along_y
        ! A particle flung far across (a run going unstable) would make a
        ! huge grid: at most 2 n + 8 rows, those beyond in the last one
        ! (more candidates there, none missed).
        rows_spanned = (maxval(y) - grid%y_min) / grid%cell_h
        if (.not. (rows_spanned < 2 * n + 8)) rows_spanned = 2 * n + 7
        ncy = int(rows_spanned) + 1
      end if
      allocate (grid%cell_of(n), grid%cell_start(ncx * ncy + 1), fill(ncx * ncy))
      fill = 0
      do k = 1, n
        cx = min(ncx - 1, max(0, int(x(k) / grid%cell_w)))
        cy = min(ncy - 1, max(0, int((y(k) - grid%y_min) / grid%cell_h)))
        grid%cell_of(k) = 1 + cx + ncx * cy
        fill(grid%cell_of(k)) = fill(grid%cell_of(k)) + 1
      end do
      grid%cell_start(1) = 1
      do c = 1, ncx * ncy
        grid%cell_start(c + 1) = grid%cell_start(c) + fill(c)
      end do
      allocate (grid%cell_members(n))
      fill = 0
      do k = 1, n
        c = grid%cell_of(k)
        grid%cell_members(grid%cell_start(c) + fill(c)) = k
        fill(c) = fill(c) + 1
      end do
      grid%member_x = x(grid%cell_members)
      grid%member_y = y(grid%cell_members)
      grid%member_fluid = grid%cell_members <= n_fluid
    end associate
  end subroutine bin_particles

  !> The neighbours of particle i: counted, the first size(row) stored in row.
  integer function scan_particle(i, all_pair, grid, length, length_y, reach, x, y, n_fluid, row) &
      result(found)
    integer, intent(in) :: i
    logical, intent(in) :: all_pair
    type(cell_grid_t), intent(in) :: grid
    real(dp), intent(in) :: length, reach, x(:), y(:), length_y
    integer, intent(in) :: n_fluid
    integer, intent(out) :: row(:)
    integer :: j, m, r, cx, cy, o, ccx, ccy, first, last, p
    integer :: columns(2 * cells_along_x + 1), n_columns, rows(2 * cells_along_y + 1), n_rows
    real(dp) :: reach2, xi, yi, dx, dy
    logical :: fluid_i
    type(periodic_box_t) :: box
    type(wrapping_t) :: wrap

    box%length = length
    box%length_y = length_y
    wrap = wrap_everywhere(box)
    found = 0
    reach2 = reach * reach
    xi = x(i); yi = y(i)
    fluid_i = i <= n_fluid
    if (all_pair) then
      do j = 1, size(x)
        call consider(j)
      end do
      return
    end if
    cx = mod(grid%cell_of(i) - 1, grid%ncx)
    cy = (grid%cell_of(i) - 1) / grid%ncx
    ! Distinct neighbouring columns (fewer columns than the reach spans wrap
    ! onto themselves).
    n_columns = 0
    do o = -cells_along_x, cells_along_x
      ccx = modulo(cx + o, grid%ncx)
      if (any(columns(:n_columns) == ccx)) cycle
      n_columns = n_columns + 1
      columns(n_columns) = ccx
    end do
    ! Distinct neighbouring rows: clipped at the ends, or wrapped with periodic y.
    n_rows = 0
    do o = -cells_along_y, cells_along_y
      ccy = cy + o
      if (grid%wrap_y) then
        ccy = modulo(ccy, grid%ncy)
      else if (ccy < 0 .or. ccy >= grid%ncy) then
        cycle
      end if
      if (any(rows(:n_rows) == ccy)) cycle
      n_rows = n_rows + 1
      rows(n_rows) = ccy
    end do
    ! The columns in order, so that neighbouring ones make one stretch of
    ! members (a row of cells is contiguous unless it wraps).
    call sort_ints(columns(:n_columns))
    do r = 1, n_rows
      m = 1
      do while (m <= n_columns)
        first = 1 + columns(m) + grid%ncx * rows(r)
        last = first
        do while (m < n_columns)
          if (columns(m + 1) /= columns(m) + 1) exit
          m = m + 1
          last = last + 1
        end do
        m = m + 1
        do p = grid%cell_start(first), grid%cell_start(last + 1) - 1
          call separation(box, wrap, xi, yi, grid%member_x(p), grid%member_y(p), dx, dy)
          if (.not. (dx * dx + dy * dy < reach2)) cycle   ! a NaN is no neighbour
          if (.not. (fluid_i .or. grid%member_fluid(p))) cycle
          j = grid%cell_members(p)
          if (j == i) cycle
          found = found + 1
          if (found <= size(row)) row(found) = j
        end do
      end do
    end do

  contains

    !> j is a neighbour of i if it is within reach and one of the two is a
    !> fluid particle.
    subroutine consider(j)
      integer, intent(in) :: j
      if (j == i) return
      if (.not. fluid_i .and. j > n_fluid) return
      call separation(box, wrap, xi, yi, x(j), y(j), dx, dy)
      if (.not. (dx * dx + dy * dy < reach2)) return   ! a NaN is no neighbour
      found = found + 1
      if (found <= size(row)) row(found) = j
    end subroutine consider

  end function scan_particle

  !> Insertion sort: the lists are short (tens) and mostly ordered already.
  pure subroutine sort_ints(a)
    integer, intent(inout) :: a(:)
    integer :: i, j, key
    do i = 2, size(a)
      key = a(i)
      j = i - 1
      do while (j >= 1)
        if (a(j) <= key) exit
        a(j + 1) = a(j)
        j = j - 1
      end do
      a(j + 1) = key
    end do
  end subroutine sort_ints

end module sph_cell_search
