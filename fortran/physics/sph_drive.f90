!> What drives the flow, in time (docs/physics.md, "Oscillating drive"):
!>   F(t)   = body_force + body_force_amplitude cos(w t)
!>   u_w(t) = u_wall + u_wall_amplitude cos(w t)      (each wall)
!> w = 2 pi oscillation_frequency, from rest at t = 0 (the walls start at
!> u_wall + u_wall_amplitude). With no amplitude, the steady drive.
module sph_drive
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_exact, only: drive_t
  implicit none
  private
  public :: bottom_wall, top_wall
  public :: drive_of, body_force_at, wall_speed_at, wall_acceleration_at, &
    wall_displacement

  !> The two walls the drive moves (also their solids' kinds, sph_solids,
  !> and the `kind` of their particles in the VTK output).
  integer, parameter :: bottom_wall = 1, top_wall = 2

contains

  !> The case's drive, for the exact solution (sph_exact).
  pure function drive_of(c) result(d)
    type(case_t), intent(in) :: c
    type(drive_t) :: d
    d%height = c%height
    d%nu = c%nu
    d%f0 = c%body_force
    d%f1 = c%body_force_amplitude
    d%a0 = c%u_bottom
    d%a1 = c%u_bottom_amplitude
    d%b0 = c%u_top
    d%b1 = c%u_top_amplitude
    d%omega = c%omega
  end function drive_of

  pure real(dp) function body_force_at(c, t) result(f)
    type(case_t), intent(in) :: c
    real(dp), intent(in) :: t
    f = c%body_force
    if (c%body_force_amplitude /= 0) f = f + c%body_force_amplitude * cos(c%omega * t)
  end function body_force_at

  !> The speed along x of a wall (bottom_wall or top_wall) at time t (0 for
  !> any other kind).
  pure real(dp) function wall_speed_at(c, kind, t) result(speed)
    type(case_t), intent(in) :: c
    integer, intent(in) :: kind
    real(dp), intent(in) :: t
    speed = 0
    if (kind == bottom_wall) then
      speed = c%u_bottom
      if (c%u_bottom_amplitude /= 0) speed = speed + c%u_bottom_amplitude * cos(c%omega * t)
    else if (kind == top_wall) then
      speed = c%u_top
      if (c%u_top_amplitude /= 0) speed = speed + c%u_top_amplitude * cos(c%omega * t)
    end if
  end function wall_speed_at

  !> du_w/dt of a wall (0 for any other kind, and for a steady wall).
  pure real(dp) function wall_acceleration_at(c, kind, t) result(acceleration)
    type(case_t), intent(in) :: c
    integer, intent(in) :: kind
    real(dp), intent(in) :: t
    acceleration = 0
    if (kind == bottom_wall) acceleration = -c%u_bottom_amplitude * c%omega * sin(c%omega * t)
    if (kind == top_wall) acceleration = -c%u_top_amplitude * c%omega * sin(c%omega * t)
  end function wall_acceleration_at

  !> How far a wall moves from t to t + dt: u dt for a steady wall, the
  !> integral of u_w(t) for an oscillating one (exact, not a step).
  pure real(dp) function wall_displacement(c, kind, t, dt) result(distance)
    type(case_t), intent(in) :: c
    integer, intent(in) :: kind
    real(dp), intent(in) :: t, dt
    real(dp) :: steady, amplitude
    steady = 0; amplitude = 0
    if (kind == bottom_wall) then
      steady = c%u_bottom; amplitude = c%u_bottom_amplitude
    else if (kind == top_wall) then
      steady = c%u_top; amplitude = c%u_top_amplitude
    end if
    distance = dt * steady
    if (amplitude /= 0) distance = distance &
      + amplitude / c%omega * (sin(c%omega * (t + dt)) - sin(c%omega * t))
  end function wall_displacement

end module sph_drive
