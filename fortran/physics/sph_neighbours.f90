!> The neighbour list: who interacts with whom, in two relations
!> (docs/physics.md, "Neighbour search"), each in compressed rows
!> (relation_t: the neighbours of row i are index(start(i) : start(i+1) - 1),
!> sorted by particle index):
!>
!>   inner     fluid-fluid: each fluid particle's fluid neighbours;
!>   contact   fluid-solid: each fluid particle's solid neighbours, and the
!>             same pairs seen from the solids, of_solid (row a - n_fluid:
!>             solid particle a's fluid neighbours), which the wall rule and
!>             the forces on the solids sum over.
!>
!> The inner pairs are each evaluated once by the pair loops: split(i) is
!> the first entry of i's inner row with an index above i; the pairs (i, j >
!> i) are numbered upper_base(i) + (k - split(i)) for the entries k >=
!> split(i), and for an entry k of i's row with j = index(k) < i,
!> partner(k) is the number of the pair (j, i). A contact pair is numbered
!> by its entry in the contact rows.
!>
!> The lists hold every pair within `reach` of the search (sph_cell_search);
!> the time stepping builds them with reach = support + skin and rebuilds
!> them when the motion since could have brought a pair from beyond reach
!> within the support (sph_verlet).
module sph_neighbours
  use sph_kinds, only: dp
  use sph_threads, only: parallel_min_particles
  use sph_cell_search, only: cell_grid_t, bin_particles, scan_particle, sort_ints
  use sph_verlet, only: build_record_t, record_build
  implicit none
  private
  public :: relation_t, neighbour_list_t, build_neighbour_list

  type :: relation_t
    integer, allocatable :: start(:)     !< rows + 1 offsets into index
    integer, allocatable :: index(:)     !< neighbour indices
  end type relation_t

  type :: neighbour_list_t
    integer :: n_fluid = 0               !< fluid particles when it was built
    type(relation_t) :: inner            !< fluid-fluid
    integer, allocatable :: split(:)     !< first entry above i, per fluid particle
    integer, allocatable :: partner(:)   !< number of the reverse pair
    integer, allocatable :: upper_base(:) !< first pair number of each fluid particle
    integer :: n_pairs = 0               !< inner pairs (i, j > i)
    type(relation_t) :: contact          !< fluid-solid, by fluid particle
    type(relation_t) :: of_solid         !< the same pairs, by solid particle
    type(build_record_t) :: built        !< the positions of the build (sph_verlet)
    integer :: builds = 0                !< builds since the list was made
    !> Every neighbour of each particle, both relations' together in index
    !> order (a fluid particle's fluid neighbours, then its solid ones): the
    !> build packs the relations from it, and the density summation, which
    !> takes fluid and solid neighbours alike, sums over it.
    type(relation_t) :: all
    integer, allocatable :: rows(:, :)   !< scratch of the build: each particle's row
  end type neighbour_list_t

contains

  !> Builds the lists for the positions x, y (x in [0, length); y in
  !> [0, length_y) when length_y > 0, the period along y, else not periodic)
  !> of particles 1..n_fluid fluid and the rest solid; all_pair selects the
  !> paper's O(N^2) search. wraps, wraps_y and strip_width: for the record
  !> of the build (sph_verlet, record_build).
  subroutine build_neighbour_list(all_pair, length, length_y, reach, x, y, n_fluid, wraps, &
      wraps_y, strip_width, list)
    logical, intent(in) :: all_pair
    real(dp), intent(in) :: length, length_y, reach, strip_width
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: n_fluid, wraps(:), wraps_y(:)
    type(neighbour_list_t), intent(inout) :: list
    type(cell_grid_t) :: grid
    integer, allocatable :: counts(:)
    integer :: n, i, capacity

    n = size(x)
    list%n_fluid = n_fluid
    if (.not. all_pair) call bin_particles(length, length_y, reach, x, y, n_fluid, grid)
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
      counts(i) = scan_particle(i, all_pair, grid, length, length_y, reach, x, y, n_fluid, &
        list%rows(:, i))
      if (counts(i) <= capacity) call sort_ints(list%rows(:counts(i), i))
    end do
    !$omp end parallel do
    call lay_out_rows(counts, list%all)
    associate (all => list%all)
      if (maxval(counts) <= capacity) then
        !$omp parallel do schedule(static) if (n >= parallel_min_particles)
        do i = 1, n
          all%index(all%start(i):all%start(i + 1) - 1) = list%rows(:counts(i), i)
        end do
        !$omp end parallel do
      else
        !$omp parallel do schedule(static) if (n >= parallel_min_particles)
        do i = 1, n
          counts(i) = scan_particle(i, all_pair, grid, length, length_y, reach, x, y, &
            n_fluid, all%index(all%start(i):all%start(i + 1) - 1))
          call sort_ints(all%index(all%start(i):all%start(i + 1) - 1))
        end do
        !$omp end parallel do
        deallocate (list%rows)
        capacity = 0
        if (maxval(counts) <= 4 * (all%start(n + 1) - 1) / n + 16) &
          capacity = maxval(counts) + maxval(counts) / 4
        allocate (list%rows(capacity, n))
      end if
    end associate
    call split_relations(list)
    call find_pair_partners(list)
    call record_build(list%built, x, y, wraps, wraps_y, strip_width, length_y)
    list%builds = list%builds + 1
  end subroutine build_neighbour_list

  !> The rows' offsets from their lengths, and room for the entries (1/8
  !> more, so that a list rebuilt a little longer need not reallocate).
  subroutine lay_out_rows(counts, relation)
    integer, intent(in) :: counts(:)
    type(relation_t), intent(inout) :: relation
    integer :: i, n, total

    n = size(counts)
    if (allocated(relation%start)) then
      if (size(relation%start) /= n + 1) deallocate (relation%start)
    end if
    if (.not. allocated(relation%start)) allocate (relation%start(n + 1))
    relation%start(1) = 1
    do i = 1, n
      relation%start(i + 1) = relation%start(i) + counts(i)
    end do
    total = relation%start(n + 1) - 1
    if (allocated(relation%index)) then
      if (size(relation%index) < total) deallocate (relation%index)
    end if
    if (.not. allocated(relation%index)) allocate (relation%index(max(total, 1) + total / 8))
  end subroutine lay_out_rows

  !> The relations from the packed rows of every particle: a fluid
  !> particle's sorted row is its fluid neighbours (indices up to n_fluid)
  !> then its solid ones; a solid particle's row, its fluid neighbours.
  subroutine split_relations(list)
    type(neighbour_list_t), intent(inout) :: list
    integer, allocatable :: first_solid(:)
    integer :: i, k, nf, n

    nf = list%n_fluid
    n = size(list%all%start) - 1
    allocate (first_solid(nf))
    associate (all => list%all)
      do i = 1, nf
        first_solid(i) = all%start(i + 1)
        do k = all%start(i + 1) - 1, all%start(i), -1
          if (all%index(k) <= nf) exit
          first_solid(i) = k
        end do
      end do
      call lay_out_rows(first_solid - all%start(:nf), list%inner)
      call lay_out_rows(all%start(2:nf + 1) - first_solid, list%contact)
      call lay_out_rows(all%start(nf + 2:) - all%start(nf + 1:n), list%of_solid)
      !$omp parallel do schedule(static) if (n >= parallel_min_particles)
      do i = 1, nf
        list%inner%index(list%inner%start(i):list%inner%start(i + 1) - 1) &
          = all%index(all%start(i):first_solid(i) - 1)
        list%contact%index(list%contact%start(i):list%contact%start(i + 1) - 1) &
          = all%index(first_solid(i):all%start(i + 1) - 1)
      end do
      !$omp end parallel do
      k = all%start(n + 1) - all%start(nf + 1)
      list%of_solid%index(:k) = all%index(all%start(nf + 1):all%start(n + 1) - 1)
    end associate
  end subroutine split_relations

  !> split, upper_base and partner of the inner relation (see the module
  !> header), from its sorted rows.
  subroutine find_pair_partners(list)
    type(neighbour_list_t), intent(inout) :: list
    integer :: i, k, j, n
    integer, allocatable :: cursor(:)

    associate (start => list%inner%start, index => list%inner%index)
      n = size(start) - 1
      if (allocated(list%split)) then
        if (size(list%split) /= n) deallocate (list%split, list%upper_base)
      end if
      if (.not. allocated(list%split)) allocate (list%split(n), list%upper_base(n + 1))
      if (allocated(list%partner)) then
        if (size(list%partner) < size(index)) deallocate (list%partner)
      end if
      if (.not. allocated(list%partner)) allocate (list%partner(size(index)))
      !$omp parallel do schedule(static) private(k) if (n >= parallel_min_particles)
      do i = 1, n
        list%split(i) = start(i + 1)
        do k = start(i), start(i + 1) - 1
          if (index(k) > i) then
            list%split(i) = k
            exit
          end if
        end do
      end do
      !$omp end parallel do
      list%upper_base(1) = 1
      do i = 1, n
        list%upper_base(i + 1) = list%upper_base(i) + start(i + 1) - list%split(i)
      end do
      list%n_pairs = list%upper_base(n + 1) - 1
      ! The pairs (j, i > j) in order of j: in i's sorted row the entries
      ! below split(i) are those j in the same order, so a cursor per row
      ! finds each one's place (serial: the cursors are shared).
      cursor = start(:n)
      do j = 1, n
        do k = list%split(j), start(j + 1) - 1
          i = index(k)
          list%partner(cursor(i)) = list%upper_base(j) + k - list%split(j)
          cursor(i) = cursor(i) + 1
        end do
      end do
    end associate
  end subroutine find_pair_partners

end module sph_neighbours
