!> The x-varying instability of sheared particle rows (docs/physics.md,
!> "The x-varying instability"): how fast it grows, measured, and the
!> decisions that follow from it. On the full lattice a mode that varies
!> along x grows from rounding (about 1e-15 V_ref) at a rate proportional to
!> the shear, about 0.6 Re nu / height^2; particle shifting (shifting = 'on')
!> damps it, and with the Wendland C2 kernel shifted it decays even at
!> Re = 100, where with the quintic it still grows. kernel = 'auto' takes
!> the Wendland C2 above Re = 30 in a channel without bodies; shifting =
!> 'auto' shifts where the mode would otherwise pass 1e-10 V_ref by t_end;
!> reduction = 'auto' steps one column only where the mode, with the
!> shifting chosen, stays below 1e-10 V_ref (sph_reduction).
module sph_growth
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: shifting_on, shifting_off, kernel_auto, kernel_quintic, &
    kernel_wendland, kernel_cubic
  use sph_kernels, only: kernel_name
  use sph_text, only: number_text, int_text
  implicit none
  private
  public :: mode_growth, unmeasured_growth, choose_kernel, choose_shifting, growth_allowed
  public :: auto_reinit_interval

  !> Growth rates in nu / height^2 at the Reynolds numbers measured by
  !> benchmarks/stability.py (results/stability.md), for each kernel.
  !> The quintic's: the largest over Poiseuille and Couette flow at 20 x 40
  !> and 40 x 80 and, at Re = 10, over one setting at a time (h / dx 1.3,
  !> kdk, c x 2, dt x 0.5, mirror walls, re-initialisation alone, shifting
  !> beta 0.5, a seed), kept no lower than an earlier study's figures and
  !> non-decreasing in Re. The Wendland C2's (at h = 2 dx): the largest
  !> over the same flows at 20 x 40 (and 40 x 80 at Re = 100, shifted),
  !> unshifted no lower than the quintic's, shifted floored at the quintic's
  !> smallest (0.31) where the mode decays, so that the bound stays finite,
  !> and non-decreasing in Re
  !> (measured shifted: at most 0.12 to Re = 10, 0.38 at Re = 30, -0.40 at
  !> Re = 100; unshifted it grows faster than the quintic's above Re = 10,
  !> 35.9 at Re = 30 and 115 at Re = 100). Between them log-linear;
  !> beyond the last, unknown. Finer lattices than 40 x 80 are
  !> extrapolated (at Re = 10 shifted, the quintic's 40 x 80 grew at 0.76
  !> where 20 x 40 decayed).
  real(dp), parameter :: measured_re(6) = [0.1_dp, 1.0_dp, 3.0_dp, 10.0_dp, 30.0_dp, 100.0_dp]
  real(dp), parameter :: quintic_unshifted(6) = &
    [0.31_dp, 1.03_dp, 2.29_dp, 10.2_dp, 19.3_dp, 62.0_dp]
  real(dp), parameter :: quintic_shifted(6) = &
    [0.31_dp, 0.31_dp, 0.31_dp, 1.09_dp, 1.09_dp, 10.7_dp]
  real(dp), parameter :: wendland_unshifted(6) = &
    [0.31_dp, 1.03_dp, 2.95_dp, 10.4_dp, 35.9_dp, 115.0_dp]
  real(dp), parameter :: wendland_shifted(6) = &
    [0.31_dp, 0.31_dp, 0.31_dp, 0.31_dp, 0.38_dp, 0.38_dp]
  !> The cubic spline's (at 1.1 dx, 20 x 40, to Re = 30 only): as the
  !> Wendland C2's, unshifted no lower than the quintic's; shifted it grows
  !> faster than the quintic (1.53 at Re = 1, 5.15 at Re = 30).
  real(dp), parameter :: cubic_unshifted(5) = [0.31_dp, 1.03_dp, 2.44_dp, 10.2_dp, 30.6_dp]
  real(dp), parameter :: cubic_shifted(5) = [0.31_dp, 1.53_dp, 1.53_dp, 3.36_dp, 5.15_dp]
  !> The mode starts at about 1e-15 V_ref; it stays below 1e-10 V_ref while
  !> growth t_end <= ln(1e5).
  real(dp), parameter :: growth_allowed = 11.5_dp
  !> Steps between re-initialisations of the density with shifting on,
  !> when density_reinit = -1 (its default).
  integer, parameter :: auto_reinit_interval = 20
  !> kernel = 'auto' takes the Wendland C2 above this Reynolds number (in a
  !> channel without bodies): the quintic, shifted, holds the rows to
  !> Re = 30 (rate 1.09) and not at Re = 100 (10.7).
  real(dp), parameter :: wendland_above_re = 30.0_dp
  !> The Wendland C2's rates hold from this many particles across: at
  !> 10 x 20, Re = 100, shifted, the mode grew (15 nu / height^2) where at
  !> 20 x 40 it decays, so coarser lattices count as unmeasured.
  integer, parameter :: wendland_measured_ny = 40

