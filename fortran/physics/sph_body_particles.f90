!> A body's particles fitted to its surface (body_particles = 'fitted';
!> docs/physics.md, "Fitted body particles").
!>
!> Layer m = 1, 2, ... of a body lies on the curve d = -(m - 1/2) dx of its
!> signed distance, as deep as the kernel reaches (m dx >= the support, or
!> until the curve closes up inside a thin body). Its N_m = max(1, nint(P_m
!> / dx)) particles are spaced equally along the curve's arc length P_m,
!> the first half a spacing from the body's own x axis (so a shape
!> symmetric about that axis has a symmetric set); each has the area of
!> its band, (A(-(m - 1) dx) - A(-m dx)) / N_m, A(level) the area inside
!> the curve d = level. The bands tile the body's outer shell, so the
!> particles' areas sum to the shape's area less what lies deeper than the
!> last layer, and the surface the wall rule sees is the body's own, not
!> the lattice's staircase of it.
module sph_body_particles
  use sph_kinds, only: dp
  use sph_periodic, only: periodic_box_t
  use sph_shapes, only: shape_t, level_curve, signed_distance, shape_area
  use sph_polygons, only: polygon_area
  implicit none
  private
  public :: fitted_points, fitted_layers

  !> The rays of each curve: its arc length and area to about 1e-7.
  integer, parameter :: curve_rays = 4096

contains

  !> How many layers a body carries: as deep as the kernel's support.
  pure integer function fitted_layers(dx, cutoff) result(layers)
    real(dp), intent(in) :: dx, cutoff
    layers = max(1, ceiling(cutoff / dx - 1.0e-9_dp))
  end function fitted_layers

  !> The fitted particles of a body of this shape (module header): their
  !> places (unwrapped: they may lie beyond the period) and areas.
  subroutine fitted_points(shape, box, dx, layers, x, y, area)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: dx
    integer, intent(in) :: layers
    real(dp), allocatable, intent(out) :: x(:), y(:), area(:)
    real(dp), allocatable :: cx(:), cy(:), arc(:), px(:), py(:)
    real(dp) :: outer_area, inner_area, level, spacing, s, t, d, nx, ny
    integer :: m, n, i, k, count

    allocate (x(0), y(0), area(0))
    outer_area = shape_area(shape)
    do m = 1, layers
      level = -(m - 0.5_dp) * dx
      call level_curve(shape, box, level, curve_rays, cx, cy)
      if (size(cx) == 0) exit
      ! The arc length at each ray's point, closing the curve.
      allocate (arc(curve_rays + 1))
      arc(1) = 0
      do k = 1, curve_rays
        i = modulo(k, curve_rays) + 1
        arc(k + 1) = arc(k) + hypot(cx(i) - cx(k), cy(i) - cy(k))
      end do
      n = max(1, nint(arc(curve_rays + 1) / dx))
      spacing = arc(curve_rays + 1) / n
      allocate (px(n), py(n))
      k = 1
      do count = 1, n
        s = (count - 0.5_dp) * spacing
        do while (arc(k + 1) < s)
          k = k + 1
        end do
        i = modulo(k, curve_rays) + 1
        t = (s - arc(k)) / (arc(k + 1) - arc(k))
        px(count) = cx(k) + t * (cx(i) - cx(k))
        py(count) = cy(k) + t * (cy(i) - cy(k))
        ! Onto the curve itself (the chord lies inside it by O(1/rays^2)).
        call signed_distance(shape, box, px(count), py(count), d, nx, ny)
        px(count) = px(count) - (d - level) * nx
        py(count) = py(count) - (d - level) * ny
      end do
      inner_area = enclosed_area(shape, box, -m * dx)
      x = [x, px]
      y = [y, py]
      area = [area, spread((outer_area - inner_area) / n, 1, n)]
      outer_area = inner_area
      deallocate (arc, px, py)
    end do
  end subroutine fitted_points

  !> The area inside the curve d = level (the shoelace formula on its
  !> rays; 0 where the curve has closed up).
  real(dp) function enclosed_area(shape, box, level) result(enclosed)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: level
    real(dp), allocatable :: cx(:), cy(:)
    call level_curve(shape, box, level, curve_rays, cx, cy)
    enclosed = polygon_area(cx - shape%x_ref, cy - shape%y_ref)
  end function enclosed_area

end module sph_body_particles
