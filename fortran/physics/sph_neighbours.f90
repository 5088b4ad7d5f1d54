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
!> and a cell-linked list, O(N), with cells a fraction of `reach`. The time
!> stepping builds with reach = support + skin and rebuilds only when two
!> particles that may be neighbours have moved by more than the skin
!> relative to each other since, in a way that could bring them within the
!> support (a Verlet list; skin_used: rows that slide past each other in a
!> shear flow keep the list far longer than a bound on each particle's own
!> displacement would).
module sph_neighbours
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_particles, only: fluid
  use sph_periodic, only: minimum_image
  implicit none
  private
  public :: neighbour_list_t, build_neighbour_list, list_still_valid, skin_used, tuned_skin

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
    integer, allocatable :: rows(:, :)   !< scratch of the build: each particle's neighbours
    real(dp) :: strip_width = 0, y_low = 0, length_y = 0
    integer :: n_strips = 0
    !> The box of the displacements of each strip's particles (scratch).
    real(dp), allocatable :: box(:, :)   !< (4, n_strips): x low, x high, y low, y high
    !> Each strip's particles' lowest and highest y at the build.
    real(dp), allocatable :: strip_extent(:, :)  !< (2, n_strips)
    integer :: builds = 0                !< builds since the list was made
    !> The calm test of list_still_valid: the positions when it began, how
    !> far a particle may move from them, and the steps it has lasted.
    real(dp), allocatable :: x_seen(:), y_seen(:)
    integer, allocatable :: wraps_seen(:), wraps_y_seen(:)
    real(dp) :: calm_margin = 0
    logical :: calm = .false.            !< the calm test is on
    logical :: calm_worth = .true.       !< try it again (the last lasted calm_min_steps)
    integer :: calm_steps = 0
  end type neighbour_list_t

  !> The calm test is tried again after one that lasted this many steps.
  integer, parameter :: calm_min_steps = 4

  !> A build of the list costs about this many steps' pair passes
  !> (measured with perf on the sheared 20 x 40 lattice: 1.6-3.5 over the schemes of Re 0.1
  !> and Re 100); tuned_skin weighs the rebuilds with it.
  real(dp), parameter :: rebuild_cost_in_steps = 2.5_dp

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

  !> The cell grid of a build: ncx x ncy cells (at least reach / cells_along_x by reach / cells_along_y), the
  !> cell of each particle and each cell's members.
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
    integer :: n, i, capacity

    n = size(x)
    list%length_y = length_y
    if (.not. all_pair) call bin_particles(length, length_y, reach, x, y, kind, grid)
    ! One scan of each particle's neighbours into its own row of the
    ! scratch (written by one thread, sorted there), then the rows packed.
    ! The scratch keeps the room of the last build; if a particle has more
    ! neighbours than that (the first build: no room) the scan only counted
    ! them, and a second scan writes straight into the packed rows. The
    ! room for the next build is then the most found and a quarter more,
    ! unless that is far above the mean (a clump in a run going unstable):
    ! the scratch would grow as n times the clump.
    allocate (counts(n))
    capacity = 0
    if (allocated(list%rows)) then
      if (size(list%rows, 2) == n) capacity = size(list%rows, 1)
      if (size(list%rows, 2) /= n) deallocate (list%rows)
    end if
    if (.not. allocated(list%rows)) allocate (list%rows(capacity, n))
    !$omp parallel do schedule(static) if (n >= parallel_min_particles)
    do i = 1, n
      counts(i) = scan_particle(i, all_pair, grid, length, reach, x, y, kind, list%length_y, &
        list%rows(:, i))
      if (counts(i) <= capacity) call sort_ints(list%rows(:counts(i), i))
    end do
    !$omp end parallel do
    call lay_out_rows(counts, list)
    if (maxval(counts) <= capacity) then
      !$omp parallel do schedule(static) if (n >= parallel_min_particles)
      do i = 1, n
        list%index(list%start(i):list%start(i + 1) - 1) = list%rows(:counts(i), i)
      end do
      !$omp end parallel do
    else
      !$omp parallel do schedule(static) if (n >= parallel_min_particles)
      do i = 1, n
        counts(i) = scan_particle(i, all_pair, grid, length, reach, x, y, kind, &
          list%length_y, list%index(list%start(i):list%start(i + 1) - 1))
        call sort_ints(list%index(list%start(i):list%start(i + 1) - 1))
      end do
      !$omp end parallel do
      deallocate (list%rows)
      capacity = 0
      if (maxval(counts) <= 4 * (list%start(n + 1) - 1) / n + 16) &
        capacity = maxval(counts) + maxval(counts) / 4
      allocate (list%rows(capacity, n))
    end if
    call find_pair_partners(list)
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
      if (size(list%box, 2) /= list%n_strips) deallocate (list%box, list%strip_extent)
    end if
    if (.not. allocated(list%box)) &
      allocate (list%box(4, list%n_strips), list%strip_extent(2, list%n_strips))
    list%strip_extent(1, :) = huge(1.0_dp)
    list%strip_extent(2, :) = -huge(1.0_dp)
    do i = 1, n
      associate (extent => list%strip_extent(:, list%strip(i)))
        extent(1) = min(extent(1), y(i))
        extent(2) = max(extent(2), y(i))
      end associate
    end do
    list%builds = list%builds + 1
    list%calm = .false.
    list%calm_worth = .true.
  end subroutine build_neighbour_list

  !> The cells (at least reach / cells_along_x by reach / cells_along_y) each
  !> particle is in, and the members of
  !> each cell in index order.
  subroutine bin_particles(length, length_y, reach, x, y, kind, grid)
    real(dp), intent(in) :: length, length_y, reach
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: kind(:)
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
      grid%member_fluid = kind(grid%cell_members) == fluid
    end associate
  end subroutine bin_particles

  !> The neighbours of particle i: counted, the first size(row) stored in row.
  integer function scan_particle(i, all_pair, grid, length, reach, x, y, kind, length_y, row) &
      result(found)
    integer, intent(in) :: i
    logical, intent(in) :: all_pair
    type(cell_grid_t), intent(in) :: grid
    real(dp), intent(in) :: length, reach, x(:), y(:), length_y
    integer, intent(in) :: kind(:)
    integer, intent(out) :: row(:)
    integer :: j, m, r, cx, cy, o, ccx, ccy, first, last, p
    integer :: columns(2 * cells_along_x + 1), n_columns, rows(2 * cells_along_y + 1), n_rows
    real(dp) :: reach2, xi, yi, dx, dy
    logical :: fluid_i

    found = 0
    reach2 = reach * reach
    xi = x(i); yi = y(i)
    fluid_i = kind(i) == fluid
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
          dx = minimum_image(xi - grid%member_x(p), length)
          dy = yi - grid%member_y(p)
          if (length_y > 0) dy = minimum_image(dy, length_y)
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
      if (.not. fluid_i .and. kind(j) /= fluid) return
      dx = minimum_image(xi - x(j), length)
      dy = yi - y(j)
      if (length_y > 0) dy = minimum_image(dy, length_y)
      if (.not. (dx * dx + dy * dy < reach2)) return   ! a NaN is no neighbour
      found = found + 1
      if (found <= size(row)) row(found) = j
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

  !> split, upper_base and partner (see the module header), from the sorted
  !> rows.
  subroutine find_pair_partners(list)
    type(neighbour_list_t), intent(inout) :: list
    integer :: i, k, j, n
    integer, allocatable :: cursor(:)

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
    ! The pairs (j, i > j) in order of j: in i's sorted row the entries
    ! below split(i) are those j in the same order, so a cursor per row
    ! finds each one's place (serial: the cursors are shared).
    cursor = list%start(:n)
    do j = 1, n
      do k = list%split(j), list%start(j + 1) - 1
        i = list%index(k)
        list%partner(cursor(i)) = list%upper_base(j) + k - list%split(j)
        cursor(i) = cursor(i) + 1
      end do
    end do
  end subroutine find_pair_partners

  !> Whether the list holds every pair now within `cutoff` (skin_used at
  !> most skin), with `used` the skin used, or -1 where a cheaper test
  !> sufficed: once skin_used is known at some step, a particle that has
  !> moved at most m since then is within cutoff of another only if the two
  !> were within cutoff + 2 m at that step, so if skin_used for cutoff + 2 m
  !> was at most skin - 2 m the list stays valid while every particle stays
  !> within m of where it was (one pass over the particles, no pairs of
  !> strips). m is a quarter of the skin left. In slow flows (the paper's)
  !> that test lasts hundreds of steps; where particles move farther than m
  !> in a few steps (Re 100) it is not tried again until the next build.
  !> The two tests are sufficient conditions of their own, so the calm one
  !> may keep a list a few steps longer than skin_used alone would; which
  !> test ran changes no number.
  logical function list_still_valid(list, length, cutoff, skin, x, y, wraps, wraps_y, used) &
      result(valid)
    type(neighbour_list_t), intent(inout) :: list
    real(dp), intent(in) :: length, cutoff, skin
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: wraps(:), wraps_y(:)
    real(dp), intent(out) :: used
    real(dp) :: margin, dx, dy, moved2
    integer :: i

    used = -1
    if (list%calm) then
      moved2 = 0
      do i = 1, size(x)
        dx = moved_by(x(i), list%x_seen(i), wraps(i) - list%wraps_seen(i), length)
        dy = moved_by(y(i), list%y_seen(i), wraps_y(i) - list%wraps_y_seen(i), list%length_y)
        moved2 = max(moved2, dx * dx + dy * dy)
      end do
      valid = moved2 <= list%calm_margin**2
      if (valid) then
        list%calm_steps = list%calm_steps + 1
        return
      end if
      list%calm = .false.
      list%calm_worth = list%calm_steps >= calm_min_steps
    end if
    used = skin_used(list, length, cutoff, x, y, wraps, wraps_y)
    valid = used <= skin
    if (.not. (valid .and. list%calm_worth)) return
    margin = (skin - used) / 4
    list%calm_worth = .false.
    if (.not. (margin > 0)) return
    if (skin_used(list, length, cutoff + 2 * margin, x, y, wraps, wraps_y) > skin - 2 * margin) &
      return
    list%calm = .true.
    list%calm_worth = .true.
    list%calm_margin = margin
    list%calm_steps = 0
    list%x_seen = x
    list%y_seen = y
    list%wraps_seen = wraps
    list%wraps_y_seen = wraps_y
  end function list_still_valid

  !> How much of the skin the motion since the build has used: the list
  !> holds every pair within reach = cutoff + skin at the build, and stays
  !> valid while this is at most the skin. It is S - cutoff, with S a bound
  !> on the separation at the build of any two particles that may now be
  !> within `cutoff` of each other (docs/physics.md, "Neighbour search").
  !>
  !> The particles are binned by their y at the build into strips; each
  !> strip's displacements (x unwrapped with the periods crossed) span a box.
  !> Two particles can be within cutoff now only if their strips lie within
  !> cutoff + 2 max|dy| + one strip of each other. For such a pair of strips
  !> the boxes bound the relative displacement (|dx_ij| <= ex, |dy_ij| <= ey),
  !> and the strips' extents in y at the build bound the separation across,
  !> |y_ij| >= a. A pair now within cutoff was at the build within cutoff of
  !> the box [-ex, ex] x [-ey, ey], and at least a apart in y: its
  !> separation then was at most the farthest point of that rounded box
  !> above the line y = a (strip_pair_reach). In a shear flow the rows move
  !> as wholes and each strip's box stays small; rows a support apart slide
  !> the most but must come nearly level to be neighbours, so the bound is
  !> set by rows about 0.7 support apart (without the strips' extents, by
  !> the sliding of the farthest rows: the list would last 2.5 times less).
  real(dp) function skin_used(list, length, cutoff, x, y, wraps, wraps_y) result(used)
    type(neighbour_list_t), intent(inout) :: list
    real(dp), intent(in) :: length, cutoff
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: wraps(:), wraps_y(:)
    real(dp) :: dx, dy, dy_max, ex, ey, gap, shift, farthest
    integer :: i, s, t, k, reach_strips, last

    associate (box => list%box, extent => list%strip_extent)
      box(1, :) = huge(1.0_dp); box(2, :) = -huge(1.0_dp)
      box(3, :) = huge(1.0_dp); box(4, :) = -huge(1.0_dp)
      dy_max = 0
      do i = 1, size(x)
        dx = moved_by(x(i), list%x0(i), wraps(i) - list%wraps0(i), length)
        dy = moved_by(y(i), list%y0(i), wraps_y(i) - list%wraps_y0(i), list%length_y)
        s = list%strip(i)
        box(1, s) = min(box(1, s), dx); box(2, s) = max(box(2, s), dx)
        box(3, s) = min(box(3, s), dy); box(4, s) = max(box(4, s), dy)
        dy_max = max(dy_max, abs(dy))
      end do
      reach_strips = int((cutoff + 2 * dy_max) / list%strip_width) + 1
      farthest = cutoff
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
          ! |(ex, ey)| + cutoff bounds strip_pair_reach: no need to work it
          ! out if that is no farther than the farthest so far (most pairs
          ! of strips, and no square root for them).
          if (ex * ex + ey * ey <= (farthest - cutoff)**2) cycle
          ! The gap in y between the strips' particles at the build: up
          ! from s to t, and with periodic y also down (round the period).
          shift = 0
          if (k > list%n_strips) shift = list%length_y
          gap = extent(1, t) + shift - extent(2, s)
          if (list%length_y > 0) &
            gap = min(gap, extent(1, s) + list%length_y - shift - extent(2, t))
          farthest = max(farthest, strip_pair_reach(cutoff, ex, ey, max(0.0_dp, gap)))
        end do
      end do
    end associate
    used = farthest - cutoff
  end function skin_used

  !> How far a coordinate has moved from `before` to `now` (both within the
  !> period), having crossed the period `crossed` times since (sph_periodic).
  pure real(dp) function moved_by(now, before, crossed, period) result(moved)
    real(dp), intent(in) :: now, before, period
    integer, intent(in) :: crossed
    moved = (now - before) + crossed * period
  end function moved_by

  !> The farthest point from the origin of the box [-ex, ex] x [-ey, ey]
  !> grown by `cutoff` (a rounded rectangle), among its points with |y| >=
  !> gap; cutoff if there are none. Its corner arc is centred at (ex, ey);
  !> along the arc at angle theta the distance squared is
  !> ex^2 + ey^2 + cutoff^2 + 2 cutoff (ex cos theta + ey sin theta),
  !> largest at theta* = atan2(ey, ex) (the farthest point of the whole
  !> shape, |(ex, ey)| + cutoff), and the straight sides are nearer than
  !> the arc's ends. The line |y| = gap cuts the arc at sin theta =
  !> (gap - ey) / cutoff: above theta*, the farthest point is there.
  pure real(dp) function strip_pair_reach(cutoff, ex, ey, gap) result(farthest)
    real(dp), intent(in) :: cutoff, ex, ey, gap
    real(dp) :: corner, sin_cut
    farthest = cutoff
    if (gap > ey + cutoff) return                    ! no pair can be within cutoff
    corner = sqrt(ex * ex + ey * ey)
    sin_cut = max(0.0_dp, (gap - ey) / cutoff)
    if (ey >= sin_cut * corner) then                 ! theta* at or above the cut
      farthest = corner + cutoff
    else
      ! Near the arc's top, cos theta = sqrt(1 - sin^2) carries the rounding
      ! of sin_cut up to about 1.5e-8 absolute: a margin of 1e-7 ex (and a
      ! few roundings of the whole) keeps the bound above the true one.
      farthest = sqrt(corner**2 + cutoff**2 &
        + 2 * cutoff * (ex * sqrt(max(0.0_dp, 1 - sin_cut**2)) + ey * sin_cut)) &
        + 1.0e-7_dp * ex + 1.0e-14_dp * cutoff
    end if
  end function strip_pair_reach

  !> The skin that makes a step cheapest for a relative displacement of
  !> `rate` (m) per step, within [lowest, highest]: a larger skin lengthens
  !> the pair passes, in proportion to the pairs within reach, (R / s)^2
  !> with R = cutoff + skin, and is rebuilt every skin / rate steps, each
  !> build costing rebuild_cost_in_steps steps. The cost per step
  !>   (1 + skin / cutoff)^2 + rebuild_cost_in_steps rate / skin
  !> is least where 2 (cutoff + skin) skin^2 = rebuild_cost_in_steps rate cutoff^2
  !> (docs/physics.md, "Neighbour search"), found by bisection (the left
  !> side grows with the skin).
  pure real(dp) function tuned_skin(cutoff, rate, lowest, highest) result(skin)
    real(dp), intent(in) :: cutoff, rate, lowest, highest
    real(dp) :: lo, hi, target
    integer :: k
    target = rebuild_cost_in_steps * rate * cutoff**2
    if (2 * (cutoff + lowest) * lowest**2 >= target) then
      skin = lowest
    else if (2 * (cutoff + highest) * highest**2 <= target) then
      skin = highest
    else
      lo = lowest; hi = highest
      do k = 1, 40
        skin = 0.5_dp * (lo + hi)
        if (2 * (cutoff + skin) * skin**2 < target) then
          lo = skin
        else
          hi = skin
        end if
      end do
      skin = 0.5_dp * (lo + hi)
    end if
  end function tuned_skin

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
