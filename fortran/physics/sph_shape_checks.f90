!> What is wrong with a body's shape, for the refusals that name its
!> settings (sph_case_checks): a size of another shape, a size the shape
!> needs left at 0, corners rounder than the sides, a polygon that is not
!> one (sph_polygons).
module sph_shape_checks
  use sph_kinds, only: dp
  use sph_shapes, only: shape_t, shape_names, shape_circle, shape_ellipse, shape_rectangle, &
    shape_polygon, reach_radius
  use sph_polygons, only: polygon_problem
  use sph_text, only: number_text, int_text
  implicit none
  private
  public :: size_problem, size_setting

contains

!> What is wrong with the sizes of a body's shape ('' if nothing), for
  !> the refusal that names setting `name` with `value`.
  subroutine size_problem(shape, name, value, accepted)
    type(shape_t), intent(in) :: shape
    character(len=:), allocatable, intent(out) :: name, value, accepted
    name = ''; value = ''; accepted = ''
    ! A size of another shape is a mistake, not a value to ignore.
    if (shape%kind /= shape_circle .and. shape%radius /= 0) then
      name = 'body_radius'; value = number_text(shape%radius)
      accepted = '0 for ' // trim(merge('an', 'a ', shape%kind == shape_ellipse)) // ' ' &
        // trim(shape_names(shape%kind)) // ' (a circle''s radius)'
      return
    else if (shape%kind == shape_circle .and. (shape%semi_x /= 0 .or. shape%semi_y /= 0)) then
      name = merge('body_semi_axis_x', 'body_semi_axis_y', shape%semi_x /= 0)
      value = number_text(max(shape%semi_x, shape%semi_y))
      accepted = '0 for a circle (its size is body_radius)'
      return
    else if (shape%kind == shape_polygon .and. (shape%semi_x /= 0 .or. shape%semi_y /= 0)) then
      name = merge('body_semi_axis_x', 'body_semi_axis_y', shape%semi_x /= 0)
      value = number_text(max(shape%semi_x, shape%semi_y))
      accepted = '0 for a polygon (its vertices are body_vertices)'
      return
    else if (shape%kind /= shape_polygon .and. shape%vertices_given) then
      name = 'body_vertices'; value = '(vertices)'
      accepted = "'' (none) for " // trim(merge('an', 'a ', shape%kind == shape_ellipse)) &
        // ' ' // trim(shape_names(shape%kind)) // ' (a polygon''s vertices)'
      return
    else if (shape%kind /= shape_rectangle .and. shape%corner /= 0) then
      name = 'body_corner_radius'; value = number_text(shape%corner)
      accepted = '0 for ' // trim(merge('an', 'a ', shape%kind == shape_ellipse)) // ' ' &
        // trim(shape_names(shape%kind)) // ' (a rectangle''s corners)'
      return
    end if
    select case (shape%kind)
    case (shape_polygon)
      name = 'body_vertices'
      if (size(shape%vertex_x) == 0 .and. shape%vertices_read) then
        value = "''"; accepted = 'the vertices of a polygon, ''x1 y1, x2 y2, ...'''
      else if (.not. shape%vertices_read) then
        value = '(vertices)'; accepted = 'pairs of numbers ''x1 y1, x2 y2, ...'' [m]'
      else
        accepted = polygon_problem(shape%vertex_x, shape%vertex_y, shape%vertices_closed)
        if (len(accepted) == 0) then
          name = ''
          return
        end if
        value = '(' // int_text(size(shape%vertex_x) + merge(1, 0, shape%vertices_closed)) &
          // ' vertices)'
        accepted = 'a closed polygon of at least 3 vertices whose edges do not cross and face' &
          // ' its reference point; these make ' // accepted
      end if
    case (shape_circle)
      if (shape%radius > 0) return
      name = 'body_radius'; value = '0'
      accepted = 'a radius > 0 [m] for a circle'
    case (shape_ellipse, shape_rectangle)
      if (shape%semi_x > 0 .and. shape%semi_y > 0) then
        if (shape%kind == shape_ellipse .or. shape%corner <= min(shape%semi_x, shape%semi_y)) &
          return
        name = 'body_corner_radius'; value = number_text(shape%corner)
        accepted = 'at most the smaller half-side, ' &
          // number_text(min(shape%semi_x, shape%semi_y)) &
          // ' m'
        return
      end if
      name = merge('body_semi_axis_x', 'body_semi_axis_y', .not. shape%semi_x > 0)
      value = '0'
      accepted = 'a size > 0 [m] for ' // trim(merge('an ellipse ', 'a rectangle', &
        shape%kind == shape_ellipse))
    end select
  end subroutine size_problem

  !> The setting that holds the size of a body of this shape, and its
  !> value, for the refusals that name it (the smaller of two).
  pure subroutine size_setting(shape, name, value)
    type(shape_t), intent(in) :: shape
    character(len=:), allocatable, intent(out) :: name
    real(dp), intent(out) :: value
    name = 'body_radius'
    value = shape%radius
    if (shape%kind == shape_circle) return
    if (shape%kind == shape_polygon) then
      name = 'body_vertices'
      value = 0
      return
    end if
    name = merge('body_semi_axis_x', 'body_semi_axis_y', shape%semi_x <= shape%semi_y)
    value = min(shape%semi_x, shape%semi_y)
  end subroutine size_setting

end module sph_shape_checks
