!> When a Verlet list must be rebuilt (docs/physics.md, "Neighbour
!> search"): the list is built with reach = support + skin and holds every
!> pair within the support until two particles that may be neighbours have
!> moved by more than the skin relative to each other since the build, in a
!> way that could bring them within the support. The build's record keeps
!> the positions then, binned into strips along y (rows that slide past
!> each other in a shear flow keep the list far longer than a bound on each
!> particle's own displacement would), and list_still_valid tests the
!> record against the positions now.
module sph_verlet
  use sph_kinds, only: dp
  implicit none
  private
  public :: build_record_t, record_build, list_still_valid, skin_used, tuned_skin

  !> The positions of a build and what the rebuild test keeps between steps.
  type :: build_record_t
    real(dp), allocatable :: x0(:), y0(:) !< positions at the build
    integer, allocatable :: wraps0(:)    !< periods crossed along x, at the build
    integer, allocatable :: wraps_y0(:)  !< periods crossed along y, at the build
    integer, allocatable :: strip(:)     !< the strip of y (of strip_width) at the build
    real(dp) :: strip_width = 0, y_low = 0, length_y = 0
    integer :: n_strips = 0
    !> The box of the displacements of each strip's particles (scratch).
    real(dp), allocatable :: box(:, :)   !< (4, n_strips): x low, x high, y low, y high
    !> Each strip's particles' lowest and highest y at the build.
    real(dp), allocatable :: strip_extent(:, :)  !< (2, n_strips)
    !> The calm test of list_still_valid: the positions when it began, how
    !> far a particle may move from them, and the steps it has lasted.
    real(dp), allocatable :: x_seen(:), y_seen(:)
    integer, allocatable :: wraps_seen(:), wraps_y_seen(:)
    real(dp) :: calm_margin = 0
    logical :: calm = .false.            !< the calm test is on
    logical :: calm_worth = .true.       !< try it again (the last lasted calm_min_steps)
    integer :: calm_steps = 0
  end type build_record_t

  !> The calm test is tried again after one that lasted this many steps.
  integer, parameter :: calm_min_steps = 4

  !> A build of the list costs about this many steps' pair passes
  !> (measured with perf on the sheared 20 x 40 lattice: 1.6-3.5 over the schemes of Re 0.1
  !> and Re 100); tuned_skin weighs the rebuilds with it.
  real(dp), parameter :: rebuild_cost_in_steps = 2.5_dp

contains

  !> Records a build at the positions x, y (with the periods each particle
  !> has crossed, wraps and wraps_y, so that displacements since are known
  !> however far a row travels): the particles binned into strips of y of
  !> strip_width (the lattice spacing: a lattice row a strip), wrapping
  !> round the period length_y when it is > 0.
  subroutine record_build(record, x, y, wraps, wraps_y, strip_width, length_y)
    type(build_record_t), intent(inout) :: record
    real(dp), intent(in) :: x(:), y(:), strip_width, length_y
    integer, intent(in) :: wraps(:), wraps_y(:)
    integer :: i

    record%length_y = length_y
    record%x0 = x
    record%y0 = y
    record%wraps0 = wraps
    record%wraps_y0 = wraps_y
    record%strip_width = strip_width
    record%y_low = minval(y)
    if (length_y > 0) record%y_low = 0
    record%strip = 1 + int((y - record%y_low) / strip_width)
    record%n_strips = maxval(record%strip)
    if (length_y > 0) then
      ! Strips of a whole number spanning the period, so that they wrap.
      record%n_strips = max(1, int(length_y / strip_width))
      record%strip_width = length_y / record%n_strips
      record%strip = min(record%n_strips, 1 + int(y / record%strip_width))
    end if
    if (allocated(record%box)) then
      if (size(record%box, 2) /= record%n_strips) deallocate (record%box, record%strip_extent)
    end if
    if (.not. allocated(record%box)) &
      allocate (record%box(4, record%n_strips), record%strip_extent(2, record%n_strips))
    record%strip_extent(1, :) = huge(1.0_dp)
    record%strip_extent(2, :) = -huge(1.0_dp)
    do i = 1, size(x)
      associate (extent => record%strip_extent(:, record%strip(i)))
        extent(1) = min(extent(1), y(i))
        extent(2) = max(extent(2), y(i))
      end associate
    end do
    record%calm = .false.
    record%calm_worth = .true.
  end subroutine record_build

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
  logical function list_still_valid(record, length, cutoff, skin, x, y, wraps, wraps_y, used) &
      result(valid)
    type(build_record_t), intent(inout) :: record
    real(dp), intent(in) :: length, cutoff, skin
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: wraps(:), wraps_y(:)
    real(dp), intent(out) :: used
    real(dp) :: margin, dx, dy, moved2
    integer :: i

    used = -1
    if (record%calm) then
      moved2 = 0
      do i = 1, size(x)
        dx = moved_by(x(i), record%x_seen(i), wraps(i) - record%wraps_seen(i), length)
        dy = moved_by(y(i), record%y_seen(i), wraps_y(i) - record%wraps_y_seen(i), record%length_y)
        moved2 = max(moved2, dx * dx + dy * dy)
      end do
      valid = moved2 <= record%calm_margin**2
      if (valid) then
        record%calm_steps = record%calm_steps + 1
        return
      end if
      record%calm = .false.
      record%calm_worth = record%calm_steps >= calm_min_steps
    end if
    used = skin_used(record, length, cutoff, x, y, wraps, wraps_y)
    valid = used <= skin
    if (.not. (valid .and. record%calm_worth)) return
    margin = (skin - used) / 4
    record%calm_worth = .false.
    if (.not. (margin > 0)) return
    if (skin_used(record, length, cutoff + 2 * margin, x, y, wraps, wraps_y) > skin - 2 * margin) &
      return
    record%calm = .true.
    record%calm_worth = .true.
    record%calm_margin = margin
    record%calm_steps = 0
    record%x_seen = x
    record%y_seen = y
    record%wraps_seen = wraps
    record%wraps_y_seen = wraps_y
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
  real(dp) function skin_used(record, length, cutoff, x, y, wraps, wraps_y) result(used)
    type(build_record_t), intent(inout) :: record
    real(dp), intent(in) :: length, cutoff
    real(dp), intent(in) :: x(:), y(:)
    integer, intent(in) :: wraps(:), wraps_y(:)
    real(dp) :: dx, dy, dy_max, ex, ey, gap, shift, farthest
    integer :: i, s, t, k, reach_strips, last

    associate (box => record%box, extent => record%strip_extent)
      box(1, :) = huge(1.0_dp); box(2, :) = -huge(1.0_dp)
      box(3, :) = huge(1.0_dp); box(4, :) = -huge(1.0_dp)
      dy_max = 0
      do i = 1, size(x)
        dx = moved_by(x(i), record%x0(i), wraps(i) - record%wraps0(i), length)
        dy = moved_by(y(i), record%y0(i), wraps_y(i) - record%wraps_y0(i), record%length_y)
        s = record%strip(i)
        box(1, s) = min(box(1, s), dx); box(2, s) = max(box(2, s), dx)
        box(3, s) = min(box(3, s), dy); box(4, s) = max(box(4, s), dy)
        dy_max = max(dy_max, abs(dy))
      end do
      reach_strips = int((cutoff + 2 * dy_max) / record%strip_width) + 1
      farthest = cutoff
      do s = 1, record%n_strips
        if (box(1, s) > box(2, s)) cycle               ! an empty strip
        ! The strips above s within reach; with periodic y they wrap round
        ! (every pair of strips once at most, all of them when few).
        last = min(record%n_strips, s + reach_strips)
        if (record%length_y > 0) last = s + min(reach_strips, record%n_strips - 1)
        do k = s, last
          t = modulo(k - 1, record%n_strips) + 1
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
          if (k > record%n_strips) shift = record%length_y
          gap = extent(1, t) + shift - extent(2, s)
          if (record%length_y > 0) &
            gap = min(gap, extent(1, s) + record%length_y - shift - extent(2, t))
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

end module sph_verlet
