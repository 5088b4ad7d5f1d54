!> The channel is periodic along x with period `length`: positions are kept
!> in [0, length) and separations are taken to the nearest image.
module sph_periodic
  use sph_kinds, only: dp
  implicit none
  private
  public :: minimum_image, wrap_periodic

contains

  !> The separation d (|d| < length) to the nearest periodic image, in
  !> [-length/2, length/2]. Written with merge, not if, so that loops over
  !> pairs that call it stay branch-free.
  pure elemental real(dp) function minimum_image(d, length) result(nearest)
    real(dp), intent(in) :: d, length
    nearest = d - merge(length, 0.0_dp, d > 0.5_dp * length) &
      + merge(length, 0.0_dp, d < -0.5_dp * length)
  end function minimum_image

  !> A position moved by less than one period, back into [0, length).
  pure elemental real(dp) function wrap_periodic(x, length) result(wrapped)
    real(dp), intent(in) :: x, length
    wrapped = x
    if (wrapped >= length) wrapped = wrapped - length
    if (wrapped < 0) wrapped = wrapped + length
  end function wrap_periodic

end module sph_periodic
