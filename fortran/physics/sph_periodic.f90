!> The channel is periodic along x with period `length` (and, with
!> periodic_y, along y with period height): positions are kept in
!> [0, length) and separations are taken to the nearest image.
module sph_periodic
  use sph_kinds, only: dp
  implicit none
  private
  public :: minimum_image, wrap_periodic, image_count

contains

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
