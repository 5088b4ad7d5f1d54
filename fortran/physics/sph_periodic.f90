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
  !> [-length/2, length/2]. Written with merge, not if, so that loops over
  !> pairs that call it stay branch-free.
  pure elemental real(dp) function minimum_image(d, length) result(nearest)
    real(dp), intent(in) :: d, length
    nearest = d - merge(length, 0.0_dp, d > 0.5_dp * length) &
      + merge(length, 0.0_dp, d < -0.5_dp * length)
  end function minimum_image

  !> A position moved by less than one period, back into [0, length);
  !> wraps counts the periods crossed (+1 forward, -1 backward), so that the
  !> unwrapped position x + wraps length is known (sph_reduction).
  pure elemental subroutine wrap_periodic(x, length, wraps)
    real(dp), intent(inout) :: x
    real(dp), intent(in) :: length
    integer, intent(inout) :: wraps
    if (x >= length) then
      x = x - length
      wraps = wraps + 1
    else if (x < 0) then
      x = x + length
      wraps = wraps - 1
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
