!> Cylinders held in the flow (docs/physics.md, "Bodies"): which lattice
!> points they take, the reference speed of a scene with bodies, and the
!> drag of a periodic array in the dilute limit.
!>
!> A lattice point whose distance to a cylinder's centre (nearest periodic
!> image, along x and, with periodic_y, along y) is below the radius a is
!> inside it: no fluid particle is put there. The points inside within the
!> kernel support of the surface, a - r < support, carry the body's virtual
!> particles (kind body, sph_particles); deeper points are left empty (no
!> fluid particle can reach them).
module sph_bodies
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_periodic, only: minimum_image
  implicit none
  private
  public :: body_at, dilute_array_drag, estimated_reference_speed, count_lattice

  real(dp), parameter :: pi = 3.14159265358979323846_dp

contains

  !> The cylinder that holds the point (x, y), 0 for none, and how deep
  !> inside its surface the point lies (a - r, in m; 0 for none). Cylinders
  !> do not overlap (sph_case_checks), so at most one holds a point.
  pure subroutine body_at(c, x, y, body, depth)
    type(case_t), intent(in) :: c
    real(dp), intent(in) :: x, y
    integer, intent(out) :: body
    real(dp), intent(out) :: depth
    real(dp) :: dx, dy, r
    integer :: k

    body = 0
    depth = 0
    do k = 1, c%n_bodies
      dx = minimum_image(x - c%body_x(k), c%length)
      dy = y - c%body_y(k)
      if (c%periodic_y) dy = minimum_image(dy, c%height)
      r = sqrt(dx * dx + dy * dy)
      if (r < c%body_radius(k)) then
        body = k
        depth = c%body_radius(k) - r
        return
      end if
    end do
  end subroutine body_at

  !> Sangani & Acrivos (1982, Eq. 5.2, after Hasimoto 1959): the drag
  !> K = F / (mu U) per unit length of a square array of cylinders at solid
  !> fraction phi, dilute series,
  !>   K = 4 pi / (-ln(phi)/2 - 0.738 + phi - 0.887 phi^2 + 2.038 phi^3).
  !> Within 0.1 % of their exact K at phi = 0.05 and 0.1, below it beyond
  !> (by 6 times at 0.5), so the speed U it gives is an overestimate.
  pure real(dp) function dilute_array_drag(phi) result(k)
    real(dp), intent(in) :: phi
    k = 4 * pi / max(1.0e-3_dp, -0.5_dp * log(phi) - 0.738_dp + phi - 0.887_dp * phi**2 &
      + 2.038_dp * phi**3)
  end function dilute_array_drag

  !> A conservative estimate of the largest |u| of a steady scene with
  !> bodies, and what it is (docs/physics.md, "Bodies"). Between walls, the
  !> channel's own steady speed F L^2 / (8 nu) plus the walls' speeds: bodies
  !> only add drag. F is the largest |F(t)| and each wall's speed its largest
  !> (with an oscillating drive, the steady flow of the peaks: an
  !> overestimate). Periodic across y (an array): the mean speed of the
  !> dilute series U = F length height / (nu K(phi)), an overestimate,
  !> times the squeeze of the cylinders across the period, height / (height -
  !> sum 2 a), times 1.5 (a parabolic gap profile's peak over its mean).
  subroutine estimated_reference_speed(c, v_ref, note)
    type(case_t), intent(in) :: c
    real(dp), intent(out) :: v_ref
    character(len=:), allocatable, intent(out) :: note
    real(dp) :: mean_speed, open_width

    if (.not. c%periodic_y) then
      v_ref = c%force_peak * c%height**2 / (8 * c%nu) + max(abs(c%u_bottom) &
        + abs(c%u_bottom_amplitude), abs(c%u_top) + abs(c%u_top_amplitude))
      note = 'estimate: the channel without bodies, |F| height^2 / (8 nu) + |u_wall|'
      return
    end if
    mean_speed = c%force_peak * c%length * c%height &
      / (c%nu * dilute_array_drag(max(c%solid_fraction, 1.0e-6_dp)))
    open_width = max(0.1_dp * c%height, c%height - 2 * sum(c%body_radius))
    v_ref = 1.5_dp * mean_speed * c%height / open_width
    note = 'estimate: 1.5 U height / (height - sum 2a), U of the dilute' &
      // ' Sangani & Acrivos series'
  end subroutine estimated_reference_speed

  !> The lattice's fluid points and body points (module header).
  pure subroutine count_lattice(c, n_fluid, n_body)
    type(case_t), intent(in) :: c
    integer, intent(out) :: n_fluid, n_body
    integer :: i, j, body
    real(dp) :: depth

    n_fluid = 0
    n_body = 0
    do j = 1, c%ny
      do i = 1, c%nx
        call body_at(c, (i - 0.5_dp) * c%dx, (j - 0.5_dp) * c%dx, body, depth)
        if (body == 0) then
          n_fluid = n_fluid + 1
        else if (depth < c%cutoff) then
          n_body = n_body + 1
        end if
      end do
    end do
  end subroutine count_lattice

end module sph_bodies
