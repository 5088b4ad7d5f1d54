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
!> The closed shapes are the choices of body_shape (the settings table):
!> the circle, the ellipse and the rectangle with rounded corners, each
!> in the body's own frame, turned by its angle (body_angle at t = 0, then
!> the motion's: sph_solids sets shape%angle as it sets the reference
!> point). Their area, moment, extents and reach are exact formulas.
!>
!> Adding a shape: its name among the choices of body_shape and its sizes
!> in the settings table (&bodies), and here its distance in its own frame
!> (called from signed_distance), its reading from the settings
!> (body_shape), its exact area, moment, extents and reach, and its line of
!> the report (shape_description). A closed shape must be star-shaped about
!> its reference point (every ray from it crosses the surface once: the
!> outline is found along rays) and centred on it (the checks bound its
!> width by the period less dx, which then keeps it within half a period
!> of the point, the image signed_distance takes).
module sph_shapes
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: body_shape_circle, body_shape_ellipse, body_shape_rectangle, &
    body_shape_polygon
  use sph_polygons, only: parse_vertices, polygon_problem, polygon_distance, polygon_area, &
    polygon_moment
  use sph_periodic, only: periodic_box_t, separation, wrap_everywhere
  use sph_text, only: sci, fixed, number_text, int_text
  use sph_shape_distances, only: ellipse_distance, rectangle_distance
  implicit none
  private
  public :: shape_t, shape_names, body_shape, plane_shape
  public :: shape_circle, shape_ellipse, shape_rectangle, shape_polygon, shape_plane
  public :: signed_distance, shape_outline, shape_area, shape_moment, shape_extent
  public :: inscribed_radius, reach_radius, shape_description
  public :: level_curve

  !> The shapes, by kind: a body's (the choices of body_shape), and a plane
  !> (a flat wall: the solid on one side of the line y = y_ref, across the
  !> whole period).
  integer, parameter :: shape_circle = body_shape_circle, shape_ellipse = body_shape_ellipse, &
    shape_rectangle = body_shape_rectangle, shape_polygon = body_shape_polygon, shape_plane = 5
  character(len=*), parameter :: shape_names(5) = [character(len=9) :: 'circle', 'ellipse', &
    'rectangle', 'polygon', 'plane']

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
    real(dp) :: semi_x = 0, semi_y = 0 !< an ellipse's semi-axes, a rectangle's
                                       !< half-sides, along its own x and y
    real(dp) :: corner = 0             !< a rectangle's corner radius
    real(dp) :: angle = 0              !< its own x axis from the channel's x (rad)
    !> A polygon's vertices in its own frame, counter-clockwise; whether its
    !> text was closed and could be read (sph_polygons).
    real(dp), allocatable :: vertex_x(:), vertex_y(:)
    logical :: vertices_closed = .false., vertices_read = .true.
    logical :: vertices_given = .false.  !< body_vertices has a text for it
    real(dp) :: side = 0               !< a plane: -1 the solid below y_ref, +1 above
    logical :: closed = .false.        !< it has an area (a plane has none)
  end type shape_t

