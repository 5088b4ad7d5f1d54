!> Skipping what the scene does not need (docs/physics.md, "Translation
!> invariance"): a flow that starts on the regular lattice, with a drive
!> uniform along x, keeps every particle of a row in one state. Stepping one
!> column, over a periodic length of dx with every image within the support,
!> gives the lattice's answer for nx times less work; the outputs are then
!> expanded to the case's nx columns.
!>
!> The reduction is exact only while the x-invariant state is stable, and
!> on the full lattice it is not always: an x-varying mode grows from
!> rounding at a rate that rises with the Reynolds number (sph_growth). A
!> single column has no room for that mode and would report a clean answer
!> the lattice never reaches. So reduction = 'auto' steps one column only
!> where the measured growth, with the shifting the case uses, keeps the
!> lattice's rows together to within 1e-10 of V_ref up to t_end (the
!> tolerance the project holds the two paths to), and the full lattice
!> elsewhere.
module sph_reduction
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: reduction_none
  use sph_particles, only: state_t, particle_kind
  use sph_growth, only: mode_growth, unmeasured_growth, growth_allowed
  use sph_text, only: number_text
  implicit none
  private
  public :: choose_lattice, expand_particles, output_index, output_count

contains

  !> Whether to step one column for the lattice (reduce), and the note that
  !> says which lattice and why.
  subroutine choose_lattice(c, reduce, note)
    type(case_t), intent(in) :: c
    logical, intent(out) :: reduce
    character(len=:), allocatable, intent(out) :: note
    real(dp) :: exponent

    reduce = .false.
    if (c%reduction_kind == reduction_none) then
      note = "reduction = 'none'"
    else if (c%n_bodies > 0) then
      note = 'not invariant along x: ' // trim(merge('a body   ', 'bodies   ', c%n_bodies == 1)) &
        // ' in the flow'
    else if (c%jitter > 0) then
      note = "not invariant along x: jitter = " // number_text(c%jitter)
    else if (c%perturbation_amplitude > 0) then
      note = "not invariant along x: perturbation_amplitude = " &
        // number_text(c%perturbation_amplitude)
    else if (c%nx == 1) then
      note = 'nx = 1'
    else
      exponent = mode_growth(c, c%shift_particles)
      if (exponent < 0) then
        note = 'invariant along x, but ' // unmeasured_growth(c)
      else if (exponent > growth_allowed) then
        note = 'invariant along x, but at Re = ' // number_text(c%reynolds) &
          // ' an x-varying mode would grow by e^' // number_text(exponent) &
          // ' by t_end (allowed e^' // number_text(growth_allowed) // ')'
      else
        reduce = .true.
        note = 'invariant along x; at Re = ' // number_text(c%reynolds) &
          // ' x-varying modes grow by at most e^' // number_text(exponent) &
          // ' by t_end (allowed e^' // number_text(growth_allowed) // ')'
      end if
    end if
  end subroutine choose_lattice

  !> The output index (1-based, in the case's nx columns) of stepped
  !> particle a, or of its first column when one column is stepped.
  pure integer function output_index(c, a)
    type(case_t), intent(in) :: c
    integer, intent(in) :: a
    output_index = ((a - 1) / c%columns) * c%nx + mod(a - 1, c%columns) + 1
  end function output_index

  !> How many particles the outputs show of the state: in the case's nx
  !> columns, the fluid's (fluid_only) or all.
  pure integer function output_count(c, s, fluid_only) result(n)
    type(case_t), intent(in) :: c
    type(state_t), intent(in) :: s
    logical, intent(in) :: fluid_only
    n = merge(s%n_fluid, size(s%x), fluid_only) * (c%nx / c%columns)
  end function output_count

  !> The particles of the case's nx columns from the stepped ones, the
  !> fluid's (fluid_only) or all, in the order of the state. With one column
  !> stepped, column c of a row is the stepped particle moved by c dx (its
  !> unwrapped x is x + wraps dx), each quantity else the same.
  subroutine expand_particles(c, s, fluid_only, x, y, u, v, rho, p, kind)
    type(case_t), intent(in) :: c
    type(state_t), intent(in) :: s
    logical, intent(in) :: fluid_only
    real(dp), allocatable, intent(out) :: x(:), y(:), u(:), v(:), rho(:), p(:)
    integer, allocatable, intent(out) :: kind(:)
    integer :: a, col, k, last, n

    n = output_count(c, s, fluid_only)
    allocate (x(n), y(n), u(n), v(n), rho(n), p(n), kind(n))
    last = merge(s%n_fluid, size(s%x), fluid_only)
    if (c%columns == c%nx) then
      x = s%x(:n); y = s%y(:n); u = s%u(:n); v = s%v(:n)
      rho = s%rho(:n); p = s%p(:n)
      kind = [(particle_kind(s, a), a = 1, n)]
      return
    end if
    do a = 1, last
      do col = 0, c%nx - 1
        k = (a - 1) * c%nx + col + 1
        x(k) = modulo(s%x(a) + (s%wraps(a) + col) * c%dx, c%length)
        y(k) = s%y(a); u(k) = s%u(a); v(k) = s%v(a)
        rho(k) = s%rho(a); p(k) = s%p(a); kind(k) = particle_kind(s, a)
      end do
    end do
  end subroutine expand_particles

end module sph_reduction
