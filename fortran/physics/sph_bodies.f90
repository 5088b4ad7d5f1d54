!> What a scene with bodies implies before it runs (docs/physics.md,
!> "Bodies"): its reference speed, and the drag of a periodic array in the
!> dilute limit. (The bodies themselves are solids: sph_solids.)
module sph_bodies
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_solids, only: solid_t, solids_of, body
  use sph_periodic, only: cell_box
  use sph_shapes, only: shape_extent
  implicit none
  private
  public :: dilute_array_drag, estimated_reference_speed

  real(dp), parameter :: pi = 3.14159265358979323846_dp

contains

  !> Sangani & Acrivos (1982, Eq. 5.2, after Hasimoto 1959): the drag
  !> K = F / (mu U) per unit length of a square array of circular cylinders at solid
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
  !> times the squeeze of the bodies across the period, height / (height -
  !> the sum of their extents across y), times 1.5 (a parabolic gap
  !> profile's peak over its mean).
  subroutine estimated_reference_speed(c, v_ref, note)
    type(case_t), intent(in) :: c
    real(dp), intent(out) :: v_ref
    character(len=:), allocatable, intent(out) :: note
    real(dp) :: mean_speed, open_width, extent(4)
    type(solid_t), allocatable :: solids(:)
    integer :: k

    if (.not. c%periodic_y) then
      v_ref = c%force_peak * c%height**2 / (8 * c%nu) + max(abs(c%u_bottom) &
        + abs(c%u_bottom_amplitude), abs(c%u_top) + abs(c%u_top_amplitude))
      note = 'estimate: the channel without bodies, |F| height^2 / (8 nu) + |u_wall|'
      return
    end if
    mean_speed = c%force_peak * c%length * c%height &
      / (c%nu * dilute_array_drag(max(c%solid_fraction, 1.0e-6_dp)))
    open_width = c%height
    solids = solids_of(c)
    do k = 1, size(solids)
      if (solids(k)%kind /= body) cycle
      extent = shape_extent(solids(k)%shape, cell_box(c))
      open_width = open_width - (extent(4) - extent(3))
    end do
    open_width = max(0.1_dp * c%height, open_width)
    v_ref = 1.5_dp * mean_speed * c%height / open_width
    note = 'estimate: 1.5 U height / (height - the bodies'' extents across y), U of the' &
      // ' dilute Sangani & Acrivos series'
  end subroutine estimated_reference_speed


end module sph_bodies
