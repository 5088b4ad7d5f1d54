!> The shapes of solids, behind one interface (docs/physics.md, "Solids").
!>
!> A shape is one function, its signed distance: for a point, the distance
!> to the surface (negative inside the solid) and its gradient (the unit
!> outward normal). Everything the code asks of a solid's geometry is
!> worked out here from that function alone: whether a point is inside and
!> how deep (signed_distance), the outline (found along rays from the
!> shape's reference point), the area and the second moment of area (from
!> the outline's radius r(theta): A = 1/2 int r^2 dtheta, J = 1/4 int r^4
!> dtheta about the reference point; the trapezoid rule on a smooth
!> periodic integrand converges faster than any power of the rays, and is
!> exact to rounding for a circle), the extents, and the radius of the
!> largest disc inside (how thick the solid is).
!>
!> Adding a shape: its name in shape_names, its settings in the settings
!> table (&bodies), and here its distance function (called from
!> signed_distance), its reading from the settings (body_shape) and its
!> line of the report (shape_description). A body may turn (body_spin):
!> its particles turn with it (sph_walls), but its shape here does not, which
!> a circle does not need; a shape that is not a circle needs an angle that
!> signed_distance turns the point by. A closed shape must be
!> star-shaped about its reference point (every ray from it crosses the
!> surface once) and centred on it (the checks bound its width by the
!> period less dx, which then keeps it within half a period of the point,
!> the image signed_distance takes).
module sph_shapes
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_periodic, only: periodic_box_t, separation, wrap_everywhere
  use sph_text, only: sci, fixed
  implicit none
  private
  public :: shape_t, shape_names, body_shape, plane_shape
  public :: signed_distance, shape_outline, shape_area, shape_moment, shape_extent
  public :: inscribed_radius, reach_radius, size_setting, shape_description

  !> The shapes, by kind: a circle (a body), and a plane (a flat wall: the
  !> solid on one side of the line y = y_ref, across the whole period).
  integer, parameter :: shape_circle = 1, shape_plane = 2
  character(len=*), parameter :: shape_names(2) = [character(len=6) :: 'circle', 'plane']

  !> The rays of an outline: enough for the area and the moment to rounding
  !> on a smooth shape, and for a drawn outline; a multiple of 4, so that
  !> the rays along the axes are among them (the extents of a circle).
  integer, parameter :: outline_points = 512

  real(dp), parameter :: pi = 3.14159265358979323846_dp

  type :: shape_t
    integer :: kind = 0
    real(dp) :: x_ref = 0, y_ref = 0   !< the reference point: a circle's centre;
                                       !< a plane's point at x = 0
    real(dp) :: radius = 0             !< a circle's radius
    real(dp) :: side = 0               !< a plane: -1 the solid below y_ref, +1 above
    logical :: closed = .false.        !< it has an area (a plane has none)
  end type shape_t