contains

  !> The exponent the mode grows by up to t_end (rate x t_end), with or
  !> without shifting, for the case's kernel; -1 where it is unknown:
  !> beyond the kernel's measured Reynolds numbers, the Wendland C2 at
  !> another h than 2 dx (at 1.1 dx, Re = 100, shifted, it grew at 10.4) or
  !> on fewer than wendland_measured_ny particles across, the cubic spline
  !> at another h than 1.1 dx. (The quintic's rows, measured at 1.1 dx and,
  !> at Re = 10, 1.3 dx, are taken for any h.)
  real(dp) function mode_growth(c, shifted) result(exponent)
    type(case_t), intent(in) :: c
    logical, intent(in) :: shifted
    real(dp) :: rate
    rate = -1
    if (c%kernel_id == kernel_quintic) then
      rate = interpolated(c%reynolds, merge(quintic_shifted, quintic_unshifted, shifted))
    else if (c%kernel_id == kernel_wendland .and. c%ny >= wendland_measured_ny &
        .and. abs(c%h_factor_used - 2) < 1.0e-9_dp) then
      rate = interpolated(c%reynolds, merge(wendland_shifted, wendland_unshifted, shifted))
    else if (c%kernel_id == kernel_cubic .and. abs(c%h_factor_used - 1.1_dp) < 1.0e-9_dp) then
      rate = interpolated(c%reynolds, merge(cubic_shifted, cubic_unshifted, shifted))
    end if
    exponent = -1
    if (rate >= 0) exponent = rate * c%t_end * c%nu / c%height**2
  end function mode_growth

  !> Why mode_growth is unknown for the case, for the report.
  function unmeasured_growth(c) result(text)
    type(case_t), intent(in) :: c
    character(len=:), allocatable :: text
    text = 'the growth of x-varying modes is unmeasured for the ' // c%kernel_used &
      // ' kernel at h = ' // number_text(c%h_factor_used) // ' dx, ' &
      // int_text(c%ny) // ' particles across, Re = ' // number_text(c%reynolds)
  end function unmeasured_growth

  !> kernel = 'auto': the Wendland C2 at its h (2 dx) in a channel without
  !> bodies above Re = wendland_above_re when h_factor = 0, else the quintic
  !> (the paper's; the Wendland C2 at the splines' 1.1 dx grows as the
  !> quintic does and is far less accurate); any other value as given.
  subroutine choose_kernel(c, kernel, note)
    type(case_t), intent(in) :: c
    integer, intent(out) :: kernel
    character(len=:), allocatable, intent(out) :: note

    if (c%kernel_kind /= kernel_auto) then
      kernel = c%kernel_kind
      note = "kernel = '" // trim(kernel_name(kernel)) // "'"
    else if (c%n_bodies > 0) then
      kernel = kernel_quintic
      note = "kernel 'auto': the quintic with a body"
    else if (c%h_factor /= 0) then
      kernel = kernel_quintic
      note = "kernel 'auto': the quintic, since h_factor is set (the Wendland C2 above" &
        // " Re = " // number_text(wendland_above_re) // " needs h_factor = 0, its 2 dx)"
    else if (c%reynolds > wendland_above_re * (1 + 1.0e-9_dp)) then
      kernel = kernel_wendland
      note = "kernel 'auto': the Wendland C2 at Re = " // number_text(c%reynolds) &
        // ' > ' // number_text(wendland_above_re) // ', where the quintic''s sheared rows' &
        // ' grow even shifted'
    else
      kernel = kernel_quintic
      note = "kernel 'auto': the quintic at Re = " // number_text(c%reynolds) &
        // ' <= ' // number_text(wendland_above_re)
    end if
  end subroutine choose_kernel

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
        note = "shifting on: " // unmeasured_growth(c)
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
    do k = 2, size(rates)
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
