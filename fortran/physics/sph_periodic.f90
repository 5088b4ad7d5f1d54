!> The channel is periodic along x with period `length` (and, with
!> periodic_y, along y with period height): positions are kept in
!> [0, length) and separations are taken to the nearest image.
!>
!> The one rule for periodic images (docs/physics.md, "Periodic images"):
!> the separation of two particles is that of the nearest image
!> (separation), and where the period along x is shorter than twice the
!> support (`images` > 0: the one-column lattice) every image m of it with
!> |m| <= images counts too, each carrying the particle's state (image
!> terms beyond the support are exact zeros; where the period is at least
!> twice the support, images = 0 and the nearest image is the only one).
!> Every loop over pairs follows it. A shape takes the nearest image of a
!> point to its reference point (sph_shapes): right for a body within half
!> a period of that point, which the checks give a shape centred on it (a
!> circle: a diameter of at most the period less dx).
module sph_periodic
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  implicit none
  private
  public :: periodic_box_t, wrapping_t, wrap_periodic, image_count, separation, &
    wrapping_near, wrap_everywhere, lattice_box, cell_box

  !> The periods of the box the particles live in.
  type :: periodic_box_t
    real(dp) :: length = 0      !< the period along x (every scene is periodic along x)
    real(dp) :: length_y = 0    !< the period along y; 0: walls across y (not periodic)
    integer :: images = 0       !< further images each way along x within the support
  end type periodic_box_t

  !> Along which periodic directions a separation may need the wrap to the
  !> nearest image (wrapping_near): everywhere but where the particle is far
  !> from the period's ends.
  type :: wrapping_t
    logical :: x = .true., y = .false.
    logical :: any = .true.   !< x or y (one test for a particle far from the ends)
  end type wrapping_t

contains

  !> The periods of the lattice a run steps: nx columns or one (then with
  !> its images along x), and the height with periodic_y.
  pure function lattice_box(c) result(box)
    type(case_t), intent(in) :: c
    type(periodic_box_t) :: box
    box%length = c%period
    box%length_y = c%period_y
    box%images = c%images
  end function lattice_box

  !> The periods of the case's whole cell, where its solids' shapes live:
  !> the length (a scene with a body steps every column) and, with
  !> periodic_y, the height.
  pure function cell_box(c) result(box)
    type(case_t), intent(in) :: c
    type(periodic_box_t) :: box
    box%length = c%length
    box%length_y = merge(c%height, 0.0_dp, c%periodic_y)
  end function cell_box

  !> The separation d (|d| < length) to the nearest periodic image, in
  !> [-length/2, length/2]: d, d - length or d + length, exactly. A branch
  !> taken by the few pairs across the boundary costs the pair loops fewer
  !> instructions than two merges taken by all (docs/physics.md, "Periodic
  !> images").
  pure elemental real(dp) function minimum_image(d, length) result(nearest)
    real(dp), intent(in) :: d, length
    nearest = d
    if (abs(d) > 0.5_dp * length) nearest = d - sign(length, d)
  end function minimum_image

  !> (dx, dy) = (x_i - x_j, y_i - y_j) to the nearest periodic image of the
  !> box, along the directions `wrap` names (wrap_everywhere, or
  !> wrapping_near for a particle i: the same result).
  pure subroutine separation(box, wrap, xi, yi, xj, yj, dx, dy)
    type(periodic_box_t), intent(in) :: box
    type(wrapping_t), intent(in) :: wrap
    real(dp), intent(in) :: xi, yi, xj, yj
    real(dp), intent(out) :: dx, dy
    dx = xi - xj
    dy = yi - yj
    if (wrap%any) then
      if (wrap%x) dx = minimum_image(dx, box%length)
      if (wrap%y) dy = minimum_image(dy, box%length_y)
    end if
  end subroutine separation

  !> Every periodic direction of the box.
  pure function wrap_everywhere(box) result(wrap)
    type(periodic_box_t), intent(in) :: box
    type(wrapping_t) :: wrap
    wrap%x = .true.
    wrap%y = box%length_y > 0
    wrap%any = .true.
  end function wrap_everywhere

  !> The directions separation must wrap for the neighbours of a particle at
  !> (x, y) within `reach` (at least the support): those of the box, but
  !> for a direction in which the particle is farther than reach from both
  !> ends of the period. Positions are kept in [0, period), so every
  !> neighbour of such a particle is at its plain separation already, and a
  !> pair the wrap would change is beyond the support both wrapped and not
  !> (the period is at least twice the support) and adds exact zeros either
  !> way: the same numbers, a tenth fewer instructions in the pair loops.
  pure function wrapping_near(box, x, y, reach) result(wrap)
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: x, y, reach
    type(wrapping_t) :: wrap
    wrap%x = box%images > 0 .or. x < reach .or. x > box%length - reach
    wrap%y = box%length_y > 0 .and. (y < reach .or. y > box%length_y - reach)
    wrap%any = wrap%x .or. wrap%y
  end function wrapping_near

  !> A position back into [0, length); wraps counts the periods crossed
  !> (+1 forward, -1 backward), so that the unwrapped position x + wraps
  !> length is known (sph_reduction). A step moves a particle by less than
  !> a period; a run going unstable may move one by many, and it is wrapped
  !> all the way too, so that the neighbour search and the minimum image
  !> (which take positions in [0, length)) hold until the blow-up is caught.
  pure elemental subroutine wrap_periodic(x, length, wraps)
    real(dp), intent(inout) :: x
    real(dp), intent(in) :: length
    integer, intent(inout) :: wraps
    real(dp) :: periods
    if (x >= length .or. x < 0) then
      periods = x / length
      ! Not finite, or beyond counting: left for the blow-up checks.
      if (.not. (abs(periods) < 0.25_dp * huge(wraps))) return
      if (abs(wraps) > huge(wraps) - 0.25_dp * huge(wraps)) return
      periods = floor(periods)
      x = x - periods * length
      wraps = wraps + int(periods)
    end if
  end subroutine wrap_periodic

  !> How many periodic images each way can lie within `support` of a
  !> particle (docs/physics.md, "Periodic images"): 0 when the period is at
  !> least twice the support (only the nearest image counts), else every m
  !> with |d + m length| < support for some |d| <= length / 2.
  pure integer function image_count(length, support) result(images)
    real(dp), intent(in) :: length, support
    images = 0
    if (length < 2 * support) images = ceiling(support / length + 0.5_dp) - 1
  end function image_count

end module sph_periodic
