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
!>
!> Motion (docs/physics.md, "Moving solids"): a wall slides along x with
!> the drive (sph_drive); a body follows its prescribed motion of &bodies,
!> the path of its reference point and its angle about it,
!>   X(t) = X(0) + U t + A_x (sin(w t + phase) - sin(phase))   (Y likewise)
!>   angle(t) = spin t + A_angle (sin(w t + phase) - sin(phase)),
!> w = 2 pi body_frequency, as a rigid body: the material point at r from
!> the reference point moves at V + spin x r.
module sph_solids
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: setting_count, setting_groups, setting_types, setting_list_size, &
    setting_optional
  use sph_settings, only: body_particles_lattice, body_particles_fitted
  use sph_periodic, only: periodic_box_t, cell_box, separation, wrap_everywhere, wrap_periodic
  use sph_shapes, only: shape_t, plane_shape, body_shape, signed_distance
  use sph_body_particles, only: fitted_points, fitted_layers
  use sph_drive, only: bottom_wall, top_wall, wall_speed_at, wall_acceleration_at, &
    wall_displacement
  implicit none
  private
  public :: solid_t, motion_t, solids_of, set_solid_motion, solid_step, pose_at, &
    velocity_at, acceleration_at, solid_offset, body_holding, count_lattice, first_body, &
    body_count, body_motion, moves, speed_peak, acceleration_peak
  public :: bottom_wall, top_wall, body

  !> A solid's kind: bottom_wall and top_wall (sph_drive), or a body. It is
  !> the `kind` of its particles in the VTK output (the fluid's is 0).
  integer, parameter :: body = 3

  real(dp), parameter :: pi = 3.14159265358979323846_dp

  !> A body's prescribed motion (the module header's law): the steady
  !> velocity of the reference point [m/s] and spin [1/s], the amplitudes of
  !> the oscillation [m, m, rad], its angular frequency w [1/s] and phase.
  type :: motion_t
    real(dp) :: u = 0, v = 0, spin = 0
    real(dp) :: amplitude_x = 0, amplitude_y = 0, amplitude_angle = 0
    real(dp) :: omega = 0, phase = 0
  end type motion_t

  type :: solid_t
    integer :: id = 0          !< its number among the solids: the owner of its particles
    integer :: kind = 0        !< bottom_wall, top_wall or body
    integer :: number = 0      !< a body's number in &bodies (0 for a wall)
    !> Its shape where it is at the time set_solid_motion was last given
    !> (a body's reference point moves with it).
    type(shape_t) :: shape
    real(dp) :: x0 = 0, y0 = 0 !< the reference point at t = 0
    real(dp) :: angle0 = 0     !< the shape's angle at t = 0
    type(motion_t) :: motion   !< a body's prescribed motion (a wall's is the drive's)
    !> The rigid motion at that time: the velocity of the reference point
    !> [m/s], the angular velocity about it [1/s], and their rates.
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
      solids(walls + k)%motion = body_motion(c, k)
    end do
    do k = 1, size(solids)
      solids(k)%id = k
      solids(k)%x0 = solids(k)%shape%x_ref
      solids(k)%y0 = solids(k)%shape%y_ref
      solids(k)%angle0 = solids(k)%shape%angle
    end do
  end function solids_of

  !> Body k's motion from &bodies (an empty list: 0 for every body).
  pure function body_motion(c, k) result(motion)
    type(case_t), intent(in) :: c
    integer, intent(in) :: k
    type(motion_t) :: motion
    motion%u = value_of(c%body_u)
    motion%v = value_of(c%body_v)
    motion%spin = value_of(c%body_spin)
    motion%amplitude_x = value_of(c%body_amplitude_x)
    motion%amplitude_y = value_of(c%body_amplitude_y)
    motion%amplitude_angle = value_of(c%body_amplitude_angle)
    motion%omega = 2 * pi * value_of(c%body_frequency)
    motion%phase = value_of(c%body_phase)
  contains
    pure real(dp) function value_of(list)
      real(dp), intent(in) :: list(:)
      value_of = 0
      if (size(list) >= k) value_of = list(k)
    end function value_of
  end function body_motion

  !> Whether a motion moves its body at all.
  pure logical function moves(motion)
    type(motion_t), intent(in) :: motion
    moves = motion%u /= 0 .or. motion%v /= 0 .or. motion%spin /= 0 .or. oscillates(motion)
  end function moves

  pure logical function oscillates(motion)
    type(motion_t), intent(in) :: motion
    oscillates = motion%omega > 0 .and. (motion%amplitude_x /= 0 .or. &
      motion%amplitude_y /= 0 .or. motion%amplitude_angle /= 0)
  end function oscillates

  !> How far the motion has taken the reference point from where it was at
  !> t = 0, and the angle it has turned (the module header's law).
  pure subroutine pose_at(motion, t, dx, dy, angle)
    type(motion_t), intent(in) :: motion
    real(dp), intent(in) :: t
    real(dp), intent(out) :: dx, dy, angle
    real(dp) :: swing
    swing = 0
    if (oscillates(motion)) swing = sin(motion%omega * t + motion%phase) - sin(motion%phase)
    dx = motion%u * t + motion%amplitude_x * swing
    dy = motion%v * t + motion%amplitude_y * swing
    angle = motion%spin * t + motion%amplitude_angle * swing
  end subroutine pose_at

  !> The largest speed of a point at most `reach` from the reference point
  !> (a bound: the amplitudes' peaks taken together).
  pure real(dp) function speed_peak(motion, reach) result(speed)
    type(motion_t), intent(in) :: motion
    real(dp), intent(in) :: reach
    real(dp) :: w
    w = merge(motion%omega, 0.0_dp, oscillates(motion))
    speed = sqrt((abs(motion%u) + abs(motion%amplitude_x) * w)**2 &
      + (abs(motion%v) + abs(motion%amplitude_y) * w)**2) &
      + (abs(motion%spin) + abs(motion%amplitude_angle) * w) * reach
  end function speed_peak

  !> The largest acceleration of a point at most `reach` from the reference
  !> point (a bound): the oscillation's, the angular and the centripetal.
  pure real(dp) function acceleration_peak(motion, reach) result(acceleration)
    type(motion_t), intent(in) :: motion
    real(dp), intent(in) :: reach
    real(dp) :: w
    w = merge(motion%omega, 0.0_dp, oscillates(motion))
    acceleration = sqrt(motion%amplitude_x**2 + motion%amplitude_y**2) * w**2 &
      + abs(motion%amplitude_angle) * w**2 * reach &
      + (abs(motion%spin) + abs(motion%amplitude_angle) * w)**2 * reach
  end function acceleration_peak

  !> The bodies the settings describe: the shortest list of &bodies that
  !> may not be left empty (the checks refuse lists of different lengths,
  !> sph_case_checks).
  pure integer function body_count(c) result(n)
    type(case_t), intent(in) :: c
    integer :: k
    n = huge(1)
    do k = 1, setting_count
      if (setting_groups(k) == 'bodies' .and. setting_types(k) == 'reals' &
          .and. .not. setting_optional(k)) n = min(n, setting_list_size(c%settings_t, k))
    end do
    if (n == huge(1)) n = 0
  end function body_count

  !> The id of the first body: after the two walls, or 1 with periodic_y
  !> (no walls).
  pure integer function first_body(c)
    type(case_t), intent(in) :: c
    first_body = merge(1, 3, c%periodic_y)
  end function first_body

  !> Each solid's place and motion at time t: a wall's from the drive
  !> (sph_drive), a body's from its prescribed motion (its reference point
  !> taken into the period).
  pure subroutine set_solid_motion(c, solids, t)
    type(case_t), intent(in) :: c
    type(solid_t), intent(inout) :: solids(:)
    real(dp), intent(in) :: t
    real(dp) :: dx, dy, angle, w, wave, swing
    integer :: k, crossed
    do k = 1, size(solids)
      associate (solid => solids(k), m => solids(k)%motion)
        if (solid%kind /= body) then
          solid%u = wall_speed_at(c, solid%kind, t)
          solid%du = wall_acceleration_at(c, solid%kind, t)
          cycle
        end if
        if (.not. moves(m)) cycle
        call pose_at(m, t, dx, dy, angle)
        crossed = 0
        solid%shape%x_ref = solid%x0 + dx
        call wrap_periodic(solid%shape%x_ref, c%length, crossed)
        solid%shape%y_ref = solid%y0 + dy
        if (c%periodic_y) call wrap_periodic(solid%shape%y_ref, c%height, crossed)
        solid%shape%angle = solid%angle0 + angle
        w = m%omega
        wave = 0; swing = 0
        if (oscillates(m)) then
          wave = w * cos(w * t + m%phase)     ! d swing / dt
          swing = -w * w * sin(w * t + m%phase)
        end if
        solid%u = m%u + m%amplitude_x * wave
        solid%v = m%v + m%amplitude_y * wave
        solid%spin = m%spin + m%amplitude_angle * wave
        solid%du = m%amplitude_x * swing
        solid%dv = m%amplitude_y * swing
        solid%dspin = m%amplitude_angle * swing
      end associate
    end do
  end subroutine set_solid_motion

  !> How a solid moves from t to t + dt: its reference point by (dx, dy)
  !> and its turn about it by `angle` (a wall: along x, the exact integral
  !> of its speed, sph_drive; a body: its law's difference).
  pure subroutine solid_step(c, solid, t, dt, dx, dy, angle)
    type(case_t), intent(in) :: c
    type(solid_t), intent(in) :: solid
    real(dp), intent(in) :: t, dt
    real(dp), intent(out) :: dx, dy, angle
    real(dp) :: x0, y0, a0, x1, y1, a1
    if (solid%kind /= body) then
      dx = wall_displacement(c, solid%kind, t, dt)
      dy = 0; angle = 0
      return
    end if
    call pose_at(solid%motion, t, x0, y0, a0)
    call pose_at(solid%motion, t + dt, x1, y1, a1)
    dx = x1 - x0; dy = y1 - y0; angle = a1 - a0
  end subroutine solid_step

  !> (rx, ry): from the solid's reference point to (x, y), the point's
  !> nearest periodic image.
  pure subroutine solid_offset(solid, box, x, y, rx, ry)
    type(solid_t), intent(in) :: solid
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: x, y
    real(dp), intent(out) :: rx, ry
    call separation(box, wrap_everywhere(box), x, y, solid%shape%x_ref, solid%shape%y_ref, &
      rx, ry)
  end subroutine solid_offset

  !> The velocity of the solid's material at (x, y) (the point of a particle
  !> of it): its reference point's, plus the rotation about that point.
  pure subroutine velocity_at(solid, box, x, y, u, v)
    type(solid_t), intent(in) :: solid
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: x, y
    real(dp), intent(out) :: u, v
    real(dp) :: rx, ry
    u = solid%u
    v = solid%v
    if (solid%spin == 0) return
    call solid_offset(solid, box, x, y, rx, ry)
    u = u - solid%spin * ry
    v = v + solid%spin * rx
  end subroutine velocity_at

  !> The acceleration of the solid's material at (x, y): its reference
  !> point's, the angular dspin x r and the centripetal -spin^2 r.
  pure subroutine acceleration_at(solid, box, x, y, ax, ay)
    type(solid_t), intent(in) :: solid
    type(periodic_box_t), intent(in) :: box
    real(dp), intent(in) :: x, y
    real(dp), intent(out) :: ax, ay
    real(dp) :: rx, ry
    ax = solid%du
    ay = solid%dv
    if (solid%spin == 0 .and. solid%dspin == 0) return
    call solid_offset(solid, box, x, y, rx, ry)
    ax = ax - solid%dspin * ry - solid%spin**2 * rx
    ay = ay + solid%dspin * rx - solid%spin**2 * ry
  end subroutine acceleration_at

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

  !> The lattice's fluid points and the bodies' particles: on the lattice,
  !> the points inside a body within `cutoff` of its surface (deeper ones
  !> stay empty: no fluid particle reaches them); fitted, their layers
  !> (sph_body_particles).
  subroutine count_lattice(c, solids, cutoff, n_fluid, n_body)
    type(case_t), intent(in) :: c
    type(solid_t), intent(in) :: solids(:)
    real(dp), intent(in) :: cutoff
    integer, intent(out) :: n_fluid, n_body
    integer :: i, j, owner
    real(dp) :: depth
    real(dp), allocatable :: x(:), y(:), area(:)

    n_fluid = 0
    n_body = 0
    do j = 1, c%ny
      do i = 1, c%nx
        call body_holding(solids, cell_box(c), (i - 0.5_dp) * c%dx, (j - 0.5_dp) * c%dx, &
          owner, depth)
        if (owner == 0) then
          n_fluid = n_fluid + 1
        else if (depth < cutoff .and. c%body_particles_kind == body_particles_lattice) then
          n_body = n_body + 1
        end if
      end do
    end do
    if (c%body_particles_kind /= body_particles_fitted) return
    do i = 1, size(solids)
      if (solids(i)%kind /= body) cycle
      call fitted_points(solids(i)%shape, cell_box(c), c%dx, fitted_layers(c%dx, cutoff), &
        x, y, area)
      n_body = n_body + size(x)
    end do
  end subroutine count_lattice

end module sph_solids
