!> The x-varying instability of sheared particle rows (docs/physics.md,
!> "The x-varying instability"): how fast it grows, measured, and the two
!> decisions that follow from it. On the full lattice a mode that varies
!> along x grows from rounding (about 1e-15 V_ref) at a rate proportional to
!> the shear, about 0.6 Re nu / height^2; particle shifting (shifting = 'on')
!> damps it. 'auto' shifts where the mode would otherwise pass 1e-10 V_ref
!> by t_end; reduction = 'auto' steps one column only where the mode, with
!> the shifting chosen, stays below 1e-10 V_ref (sph_reduction).
module sph_growth
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: shifting_on, shifting_off
  use sph_text, only: number_text
  implicit none
  private
  public :: mode_growth, choose_shifting, growth_allowed, auto_reinit_interval

  !> Growth rates in nu / height^2 at the Reynolds numbers measured by
  !> benchmarks/stability.py (results/stability.md): the largest over
  !> Poiseuille and Couette flow at 20 x 40 and 40 x 80 and, at Re = 10,
  !> over one setting at a time (h / dx 1.3, kdk, c x 2, dt x 0.5, mirror
  !> walls, re-initialisation alone, shifting beta 0.5, a seed), kept no
  !> lower than an earlier study's figures and non-decreasing in Re. Between
  !> them log-linear; beyond the last, unknown. Finer lattices than 40 x 80
  !> are extrapolated (at Re = 10 shifted, 40 x 80 grew at 0.76 where
  !> 20 x 40 decayed).
  real(dp), parameter :: measured_re(6) = [0.1_dp, 1.0_dp, 3.0_dp, 10.0_dp, 30.0_dp, 100.0_dp]
  real(dp), parameter :: growth_unshifted(6) = &
    [0.31_dp, 1.03_dp, 2.29_dp, 10.2_dp, 19.3_dp, 62.0_dp]
  real(dp), parameter :: growth_shifted(6) = &
    [0.31_dp, 0.31_dp, 0.31_dp, 1.09_dp, 1.09_dp, 10.7_dp]
  !> The mode starts at about 1e-15 V_ref; it stays below 1e-10 V_ref while
  !> growth t_end <= ln(1e5).
  real(dp), parameter :: growth_allowed = 11.5_dp
  !> Steps between re-initialisations of the density with shifting on,
  !> when density_reinit = -1 (its default).
  integer, parameter :: auto_reinit_interval = 20

contains

  !> The exponent the mode grows by up to t_end (rate x t_end), with or
  !> without shifting; -1 beyond the measured Reynolds numbers.
  real(dp) function mode_growth(c, shifted) result(exponent)
    type(case_t), intent(in) :: c
    logical, intent(in) :: shifted
    real(dp) :: rate
    if (shifted) then
      rate = interpolated(c%reynolds, growth_shifted)
    else
      rate = interpolated(c%reynolds, growth_unshifted)
    end if
    exponent = -1
    if (rate >= 0) exponent = rate * c%t_end * c%nu / c%height**2
  end function mode_growth

  !> shifting = 'on', 'off', or 'auto': on where the mode would pass
  !> 1e-10 V_ref by t_end unshifted (or where its growth is unmeasured).
  subroutine choose_shifting(c, shift, note)
    type(case_t), intent(in) :: c
    logical, intent(out) :: shift
    character(len=:), allocatable, intent(out) :: note
    real(dp) :: exponent

    select case (c%shifting_kind)
    case (shifting_on)
      shift = .true.
      note = "shifting = 'on'"
    case (shifting_off)
      shift = .false.
      note = "shifting = 'off'"
    case default
      if (c%n_bodies > 0) then
        ! The growth table measured the sheared rows of the flat channel; a
        ! body breaks the rows up, so it does not apply (docs/physics.md, "Bodies").
        shift = .false.
        note = "shifting off: 'auto' does not apply with a body (the growth table is" &
          // " the flat channel's); set shifting = 'on' to shift"
        return
      end if
      exponent = mode_growth(c, .false.)
      shift = exponent < 0 .or. exponent > growth_allowed
      if (exponent < 0) then
        note = "shifting on: Re = " // number_text(c%reynolds) &
          // " is beyond the measured growth of x-varying modes"
      else if (shift) then
        note = 'shifting on: unshifted, an x-varying mode would grow by e^' &
          // number_text(exponent) // ' by t_end (allowed e^' &
          // number_text(growth_allowed) // ')'
      else
        note = 'shifting off: x-varying modes grow by at most e^' &
          // number_text(exponent) // ' by t_end'
      end if
    end select
  end subroutine choose_shifting

  pure real(dp) function interpolated(reynolds, rates) result(rate)
    real(dp), intent(in) :: reynolds, rates(:)
    integer :: k
    real(dp) :: w
    rate = -1
    if (reynolds <= measured_re(1)) then
      rate = rates(1)
      return
    end if
    do k = 2, size(measured_re)
      ! (A computed Re of 100 may come out 1 ulp above 100.)
      if (reynolds <= measured_re(k) * (1 + 1.0e-9_dp)) then
        w = min(1.0_dp, log(reynolds / measured_re(k - 1)) &
          / log(measured_re(k) / measured_re(k - 1)))
        rate = exp((1 - w) * log(rates(k - 1)) + w * log(rates(k)))
        return
      end if
    end do
  end function interpolated

end module sph_growth
