!> The signed distances of the closed shapes other than the circle, each
!> in the shape's own frame (centred on the origin, its axes along x and
!> y), with their gradients: sph_shapes turns a point into that frame and
!> the normal back (docs/physics.md, "Solids").
module sph_shape_distances
  use sph_kinds, only: dp
  implicit none
  private
  public :: ellipse_distance, rectangle_distance

contains

  !> The signed distance of the point (x, y) from the rectangle |x| <= a,
  !> |y| <= b whose corners are rounded by radius r (Quilez's rounded box:
  !> q = |p| - (a - r, b - r), d = |max(q, 0)| + min(max(q_x, q_y), 0) - r),
  !> and its gradient.
  pure subroutine rectangle_distance(a, b, r, x, y, d, normal_x, normal_y)
    real(dp), intent(in) :: a, b, r, x, y
    real(dp), intent(out) :: d, normal_x, normal_y
    real(dp) :: q_x, q_y, outside
    q_x = abs(x) - (a - r)
    q_y = abs(y) - (b - r)
    if (q_x > 0 .or. q_y > 0) then
      outside = sqrt(max(q_x, 0.0_dp)**2 + max(q_y, 0.0_dp)**2)
      d = outside - r
      normal_x = sign(max(q_x, 0.0_dp) / outside, x)
      normal_y = sign(max(q_y, 0.0_dp) / outside, y)
    else if (q_x >= q_y) then
      d = q_x - r
      normal_x = sign(1.0_dp, x); normal_y = 0
    else
      d = q_y - r
      normal_x = 0; normal_y = sign(1.0_dp, y)
    end if
  end subroutine rectangle_distance

  !> The signed distance of (x, y) from the ellipse (x/a)^2 + (y/b)^2 = 1
  !> and its gradient: the nearest point found by Eberly's robust bisection
  !> ("Distance from a point to an ellipse", 2013) in the first quadrant,
  !> the major axis along x, then the signs and the axes put back.
  pure subroutine ellipse_distance(a, b, x, y, d, normal_x, normal_y)
    real(dp), intent(in) :: a, b, x, y
    real(dp), intent(out) :: d, normal_x, normal_y
    real(dp) :: e0, e1, y0, y1, x0, x1, z0, z1, g, ratio, s, s_low, s_high, n0, numer, &
      denom, xde, n_0, n_1, length
    integer :: k
    logical :: swapped

    swapped = a < b
    e0 = max(a, b); e1 = min(a, b)
    y0 = abs(merge(y, x, swapped)); y1 = abs(merge(x, y, swapped))
    ! On an axis to 1e-10 of the ellipse: on it (the bisection resolves
    ! s + 1 -> 0 badly as y1 -> 0, and a point a rounding off the axis must
    ! give its mirror image's distance).
    if (y1 < 1.0e-10_dp * e1) y1 = 0
    if (y0 < 1.0e-10_dp * e0) y0 = 0
    if (y1 > 0) then
      if (y0 > 0) then
        z0 = y0 / e0; z1 = y1 / e1
        g = z0**2 + z1**2 - 1
        ratio = (e0 / e1)**2
        s = 0
        if (g /= 0) then
          n0 = ratio * z0
          s_low = z1 - 1
          s_high = merge(0.0_dp, sqrt(n0**2 + z1**2) - 1, g < 0)
          do k = 1, 200
            s = 0.5_dp * (s_low + s_high)
            if (s == s_low .or. s == s_high) exit
            g = (n0 / (s + ratio))**2 + (z1 / (s + 1))**2 - 1
            if (g > 0) then
              s_low = s
            else if (g < 0) then
              s_high = s
            else
              exit
            end if
          end do
        end if
        x0 = ratio * y0 / (s + ratio)
        x1 = y1 / (s + 1)
      else
        x0 = 0; x1 = e1
      end if
    else
      numer = e0 * y0
      denom = e0**2 - e1**2
      if (numer < denom) then
        xde = numer / denom
        x0 = e0 * xde; x1 = e1 * sqrt(1 - xde**2)
      else
        x0 = e0; x1 = 0
      end if
    end if
    d = sqrt((x0 - y0)**2 + (x1 - y1)**2)
    ! The outward normal at the nearest point, (x0/e0^2, x1/e1^2) normalised.
    n_0 = x0 / e0**2; n_1 = x1 / e1**2
    length = sqrt(n_0**2 + n_1**2)
    n_0 = n_0 / length; n_1 = n_1 / length
    if ((y0 / e0)**2 + (y1 / e1)**2 < 1) d = -d
    n_0 = sign(n_0, merge(y, x, swapped)); n_1 = sign(n_1, merge(x, y, swapped))
    normal_x = merge(n_1, n_0, swapped)
    normal_y = merge(n_0, n_1, swapped)
  end subroutine ellipse_distance

end module sph_shape_distances
