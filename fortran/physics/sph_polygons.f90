!> Polygons (body_shape = 'polygon'; docs/physics.md, "Solids"): their
!> vertices read from the text of body_vertices, what is wrong with them,
!> and their signed distance, area and second moment, each in the
!> polygon's own frame (about its reference point, before its angle).
module sph_polygons
  use sph_kinds, only: dp
  use sph_values, only: is_real_text
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  implicit none
  private
  public :: parse_vertices, polygon_problem, polygon_distance, polygon_area, polygon_moment

contains

  !> The vertices of 'x1 y1, x2 y2, ...' (a closed polygon repeats the first
  !> at the end; that repeat is dropped and `closed` says whether it was
  !> there), counter-clockwise (reversed if given clockwise). ok is false
  !> where an item is not two numbers.
  pure subroutine parse_vertices(text, x, y, closed, ok)
    character(len=*), intent(in) :: text
    real(dp), allocatable, intent(out) :: x(:), y(:)
    logical, intent(out) :: closed, ok
    integer :: first, last, n
    real(dp) :: pair(2)

    allocate (x(0), y(0))
    closed = .false.
    ok = .true.
    first = 1
    n = 0
    do while (first <= len_trim(text))
      last = index(text(first:), ',')
      if (last == 0) then
        last = len_trim(text) + 1
      else
        last = first + last - 1
      end if
      if (len_trim(text(first:last - 1)) > 0) then
        call two_numbers(text(first:last - 1), pair, ok)
        if (.not. ok) return
        x = [x, pair(1)]
        y = [y, pair(2)]
      end if
      first = last + 1
    end do
    n = size(x)
    if (n >= 2) closed = x(1) == x(n) .and. y(1) == y(n)
    if (closed) then
      x = x(:n - 1)
      y = y(:n - 1)
    end if
    if (polygon_area(x, y) < 0) then
      x = x(size(x):1:-1)
      y = y(size(y):1:-1)
    end if
  end subroutine parse_vertices

  !> Exactly two finite numbers separated by blanks (not list-directed
  !> reading, which takes 2*x as a repeat, stops at a '/' and drops a third).
  pure subroutine two_numbers(item, pair, ok)
    character(len=*), intent(in) :: item
    real(dp), intent(out) :: pair(2)
    logical, intent(out) :: ok
    character(len=:), allocatable :: rest
    integer :: k, cut, ios
    pair = 0
    ok = .false.
    rest = trim(adjustl(item))
    do k = 1, 2
      if (len(rest) == 0) return
      cut = scan(rest, ' ' // achar(9))
      if (cut == 0) cut = len(rest) + 1
      if (.not. is_real_text(rest(:cut - 1))) return
      read (rest(:cut - 1), *, iostat=ios) pair(k)
      if (ios /= 0 .or. .not. ieee_is_finite(pair(k))) return
      rest = trim(adjustl(rest(cut:)))
    end do
    ok = len(rest) == 0
  end subroutine two_numbers

  !> What is wrong with a polygon as a body ('' if nothing): fewer than
  !> three vertices, not closed, a vertex repeated, edges that cross, or a reference point
  !> that does not see the whole boundary (the outline and the fitted
  !> layers are found along rays from it: the polygon must be star-shaped
  !> about it, the point to the left of every counter-clockwise edge).
  pure function polygon_problem(x, y, closed) result(problem)
    real(dp), intent(in) :: x(:), y(:)
    logical, intent(in) :: closed
    character(len=:), allocatable :: problem
    integer :: i, j, n
    n = size(x)
    problem = ''
    if (n < 3) then
      problem = 'fewer than 3 vertices'
    else if (.not. closed) then
      problem = 'an open polygon: its last vertex is not its first'
    else if (any([(x(i) == x(next(i)) .and. y(i) == y(next(i)), i = 1, n)])) then
      problem = 'a polygon with a vertex repeated (an edge of length 0)'
    else
      do i = 1, n
        do j = i + 2, n
          if (i == 1 .and. j == n) cycle   ! neighbours share a vertex
          if (crossing(x(i), y(i), x(next(i)), y(next(i)), x(j), y(j), x(next(j)), &
              y(next(j)))) then
            problem = 'a self-intersecting polygon (two of its edges cross)'
            return
          end if
        end do
      end do
      do i = 1, n
        if ((x(next(i)) - x(i)) * (0 - y(i)) - (y(next(i)) - y(i)) * (0 - x(i)) <= 0) then
          problem = 'a polygon whose reference point does not see all its edges (it must be' &
            // ' star-shaped about it: every edge facing the point)'
          return
        end if
      end do
    end if
  contains
    pure integer function next(k)
      integer, intent(in) :: k
      next = modulo(k, n) + 1
    end function next
  end function polygon_problem

  !> Whether the segments (a, b) and (c, d) cross or touch.
  pure logical function crossing(ax, ay, bx, by, cx, cy, dx, dy)
    real(dp), intent(in) :: ax, ay, bx, by, cx, cy, dx, dy
    real(dp) :: d1, d2, d3, d4
    d1 = orient(cx, cy, dx, dy, ax, ay)
    d2 = orient(cx, cy, dx, dy, bx, by)
    d3 = orient(ax, ay, bx, by, cx, cy)
    d4 = orient(ax, ay, bx, by, dx, dy)
    crossing = d1 * d2 <= 0 .and. d3 * d4 <= 0 .and. &
      max(min(ax, bx), min(cx, dx)) <= min(max(ax, bx), max(cx, dx)) .and. &
      max(min(ay, by), min(cy, dy)) <= min(max(ay, by), max(cy, dy))
  end function crossing

  pure real(dp) function orient(ax, ay, bx, by, px, py)
    real(dp), intent(in) :: ax, ay, bx, by, px, py
    orient = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
  end function orient

  !> The signed area (the shoelace formula: > 0 counter-clockwise).
  pure real(dp) function polygon_area(x, y) result(area)
    real(dp), intent(in) :: x(:), y(:)
    integer :: i, n
    n = size(x)
    area = 0
    do i = 1, n
      area = area + 0.5_dp * (x(i) * y(modulo(i, n) + 1) - x(modulo(i, n) + 1) * y(i))
    end do
  end function polygon_area

  !> J = int (x^2 + y^2) dA about the origin: the sum over the edges of
  !> (x_i y_j - x_j y_i)(x_i^2 + x_i x_j + x_j^2 + y_i^2 + y_i y_j + y_j^2) / 12.
  pure real(dp) function polygon_moment(x, y) result(moment)
    real(dp), intent(in) :: x(:), y(:)
    integer :: i, j, n
    n = size(x)
    moment = 0
    do i = 1, n
      j = modulo(i, n) + 1
      moment = moment + (x(i) * y(j) - x(j) * y(i)) * (x(i)**2 + x(i) * x(j) + x(j)**2 &
        + y(i)**2 + y(i) * y(j) + y(j)**2) / 12
    end do
  end function polygon_moment

  !> The signed distance of (px, py) from the polygon (negative inside:
  !> by the crossing number) and its gradient, the outward unit normal:
  !> from the nearest point of the nearest edge (at a vertex, along the
  !> line to it; on the boundary itself, the edge's own normal).
  pure subroutine polygon_distance(x, y, px, py, d, normal_x, normal_y)
    real(dp), intent(in) :: x(:), y(:), px, py
    real(dp), intent(out) :: d, normal_x, normal_y
    real(dp) :: ex, ey, t, qx, qy, dist2, best, bx, by, length
    integer :: i, j, n, best_edge
    logical :: inside
    n = size(x)
    d = huge(1.0_dp); normal_x = 0; normal_y = 0
    if (n < 3) return   ! no polygon (the checks refuse it): outside everywhere
    best = huge(1.0_dp)
    best_edge = 1
    bx = x(1); by = y(1)
    inside = .false.
    do i = 1, n
      j = modulo(i, n) + 1
      ex = x(j) - x(i); ey = y(j) - y(i)
      t = max(0.0_dp, min(1.0_dp, ((px - x(i)) * ex + (py - y(i)) * ey) / (ex * ex + ey * ey)))
      qx = x(i) + t * ex; qy = y(i) + t * ey
      dist2 = (px - qx)**2 + (py - qy)**2
      if (dist2 < best) then
        best = dist2; bx = qx; by = qy; best_edge = i
      end if
      if ((y(i) > py) .neqv. (y(j) > py)) then
        if (px < x(i) + (py - y(i)) * ex / ey) inside = .not. inside
      end if
    end do
    d = sqrt(best)
    if (d > 0) then
      normal_x = (px - bx) / d; normal_y = (py - by) / d
      if (inside) then
        normal_x = -normal_x; normal_y = -normal_y
      end if
    else
      j = modulo(best_edge, n) + 1
      length = hypot(x(j) - x(best_edge), y(j) - y(best_edge))
      normal_x = (y(j) - y(best_edge)) / length
      normal_y = -(x(j) - x(best_edge)) / length
    end if
    if (inside) d = -d
  end subroutine polygon_distance

end module sph_polygons
