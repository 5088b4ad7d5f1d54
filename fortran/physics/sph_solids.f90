!> The solids of a scene, each an object (docs/physics.md, "Solids"): an
!> identity (its id, the owner of its particles), a shape (sph_shapes) and
!> a rigid motion. The flat walls are solids too, of shape plane: they own
!> their virtual particles, move with their rigid motion and take their
!> force from the same sums as a body, so one rule serves every solid
!> (sph_walls, sph_solid_forces).
!>
!> The solids are numbered: the bottom wall 1 and the top wall 2 (none with
!> periodic_y), then the bodies in the order of &bodies. Their particles
!> are laid out after the fluid in that order (sph_particles).
module sph_solids
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: setting_count, setting_groups, setting_types, setting_list_size
  use sph_periodic, only: periodic_box_t, cell_box
  use sph_shapes, only: shape_t, plane_shape, body_shape, signed_distance
  use sph_drive, only: bottom_wall, top_wall, wall_speed_at, wall_acceleration_at, &
    wall_displacement
  implicit none
  private
  public :: solid_t, solids_of, set_solid_motion, solid_displacement, &
    velocity_at, body_holding, count_lattice, first_body, body_count
  public :: bottom_wall, top_wall, body

  !> A solid's kind: bottom_wall and top_wall (sph_drive), or a body. It is
  !> the `kind` of its particles in the VTK output (the fluid's is 0).
  integer, parameter :: body = 3

  type :: solid_t
    integer :: id = 0          !< its number among the solids: the owner of its particles
    integer :: kind = 0        !< bottom_wall, top_wall or body
    integer :: number = 0      !< a body's number in &bodies (0 for a wall)
    type(shape_t) :: shape
    !> The rigid motion at the time set_solid_motion was last given: the
    !> velocity of the shape's reference point [m/s], the angular velocity
    !> about it [1/s], and their rates. A wall slides along x (u, and du in
    !> its wall pressure); a body is held at rest (all zero: v, spin and
    !> their rates are the place of a motion no solid has yet).
    real(dp) :: u = 0, v = 0, spin = 0
    real(dp) :: du = 0, dv = 0, dspin = 0
  end type solid_t

contains

  !> The solids of the case, in their order (module header).
  function solids_of(c) result(solids)
    type(case_t), intent(in) :: c
    type(solid_t), allocatable :: solids(:)
    integer :: k, walls

    walls = first_body(c) - 1
    allocate (solids(walls + c%n_bodies))
    if (walls == 2) then
      solids(1)%kind = bottom_wall
      solids(1)%shape = plane_shape(0.0_dp, -1.0_dp)
      solids(2)%kind = top_wall
      solids(2)%shape = plane_shape(c%height, 1.0_dp)
    end if
    do k = 1, c%n_bodies
      solids(walls + k)%kind = body
      solids(walls + k)%number = k
      solids(walls + k)%shape = body_shape(c, k)
    end do
    do k = 1, size(solids)
      solids(k)%id = k
    end do
  end function solids_of

  !> The bodies the settings describe: the shortest list of &bodies (the
  !> checks refuse lists of different lengths, sph_case_checks).
  pure integer function body_count(c) result(n)
    type(case_t), intent(in) :: c
    integer :: k
    n = huge(1)
    do k = 1, setting_count
      if (setting_groups(k) == 'bodies' .and. setting_types(k) == 'reals') &
        n = min(n, setting_list_size(c%settings_t, k))
    end do
    if (n == huge(1)) n = 0
  end function body_count

  !> The id of the first body: after the two walls, or 1 with periodic_y
  !> (no walls).
  pure integer function first_body(c)
    type(case_t), intent(in) :: c
    first_body = merge(1, 3, c%periodic_y)
  end function first_body

  !> Each solid's motion at time t: a wall's from the drive (sph_drive), a
  !> body's at rest.
  pure subroutine set_solid_motion(c, solids, t)
    type(case_t), intent(in) :: c
    type(solid_t), intent(inout) :: solids(:)
    real(dp), intent(in) :: t
    integer :: k
    do k = 1, size(solids)
      solids(k)%u = wall_speed_at(c, solids(k)%kind, t)
      solids(k)%du = wall_acceleration_at(c, solids(k)%kind, t)
    end do
  end subroutine set_solid_motion

  !> How far a solid moves along x from t to t + dt (the exact integral of
  !> its speed: sph_drive).
  pure real(dp) function solid_displacement(c, solid, t, dt) result(distance)
    type(case_t), intent(in) :: c
    type(solid_t), intent(in) :: solid
    real(dp), intent(in) :: t, dt
    distance = wall_displacement(c, solid%kind, t, dt)
  end function solid_displacement

  !> The velocity of the solid's material at (x, y) (the point of a particle
  !> of it): its reference point's, plus the rotation about that point.
  pure subroutine velocity_at(solid, x, y, u, v)
    type(solid_t), intent(in) :: solid
    real(dp), intent(in) :: x, y
    real(dp), intent(out) :: u, v
    u = solid%u - solid%spin * (y - solid%shape%y_ref)
    v = solid%v + solid%spin * (x - solid%shape%x_ref)
  end subroutine velocity_at

  !> The body whose inside holds the point (x, y), 0 for none, and how deep
  !> inside its surface the point lies (0 for none). The bodies do not
  !> overlap (sph_case_checks), so at most one holds a point. On the
  !> lattice this is where a body's particles come from (sph_particles);
  !> after that each particle carries its owner, and this only asks where a
  !> fluid particle is (the blow-up check, sph_stability).
  pure subroutine body_holding(solids, box, x, y, owner, depth)
    type(solid_t), intent(in) :: solids(:)
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: x, y
    integer, intent(out) :: owner
    real(dp), intent(out) :: depth
    real(dp) :: d, nx, ny
    integer :: k

    owner = 0
    depth = 0
    do k = 1, size(solids)
      if (solids(k)%kind /= body) cycle
      call signed_distance(solids(k)%shape, box, x, y, d, nx, ny)
      if (d < 0) then
        owner = k
        depth = -d
        return
      end if
    end do
  end subroutine body_holding

  !> The lattice's fluid points and the points that carry the bodies'
  !> particles: inside a body within `cutoff` of its surface (deeper ones
  !> stay empty: no fluid particle reaches them).
  pure subroutine count_lattice(c, solids, cutoff, n_fluid, n_body)
    type(case_t), intent(in) :: c
    type(solid_t), intent(in) :: solids(:)
    real(dp), intent(in) :: cutoff
    integer, intent(out) :: n_fluid, n_body
    integer :: i, j, owner
    real(dp) :: depth

    n_fluid = 0
    n_body = 0
    do j = 1, c%ny
      do i = 1, c%nx
        call body_holding(solids, cell_box(c), (i - 0.5_dp) * c%dx, (j - 0.5_dp) * c%dx, &
          owner, depth)
        if (owner == 0) then
          n_fluid = n_fluid + 1
        else if (depth < cutoff) then
          n_body = n_body + 1
        end if
      end do
    end do
  end subroutine count_lattice

end module sph_solids
