!> Neighbour lists, periodic along x, in compressed rows: the neighbours of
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
!> stepping builds with reach = support + skin and rebuilds only when a
!> particle has moved more than half the skin since (a Verlet list).
module sph_neighbours
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_particles, only: fluid
  use sph_periodic, only: minimum_image
  implicit none
  private
  public :: neighbour_list_t, build_neighbour_list, max_displacement

  type :: neighbour_list_t
    integer, allocatable :: start(:)     !< n + 1 offsets into index
    integer, allocatable :: index(:)     !< neighbour indices
    integer, allocatable :: split(:)     !< first entry above i, per particle
    integer, allocatable :: partner(:)   !< number of the reverse pair
    integer, allocatable :: upper_base(:) !< first pair number of each particle
    integer :: n_pairs = 0               !< pairs (i, j > i)
    real(dp), allocatable :: x0(:), y0(:) !< positions at the build
    integer :: longest = 0               !< most neighbours of one particle
    integer :: builds = 0                !< builds since the list was made
  end type neighbour_list_t

contains


  !> Builds the lists for the positions x, y (x in [0, length)).
  !> all_pair selects the paper's O(N^2) search.
  subroutine build_neighbour_list(all_pair, length, reach, x, y, kind, list)
    logical, intent(in) :: all_pair
    real(dp), intent(in) :: length, reach
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: kind(:)
    type(neighbour_list_t), intent(inout) :: list
    integer :: n, i, total
    integer, allocatable :: counts(:)
    ! Cell grid.
    integer :: ncx, ncy, c
    real(dp) :: cell_w, cell_h, y_min
    integer, allocatable :: cell_start(:), cell_members(:), cell_of(:)

    n = size(x)
    if (.not. allocated(list%start)) allocate (list%start(n + 1))
    if (size(list%start) /= n + 1) then
      deallocate (list%start)
      allocate (list%start(n + 1))
    end if
    allocate (counts(n))

    if (.not. all_pair) call bin_particles()

    ! Pass 1: count, pass 2: fill. Each particle is written by one thread.
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do i = 1, n
      counts(i) = scan_particle(i, .false.)
    end do
    !$omp end parallel do
    list%start(1) = 1
    do i = 1, n
      list%start(i + 1) = list%start(i) + counts(i)
    end do
    total = list%start(n + 1) - 1
    if (allocated(list%index)) then
      if (size(list%index) < total) deallocate (list%index)
    end if
    if (.not. allocated(list%index)) allocate (list%index(max(total, 1) + total / 8))
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do i = 1, n
      counts(i) = scan_particle(i, .true.)
      call sort_ints(list%index(list%start(i):list%start(i + 1) - 1))
    end do
    !$omp end parallel do
    call pair_partners()
    list%longest = maxval(list%start(2:) - list%start(:n))
    list%x0 = x
    list%y0 = y
    list%builds = list%builds + 1

  contains

    !> split and partner (see the module header), by binary search in the
    !> sorted lists.
    subroutine pair_partners()
      integer :: k, j, lo, hi, mid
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
          ! i is in j's sorted list, above j: find it.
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
    end subroutine pair_partners

    subroutine bin_particles()
      integer :: k, cx, cy
      integer, allocatable :: fill(:)

      ncx = max(1, int(length / reach))
      cell_w = length / ncx
      y_min = minval(y)
      ncy = max(1, int((maxval(y) - y_min) / reach) + 1)
      cell_h = reach
      allocate (cell_of(n), cell_start(ncx * ncy + 1), fill(ncx * ncy))
      fill = 0
      do k = 1, n
        cx = min(ncx - 1, max(0, int(x(k) / cell_w)))
        cy = min(ncy - 1, max(0, int((y(k) - y_min) / cell_h)))
        cell_of(k) = 1 + cx + ncx * cy
        fill(cell_of(k)) = fill(cell_of(k)) + 1
      end do
      cell_start(1) = 1
      do c = 1, ncx * ncy
        cell_start(c + 1) = cell_start(c) + fill(c)
      end do
      allocate (cell_members(n))
      fill = 0
      ! Particles enter their cell in index order.
      do k = 1, n
        c = cell_of(k)
        cell_members(cell_start(c) + fill(c)) = k
        fill(c) = fill(c) + 1
      end do
    end subroutine bin_particles

    !> Counts (fill = .false.) or stores the neighbours of particle i.
    integer function scan_particle(i, fill) result(found)
      integer, intent(in) :: i
      logical, intent(in) :: fill
      integer :: j, m, cx, cy, ox, oy, ccx, ccy, cell
      integer :: columns(3), n_columns

      found = 0
      if (all_pair) then
        do j = 1, n
          call consider(i, j, fill, found)
        end do
        return
      end if
      cx = mod(cell_of(i) - 1, ncx)
      cy = (cell_of(i) - 1) / ncx
      ! Distinct neighbouring columns (fewer than 3 columns wrap onto themselves).
      n_columns = 0
      do ox = -1, 1
        ccx = modulo(cx + ox, ncx)
        if (any(columns(:n_columns) == ccx)) cycle
        n_columns = n_columns + 1
        columns(n_columns) = ccx
      end do
      do oy = -1, 1
        ccy = cy + oy
        if (ccy < 0 .or. ccy >= ncy) cycle
        do m = 1, n_columns
          cell = 1 + columns(m) + ncx * ccy
          do j = cell_start(cell), cell_start(cell + 1) - 1
            call consider(i, cell_members(j), fill, found)
          end do
        end do
      end do

    end function scan_particle

    !> Counts j as a neighbour of i if it is within reach (and stores it).
    subroutine consider(i, j, fill, found)
      integer, intent(in) :: i, j
      logical, intent(in) :: fill
      integer, intent(inout) :: found
      real(dp) :: dx, dy
      if (j == i) return
      if (kind(i) /= fluid .and. kind(j) /= fluid) return
      dx = minimum_image(x(i) - x(j), length)
      dy = y(i) - y(j)
      if (dx * dx + dy * dy >= reach * reach) return
      found = found + 1
      if (fill) list%index(list%start(i) + found - 1) = j
    end subroutine consider

  end subroutine build_neighbour_list

  !> Largest distance any particle has moved since the list was built.
  real(dp) function max_displacement(list, length, x, y) result(d)
    type(neighbour_list_t), intent(in) :: list
    real(dp), intent(in) :: length
    real(dp), intent(in) :: x(:), y(:)
    real(dp) :: d2
    integer :: i

    d2 = 0
    !$omp parallel do schedule(static) reduction(max: d2) &
    !$omp&   if (size(x) >= parallel_min_particles)
    do i = 1, size(x)
      d2 = max(d2, minimum_image(x(i) - list%x0(i), length)**2 &
        + (y(i) - list%y0(i))**2)
    end do
    !$omp end parallel do
    d = sqrt(d2)
  end function max_displacement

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
