!> Neighbour lists, periodic along x (and along y with a period_y > 0), in
!> compressed rows: the neighbours of
!> particle i are index(start(i) : start(i+1) - 1), sorted by index. A fluid
!> particle lists every particle within `reach`; a virtual particle lists
!> only fluid particles (all the wall rule needs).
!>
!> For the pair loops each pair is visited once: split(i) is the first entry
!> of i's list with an index above i; the pairs (i, j > i) are numbered
!> upper_base(i) + (k - split(i)) for the entries k >= split(i), and for an
!> entry k of i's list with j = index(k) < i, partner(k) is the number of
!> the pair (j, i).
!>
!> Two searches give the same lists: the paper's all-pair search, O(N^2),
!> and a cell-linked list, O(N), with cells at least `reach` wide. The time
!> stepping builds with reach = support + skin and rebuilds only when two
!> particles that may be neighbours have moved by more than the skin
!> relative to each other since (a Verlet list; relative_displacement:
!> rows that slide past each other in a shear flow keep the list far
!> longer than a bound on each particle's own displacement would).
module sph_neighbours
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_particles, only: fluid
  use sph_periodic, only: minimum_image
  implicit none
  private
  public :: neighbour_list_t, build_neighbour_list, relative_displacement

  type :: neighbour_list_t
    integer, allocatable :: start(:)     !< n + 1 offsets into index
    integer, allocatable :: index(:)     !< neighbour indices
    integer, allocatable :: split(:)     !< first entry above i, per particle
    integer, allocatable :: partner(:)   !< number of the reverse pair
    integer, allocatable :: upper_base(:) !< first pair number of each particle
    integer :: n_pairs = 0               !< pairs (i, j > i)
    real(dp), allocatable :: x0(:), y0(:) !< positions at the build
    integer, allocatable :: wraps0(:)    !< periods crossed along x, at the build
    integer, allocatable :: wraps_y0(:)  !< periods crossed along y, at the build
    integer, allocatable :: strip(:)     !< the strip of y (of strip_width) at the build
    real(dp) :: strip_width = 0, y_low = 0, length_y = 0
    integer :: n_strips = 0
    !> The box of the displacements of each strip's particles (scratch).
    real(dp), allocatable :: box(:, :)   !< (4, n_strips): x low, x high, y low, y high
    integer :: longest = 0               !< most neighbours of one particle
    integer :: builds = 0                !< builds since the list was made
  end type neighbour_list_t

  !> The cell grid of a build: ncx x ncy cells at least reach wide, the
  !> cell of each particle and each cell's members.
  type :: cell_grid_t
    integer :: ncx = 1, ncy = 1
    real(dp) :: cell_w = 0, cell_h = 0, y_min = 0
    logical :: wrap_y = .false.          !< the rows of cells wrap along y
    integer, allocatable :: cell_of(:), cell_start(:), cell_members(:)
  end type cell_grid_t

contains


  !> Builds the lists for the positions x, y (x in [0, length); y in
  !> [0, length_y) when length_y > 0, the period along y, else not periodic).
  !> all_pair selects the paper's O(N^2) search.
  !> wraps, wraps_y: the periods each particle has crossed (sph_periodic), so that
  !> displacements since the build are known however far a row travels;
  !> strip_width: the width of the strips of y the rebuild test bins the
  !> particles in (the lattice spacing: a lattice row a strip).
  subroutine build_neighbour_list(all_pair, length, length_y, reach, x, y, kind, wraps, &
      wraps_y, strip_width, list)
    logical, intent(in) :: all_pair
    real(dp), intent(in) :: length, length_y, reach, strip_width
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: kind(:), wraps(:), wraps_y(:)
    type(neighbour_list_t), intent(inout) :: list
    type(cell_grid_t) :: grid
    integer, allocatable :: counts(:)
    integer :: n, i

    n = size(x)
    list%length_y = length_y
    if (.not. all_pair) call bin_particles(length, length_y, reach, x, y, grid)
    ! Count, lay out the rows, then fill and sort them. Each particle's row
    ! is written by one thread.
    allocate (counts(n))
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do i = 1, n
      counts(i) = scan_particle(i, all_pair, grid, length, reach, x, y, kind, list, .false.)
    end do
    !$omp end parallel do
    call lay_out_rows(counts, list)
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do i = 1, n
      counts(i) = scan_particle(i, all_pair, grid, length, reach, x, y, kind, list, .true.)
      call sort_ints(list%index(list%start(i):list%start(i + 1) - 1))
    end do
    !$omp end parallel do
    call find_pair_partners(list)
    list%longest = maxval(list%start(2:) - list%start(:n))
    list%x0 = x
    list%y0 = y
    list%wraps0 = wraps
    list%wraps_y0 = wraps_y
    list%strip_width = strip_width
    list%y_low = minval(y)
    if (length_y > 0) list%y_low = 0
    list%strip = 1 + int((y - list%y_low) / strip_width)
    list%n_strips = maxval(list%strip)
    if (length_y > 0) then
      ! Strips of a whole number spanning the period, so that they wrap.
      list%n_strips = max(1, int(length_y / strip_width))
      list%strip_width = length_y / list%n_strips
      list%strip = min(list%n_strips, 1 + int(y / list%strip_width))
    end if
    if (allocated(list%box)) then
      if (size(list%box, 2) /= list%n_strips) deallocate (list%box)
    end if
    if (.not. allocated(list%box)) allocate (list%box(4, list%n_strips))
    list%builds = list%builds + 1
  end subroutine build_neighbour_list

  !> The cells, at least reach wide, each particle is in, and the members of
  !> each cell in index order.
  subroutine bin_particles(length, length_y, reach, x, y, grid)
    real(dp), intent(in) :: length, length_y, reach
    real(dp), intent(in) :: x(:), y(:)
    type(cell_grid_t), intent(out) :: grid
    integer :: k, c, cx, cy, n
    integer, allocatable :: fill(:)

    n = size(x)
    associate (ncx => grid%ncx, ncy => grid%ncy)
      ncx = max(1, int(length / reach))
      grid%cell_w = length / ncx
      grid%wrap_y = length_y > 0
      if (grid%wrap_y) then
        grid%y_min = 0
        ncy = max(1, int(length_y / reach))
        grid%cell_h = length_y / ncy
      else
        grid%y_min = minval(y)
        ncy = max(1, int((maxval(y) - grid%y_min) / reach) + 1)
        grid%cell_h = reach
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
    end associate
  end subroutine bin_particles

  !> The neighbours of particle i: counted, or (fill) also stored in its row.
  integer function scan_particle(i, all_pair, grid, length, reach, x, y, kind, list, fill) &
      result(found)
    integer, intent(in) :: i
    logical, intent(in) :: all_pair, fill
    type(cell_grid_t), intent(in) :: grid
    real(dp), intent(in) :: length, reach, x(:), y(:)
    integer, intent(in) :: kind(:)
    type(neighbour_list_t), intent(inout) :: list
    integer :: j, m, r, cx, cy, ox, oy, ccx, ccy, cell
    integer :: columns(3), n_columns, rows(3), n_rows

    found = 0
    if (all_pair) then
      do j = 1, size(x)
        call consider(j)
      end do
      return
    end if
    cx = mod(grid%cell_of(i) - 1, grid%ncx)
    cy = (grid%cell_of(i) - 1) / grid%ncx
    ! Distinct neighbouring columns (fewer than 3 columns wrap onto themselves).
    n_columns = 0
    do ox = -1, 1
      ccx = modulo(cx + ox, grid%ncx)
      if (any(columns(:n_columns) == ccx)) cycle
      n_columns = n_columns + 1
      columns(n_columns) = ccx
    end do
    ! Distinct neighbouring rows: clipped at the ends, or wrapped with periodic y.
    n_rows = 0
    do oy = -1, 1
      ccy = cy + oy
      if (grid%wrap_y) then
        ccy = modulo(ccy, grid%ncy)
      else if (ccy < 0 .or. ccy >= grid%ncy) then
        cycle
      end if
      if (any(rows(:n_rows) == ccy)) cycle
      n_rows = n_rows + 1
      rows(n_rows) = ccy
    end do
    do r = 1, n_rows
      ccy = rows(r)
      do m = 1, n_columns
        cell = 1 + columns(m) + grid%ncx * ccy
        do j = grid%cell_start(cell), grid%cell_start(cell + 1) - 1
          call consider(grid%cell_members(j))
        end do
      end do
    end do

  contains

    !> j is a neighbour of i if it is within reach and one of the two is a
    !> fluid particle.
    subroutine consider(j)
      integer, intent(in) :: j
      real(dp) :: dx, dy
      if (j == i) return
      if (kind(i) /= fluid .and. kind(j) /= fluid) return
      dx = minimum_image(x(i) - x(j), length)
      dy = y(i) - y(j)
      if (list%length_y > 0) dy = minimum_image(dy, list%length_y)
      if (dx * dx + dy * dy >= reach * reach) return
      found = found + 1
      if (fill) list%index(list%start(i) + found - 1) = j
    end subroutine consider

  end function scan_particle

  !> The rows' offsets from their lengths, and room for the entries (1/8
  !> more, so that a list rebuilt a little longer need not reallocate).
  subroutine lay_out_rows(counts, list)
    integer, intent(in) :: counts(:)
    type(neighbour_list_t), intent(inout) :: list
    integer :: i, n, total

    n = size(counts)
    if (allocated(list%start)) then
      if (size(list%start) /= n + 1) deallocate (list%start)
    end if
    if (.not. allocated(list%start)) allocate (list%start(n + 1))
    list%start(1) = 1
    do i = 1, n
      list%start(i + 1) = list%start(i) + counts(i)
    end do
    total = list%start(n + 1) - 1
    if (allocated(list%index)) then
      if (size(list%index) < total) deallocate (list%index)
    end if
    if (.not. allocated(list%index)) allocate (list%index(max(total, 1) + total / 8))
  end subroutine lay_out_rows

  !> split, upper_base and partner (see the module header), by binary
  !> search in the sorted rows.
  subroutine find_pair_partners(list)
    type(neighbour_list_t), intent(inout) :: list
    integer :: i, k, j, lo, hi, mid, n

    n = size(list%start) - 1
    if (allocated(list%split)) then
      if (size(list%split) /= n) deallocate (list%split, list%upper_base)
    end if
    if (.not. allocated(list%split)) allocate (list%split(n), list%upper_base(n + 1))
    if (allocated(list%partner)) then
      if (size(list%partner) < size(list%index)) deallocate (list%partner)
    end if
    if (.not. allocated(list%partner)) allocate (list%partner(size(list%index)))
    !$omp parallel do schedule(static) private(k) if (n >= parallel_min_particles)
    do i = 1, n
      list%split(i) = list%start(i + 1)
      do k = list%start(i), list%start(i + 1) - 1
        if (list%index(k) > i) then
          list%split(i) = k
          exit
        end if
      end do
    end do
    !$omp end parallel do
    list%upper_base(1) = 1
    do i = 1, n
      list%upper_base(i + 1) = list%upper_base(i) + list%start(i + 1) - list%split(i)
    end do
    list%n_pairs = list%upper_base(n + 1) - 1
    !$omp parallel do schedule(static) private(k, j, lo, hi, mid) &
    !$omp&   if (n >= parallel_min_particles)
    do i = 1, n
      do k = list%start(i), list%split(i) - 1
        j = list%index(k)
        ! i is in j's sorted row, above j: find it.
        lo = list%split(j)
        hi = list%start(j + 1) - 1
        do while (lo < hi)
          mid = (lo + hi) / 2
          if (list%index(mid) < i) then
            lo = mid + 1
          else
            hi = mid
          end if
        end do
        list%partner(k) = list%upper_base(j) + lo - list%split(j)
      end do
    end do
    !$omp end parallel do
  end subroutine find_pair_partners

  !> A bound on how far two particles that may now be within `cutoff` of
  !> each other have moved relative to each other since the list was built.
  !> The list holds every pair within reach = cutoff + skin at the build, so
  !> while this stays below the skin no pair within cutoff is missing: a
  !> pair left out was farther than reach in every periodic image, and its
  !> separation has changed by at most its relative displacement.
  !>
  !> The particles are binned by their y at the build into strips; each
  !> strip's displacements (x unwrapped with the periods crossed) span a box.
  !> Two particles can be within cutoff now only if their strips lie within
  !> cutoff + 2 max|dy| + one strip of each other; for each such pair of
  !> strips the largest distance between their boxes bounds the relative
  !> displacement of their particles. In a shear flow the rows move as
  !> wholes, each strip's box stays small, and the bound is the sliding of
  !> rows a support apart, not the rows' own travel.
  real(dp) function relative_displacement(list, length, cutoff, x, y, wraps, wraps_y) &
      result(d)
    type(neighbour_list_t), intent(inout) :: list
    real(dp), intent(in) :: length, cutoff
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: wraps(:), wraps_y(:)
    real(dp) :: dx, dy, dy_max, ex, ey, d2
    integer :: i, s, t, k, reach_strips, last

    associate (box => list%box)
      box(1, :) = huge(1.0_dp); box(2, :) = -huge(1.0_dp)
      box(3, :) = huge(1.0_dp); box(4, :) = -huge(1.0_dp)
      dy_max = 0
      do i = 1, size(x)
        dx = (x(i) - list%x0(i)) + (wraps(i) - list%wraps0(i)) * length
        dy = (y(i) - list%y0(i)) + (wraps_y(i) - list%wraps_y0(i)) * list%length_y
        s = list%strip(i)
        box(1, s) = min(box(1, s), dx); box(2, s) = max(box(2, s), dx)
        box(3, s) = min(box(3, s), dy); box(4, s) = max(box(4, s), dy)
        dy_max = max(dy_max, abs(dy))
      end do
      reach_strips = int((cutoff + 2 * dy_max) / list%strip_width) + 1
      d2 = 0
      do s = 1, list%n_strips
        if (box(1, s) > box(2, s)) cycle               ! an empty strip
        ! The strips above s within reach; with periodic y they wrap round
        ! (every pair of strips once at most, all of them when few).
        last = min(list%n_strips, s + reach_strips)
        if (list%length_y > 0) last = s + min(reach_strips, list%n_strips - 1)
        do k = s, last
          t = modulo(k - 1, list%n_strips) + 1
          if (box(1, t) > box(2, t)) cycle
          ex = max(box(2, s) - box(1, t), box(2, t) - box(1, s))
          ey = max(box(4, s) - box(3, t), box(4, t) - box(3, s))
          d2 = max(d2, ex * ex + ey * ey)
        end do
      end do
    end associate
    d = sqrt(d2)
  end function relative_displacement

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

end module sph_neighbours