contains

  !> Body k of &bodies: its shape (a circle where body_shape is empty)
  !> about (body_x, body_y), its sizes and its angle at t = 0.
  pure function body_shape(c, k) result(shape)
    type(case_t), intent(in) :: c
    integer, intent(in) :: k
    type(shape_t) :: shape
    shape%kind = shape_circle
    if (size(c%body_shape_kind) >= k) shape%kind = c%body_shape_kind(k)
    shape%x_ref = c%body_x(k)
    shape%y_ref = c%body_y(k)
    shape%radius = value_of(c%body_radius)
    shape%semi_x = value_of(c%body_semi_axis_x)
    shape%semi_y = value_of(c%body_semi_axis_y)
    shape%corner = value_of(c%body_corner_radius)
    shape%angle = value_of(c%body_angle)
    shape%closed = .true.
    if (size(c%body_vertices) >= k) shape%vertices_given = len_trim(c%body_vertices(k)) > 0
    if (shape%kind == shape_polygon) then   ! no text: no vertices (refused by the checks)
      allocate (shape%vertex_x(0), shape%vertex_y(0))
      if (size(c%body_vertices) >= k) call parse_vertices(c%body_vertices(k), shape%vertex_x, &
        shape%vertex_y, shape%vertices_closed, shape%vertices_read)
    end if
  contains
    pure real(dp) function value_of(list)
      real(dp), intent(in) :: list(:)
      value_of = 0
      if (size(list) >= k) value_of = list(k)
    end function value_of
  end function body_shape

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
    case (shape_ellipse, shape_rectangle)
      text = trim(shape_names(shape%kind)) // ' at (' // sci(shape%x_ref) // ', ' &
        // sci(shape%y_ref) // ') m, ' // trim(merge('semi-axes ', 'half-sides', &
        shape%kind == shape_ellipse)) // ' ' // sci(shape%semi_x) // ' x ' // sci(shape%semi_y) &
        // ' m = ' // fixed(shape%semi_x / dx) // ' x ' // fixed(shape%semi_y / dx) // ' dx'
      if (shape%kind == shape_rectangle .and. shape%corner > 0) &
        text = text // ', corners ' // sci(shape%corner) // ' m'
      if (shape%angle /= 0) text = text // ', at ' // fixed(shape%angle) // ' rad'
    case (shape_polygon)
      text = 'polygon at (' // sci(shape%x_ref) // ', ' // sci(shape%y_ref) // ') m, ' &
        // int_text(size(shape%vertex_x)) // ' vertices, reaching ' &
        // fixed(reach_radius(shape) / dx) // ' dx'
      if (shape%angle /= 0) text = text // ', at ' // fixed(shape%angle) // ' rad'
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
    real(dp) :: dx, dy, r, c_turn, s_turn, local_x, local_y, n_x, n_y

    call separation(box, wrap_everywhere(box), x, y, shape%x_ref, shape%y_ref, dx, dy)
    select case (shape%kind)
    case (shape_circle)
      r = sqrt(dx * dx + dy * dy)
      d = r - shape%radius
      normal_x = 0; normal_y = 0
      if (r > 0) then
        normal_x = dx / r; normal_y = dy / r
      end if
    case (shape_ellipse, shape_rectangle, shape_polygon)
      ! In the body's own frame: r_local = R(-angle) r, the normal back by R(angle).
      c_turn = cos(shape%angle); s_turn = sin(shape%angle)
      local_x = c_turn * dx + s_turn * dy
      local_y = -s_turn * dx + c_turn * dy
      if (shape%kind == shape_ellipse) then
        call ellipse_distance(shape%semi_x, shape%semi_y, local_x, local_y, d, n_x, n_y)
      else if (shape%kind == shape_polygon) then
        call polygon_distance(shape%vertex_x, shape%vertex_y, local_x, local_y, d, n_x, n_y)
      else
        call rectangle_distance(shape%semi_x, shape%semi_y, shape%corner, local_x, local_y, &
          d, n_x, n_y)
      end if
      normal_x = c_turn * n_x - s_turn * n_y
      normal_y = s_turn * n_x + c_turn * n_y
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

  !> The closed curve d = level (< 0: inside the surface) of a closed
  !> shape, at n rays from its reference point, counter-clockwise from its
  !> own x axis (theta_k = angle + 2 pi (k - 1) / n); empty where the level
  !> lies deeper than the shape reaches (its reference point shallower).
  subroutine level_curve(shape, box, level, n, x, y)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: level
    integer, intent(in) :: n
    real(dp), allocatable, intent(out) :: x(:), y(:)
    real(dp) :: theta, r, d, nx, ny
    integer :: k
    call signed_distance(shape, box, shape%x_ref, shape%y_ref, d, nx, ny)
    if (d >= level) then
      allocate (x(0), y(0))
      return
    end if
    allocate (x(n), y(n))
    do k = 1, n
      theta = shape%angle + 2 * pi * (k - 1) / n
      r = ray_crossing(shape, box, cos(theta), sin(theta), level)
      x(k) = shape%x_ref + r * cos(theta)
      y(k) = shape%y_ref + r * sin(theta)
    end do
  end subroutine level_curve

  !> Where the ray from the reference point along the unit vector (ex, ey)
  !> crosses the surface: Newton's method on d(r), the signed distance at r
  !> along the ray, whose derivative is the normal's component along it,
  !> from r = the depth of the reference point (a circle's radius: one
  !> step), kept within the bracket [inside, outside] found so far by
  !> bisection.
  real(dp) function ray_crossing(shape, box, ex, ey, level) result(r)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: ex, ey
    real(dp), intent(in), optional :: level   !< the curve d = level (0: the surface)
    real(dp) :: inside, outside, d, nx, ny, step, offset
    integer :: k
    integer, parameter :: newton_steps = 20

    offset = 0
    if (present(level)) offset = level
    call signed_distance(shape, box, shape%x_ref, shape%y_ref, d, nx, ny)
    d = d - offset
    r = max(-d, tiny(1.0_dp))
    inside = 0
    ! The surface and the curves inside it lie within the reach of the
    ! reference point (a bracket: the search never leaves for an image).
    outside = huge(1.0_dp)
    if (offset <= 0 .and. shape%closed) outside = reach_radius(shape) * (1 + 1.0e-9_dp)
    do k = 1, 200
      call signed_distance(shape, box, shape%x_ref + r * ex, shape%y_ref + r * ey, d, nx, ny)
      d = d - offset
      if (abs(d) <= 4 * epsilon(r) * max(r, abs(offset))) return
      if (d < 0) then
        inside = r
      else
        outside = r
      end if
      step = r - d / max(nx * ex + ny * ey, 1.0e-3_dp)
      ! Bisection where Newton leaves the bracket, and after newton_steps:
      ! at a corner of the curve (an inner offset deeper than the surface's
      ! radius of curvature) d has a kink along the ray, where Newton can
      ! cycle without converging.
      if (.not. (step > inside .and. step < outside) .or. k > newton_steps) then
        step = 2 * r
        if (outside < huge(1.0_dp)) step = 0.5_dp * (inside + outside)
      end if
      if (outside - inside <= 4 * epsilon(r) * r) return
      if (abs(step - r) <= 4 * epsilon(r) * r) then
        r = step
        return
      end if
      r = step
    end do
  end function ray_crossing

  !> The area inside a closed shape (0 for a plane): pi a^2, pi a b, and
  !> 4 a b - (4 - pi) r^2 for the rectangle with corners of radius r.
  pure real(dp) function shape_area(shape) result(area)
    type(shape_t), intent(in) :: shape
    select case (shape%kind)
    case (shape_circle)
      area = pi * shape%radius**2
    case (shape_ellipse)
      area = pi * shape%semi_x * shape%semi_y
    case (shape_rectangle)
      area = 4 * shape%semi_x * shape%semi_y - (4 - pi) * shape%corner**2
    case (shape_polygon)
      area = polygon_area(shape%vertex_x, shape%vertex_y)
    case default
      area = 0
    end select
  end function shape_area

  !> The polar second moment of area about the reference point,
  !> J = int (x^2 + y^2) dA (0 for a plane): pi a^4 / 2 for a circle,
  !> pi a b (a^2 + b^2) / 4 for an ellipse; for the rectangle, the sharp
  !> one's 4 a b (a^2 + b^2) / 3 less four corners, each an r x r square
  !> less a quarter disc about c = (a - r, b - r): the square's
  !> r^4 / 6 + r^2 |m|^2 (m its centre), the quarter disc's
  !> pi r^4 / 8 + 2 (r^3 / 3)(c_x + c_y) + (pi r^2 / 4)|c|^2 (parallel axes).
  pure real(dp) function shape_moment(shape) result(moment)
    type(shape_t), intent(in) :: shape
    real(dp) :: a, b, r, square, quarter
    select case (shape%kind)
    case (shape_circle)
      moment = 0.5_dp * pi * shape%radius**4
    case (shape_ellipse)
      moment = 0.25_dp * pi * shape%semi_x * shape%semi_y * (shape%semi_x**2 + shape%semi_y**2)
    case (shape_rectangle)
      a = shape%semi_x; b = shape%semi_y; r = shape%corner
      square = r**4 / 6 + r**2 * ((a - r / 2)**2 + (b - r / 2)**2)
      quarter = pi * r**4 / 8 + 2 * (r**3 / 3) * (a - r + b - r) &
        + (pi * r**2 / 4) * ((a - r)**2 + (b - r)**2)
      moment = 4 * a * b * (a**2 + b**2) / 3 - 4 * (square - quarter)
    case (shape_polygon)
      moment = polygon_moment(shape%vertex_x, shape%vertex_y)
    case default
      moment = 0
    end select
  end function shape_moment

  !> The half-widths of a closed shape's box along x and y, as turned: a
  !> circle's radius; an ellipse's sqrt(a^2 cos^2 + b^2 sin^2) and
  !> sqrt(a^2 sin^2 + b^2 cos^2); a rectangle's corner centres' reach
  !> plus its corner radius.
  pure subroutine half_widths(shape, half_x, half_y)
    type(shape_t), intent(in) :: shape
    real(dp), intent(out) :: half_x, half_y
    real(dp) :: c_turn, s_turn, a, b, r
    c_turn = abs(cos(shape%angle)); s_turn = abs(sin(shape%angle))
    a = shape%semi_x; b = shape%semi_y; r = shape%corner
    select case (shape%kind)
    case (shape_circle)
      half_x = shape%radius; half_y = shape%radius
    case (shape_ellipse)
      half_x = sqrt((a * c_turn)**2 + (b * s_turn)**2)
      half_y = sqrt((a * s_turn)**2 + (b * c_turn)**2)
    case (shape_rectangle)
      half_x = (a - r) * c_turn + (b - r) * s_turn + r
      half_y = (a - r) * s_turn + (b - r) * c_turn + r
    case default
      half_x = 0; half_y = 0
    end select
  end subroutine half_widths

  !> The box a solid spans: x_low, x_high, y_low, y_high (unwrapped: it may
  !> reach beyond [0, length)); a plane's is the period along x and its line.
  function shape_extent(shape, box) result(extent)
    type(shape_t), intent(in) :: shape
    type(periodic_box_t), intent(in) :: box
    real(dp) :: extent(4), half_x, half_y
    if (.not. shape%closed) then
      extent = [0.0_dp, box%length, shape%y_ref, shape%y_ref]
      return
    end if
    if (shape%kind == shape_polygon) then   ! the turned vertices' box
      associate (c_turn => cos(shape%angle), s_turn => sin(shape%angle))
        extent = shape%x_ref + [minval(c_turn * shape%vertex_x - s_turn * shape%vertex_y), &
          maxval(c_turn * shape%vertex_x - s_turn * shape%vertex_y), 0.0_dp, 0.0_dp]
        extent(3:4) = shape%y_ref + [minval(s_turn * shape%vertex_x + c_turn * shape%vertex_y), &
          maxval(s_turn * shape%vertex_x + c_turn * shape%vertex_y)]
      end associate
      return
    end if
    call half_widths(shape, half_x, half_y)
    extent = [shape%x_ref - half_x, shape%x_ref + half_x, shape%y_ref - half_y, &
      shape%y_ref + half_y]
  end function shape_extent

  !> The largest distance of the surface from the reference point (a
  !> circle's radius): how far a turning solid reaches.
  pure real(dp) function reach_radius(shape) result(radius)
    type(shape_t), intent(in) :: shape
    select case (shape%kind)
    case (shape_circle)
      radius = shape%radius
    case (shape_ellipse)
      radius = max(shape%semi_x, shape%semi_y)
    case (shape_rectangle)
      radius = sqrt((shape%semi_x - shape%corner)**2 + (shape%semi_y - shape%corner)**2) &
        + shape%corner
    case (shape_polygon)
      radius = maxval(hypot(shape%vertex_x, shape%vertex_y))
    case default
      radius = 0
    end select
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