contains

  !> Body k of &bodies: a circle of radius body_radius centred at (body_x,
  !> body_y).
  pure function body_shape(c, k) result(shape)
    type(case_t), intent(in) :: c
    integer, intent(in) :: k
    type(shape_t) :: shape
    shape%kind = shape_circle
    shape%x_ref = c%body_x(k)
    shape%y_ref = c%body_y(k)
    shape%radius = c%body_radius(k)
    shape%closed = .true.
  end function body_shape

  !> The setting that holds the size of a body of this shape, and its
  !> value, for the refusals that name it.
  pure subroutine size_setting(shape, name, value)
    type(shape_t), intent(in) :: shape
    character(len=:), allocatable, intent(out) :: name
    real(dp), intent(out) :: value
    name = 'body_radius'
    value = shape%radius
  end subroutine size_setting

  !> The shape in the report's words: 'circle at (x, y) m, radius a m =
  !> a/dx dx'.
  function shape_description(shape, dx) result(text)
    type(shape_t), intent(in) :: shape
    real(dp), intent(in) :: dx
    character(len=:), allocatable :: text
    select case (shape%kind)
    case (shape_circle)
      text = 'circle at (' // sci(shape%x_ref) // ', ' // sci(shape%y_ref) // ') m, radius ' &
        // sci(shape%radius) // ' m = ' // fixed(shape%radius / dx) // ' dx'
    case (shape_plane)
      text = 'plane y = ' // sci(shape%y_ref) // ' m'
    case default
      error stop 'sph_shapes: shape_description of a shape it does not know'
    end select
  end function shape_description

  !> The plane y = y0 with the solid below it (side -1) or above (side +1).
  pure function plane_shape(y0, side) result(shape)
    real(dp), intent(in) :: y0, side
    type(shape_t) :: shape
    shape%kind = shape_plane
    shape%y_ref = y0
    shape%side = side
  end function plane_shape

  !> The signed distance d of (x, y) from the surface (d < 0 inside) and its
  !> gradient (normal_x, normal_y), the outward unit normal, taking the
  !> point's nearest periodic image to the reference point.
  pure subroutine signed_distance(shape, box, x, y, d, normal_x, normal_y)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: x, y
    real(dp), intent(out) :: d, normal_x, normal_y
    real(dp) :: dx, dy, r

    call separation(box, wrap_everywhere(box), x, y, shape%x_ref, shape%y_ref, dx, dy)
    select case (shape%kind)
    case (shape_circle)
      r = sqrt(dx * dx + dy * dy)
      d = r - shape%radius
      normal_x = 0; normal_y = 0
      if (r > 0) then
        normal_x = dx / r; normal_y = dy / r
      end if
    case (shape_plane)   ! along y only, so no period along y applies
      d = -shape%side * (y - shape%y_ref)
      normal_x = 0
      normal_y = -shape%side
    case default
      error stop 'sph_shapes: signed_distance of a shape it does not know'
    end select
  end subroutine signed_distance

  !> The outline: outline_points points on the surface, counter-clockwise,
  !> at the angles theta_k = 2 pi k / outline_points about the reference
  !> point (k = 0..outline_points-1), with their radii r_k. A plane's is its
  !> two ends on [0, length].
  subroutine shape_outline(shape, box, x, y, r)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), allocatable, intent(out) :: x(:), y(:), r(:)
    real(dp) :: theta
    integer :: k

    if (.not. shape%closed) then
      x = [0.0_dp, box%length]
      y = [shape%y_ref, shape%y_ref]
      r = [0.0_dp, box%length]
      return
    end if
    allocate (x(outline_points), y(outline_points), r(outline_points))
    do k = 1, outline_points
      theta = 2 * pi * (k - 1) / outline_points
      r(k) = ray_crossing(shape, box, cos(theta), sin(theta))
      x(k) = shape%x_ref + r(k) * cos(theta)
      y(k) = shape%y_ref + r(k) * sin(theta)
    end do
  end subroutine shape_outline

  !> Where the ray from the reference point along the unit vector (ex, ey)
  !> crosses the surface: Newton's method on d(r), the signed distance at r
  !> along the ray, whose derivative is the normal's component along it,
  !> from r = the depth of the reference point (a circle's radius: one
  !> step), kept within the bracket [inside, outside] found so far by
  !> bisection.
  real(dp) function ray_crossing(shape, box, ex, ey) result(r)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: ex, ey
    real(dp) :: inside, outside, d, nx, ny, step
    integer :: k

    call signed_distance(shape, box, shape%x_ref, shape%y_ref, d, nx, ny)
    r = max(-d, tiny(1.0_dp))
    inside = 0
    outside = huge(1.0_dp)
    do k = 1, 200
      call signed_distance(shape, box, shape%x_ref + r * ex, shape%y_ref + r * ey, d, nx, ny)
      if (d == 0) return
      if (d < 0) then
        inside = r
      else
        outside = r
      end if
      step = r - d / max(nx * ex + ny * ey, 1.0e-3_dp)
      if (.not. (step > inside .and. step < outside)) then
        step = 2 * r
        if (outside < huge(1.0_dp)) step = 0.5_dp * (inside + outside)
      end if
      if (abs(step - r) <= 4 * epsilon(r) * r) then
        r = step
        return
      end if
      r = step
    end do
  end function ray_crossing

  !> The area inside a closed shape (0 for a plane).
  real(dp) function shape_area(shape, box) result(area)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), allocatable :: x(:), y(:), r(:)
    area = 0
    if (.not. shape%closed) return
    call shape_outline(shape, box, x, y, r)
    area = 0.5_dp * sum(r**2) * (2 * pi / outline_points)
  end function shape_area

  !> The polar second moment of area about the reference point,
  !> J = int (x^2 + y^2) dA (0 for a plane): pi a^4 / 2 for a circle.
  real(dp) function shape_moment(shape, box) result(moment)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), allocatable :: x(:), y(:), r(:)
    moment = 0
    if (.not. shape%closed) return
    call shape_outline(shape, box, x, y, r)
    moment = 0.25_dp * sum(r**4) * (2 * pi / outline_points)
  end function shape_moment

  !> The box the outline spans: x_low, x_high, y_low, y_high (unwrapped:
  !> it may reach beyond [0, length)).
  function shape_extent(shape, box) result(extent)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp) :: extent(4)
    real(dp), allocatable :: x(:), y(:), r(:)
    call shape_outline(shape, box, x, y, r)
    extent = [minval(x), maxval(x), minval(y), maxval(y)]
  end function shape_extent

  !> The largest distance of the surface from the reference point (a
  !> circle's radius): how far a turning solid reaches.
  real(dp) function reach_radius(shape, box) result(radius)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), allocatable :: x(:), y(:), r(:)
    radius = 0
    if (.not. shape%closed) return
    call shape_outline(shape, box, x, y, r)
    radius = maxval(r)
  end function reach_radius

  !> The radius of the largest disc inside a closed shape: the deepest of
  !> the reference point and of a grid of points over the extent (for a
  !> circle its centre, the radius exactly).
  real(dp) function inscribed_radius(shape, box) result(radius)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    integer, parameter :: grid = 64
    real(dp) :: extent(4), d, nx, ny
    integer :: i, j

    radius = 0
    if (.not. shape%closed) return
    call signed_distance(shape, box, shape%x_ref, shape%y_ref, d, nx, ny)
    radius = max(0.0_dp, -d)
    extent = shape_extent(shape, box)
    do j = 1, grid
      do i = 1, grid
        call signed_distance(shape, box, extent(1) + (i - 0.5_dp) * (extent(2) - extent(1)) &
          / grid, extent(3) + (j - 0.5_dp) * (extent(4) - extent(3)) / grid, d, nx, ny)
        radius = max(radius, -d)
      end do
    end do
  end function inscribed_radius

end module sph_shapes
