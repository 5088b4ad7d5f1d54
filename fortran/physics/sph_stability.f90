!> Blow-up detection. A run is stopped, with a diagnosis, at the first check
!> that finds any of, in this order:
!>   non-finite  a position, velocity or density that is NaN or infinite;
!>   density     |rho - rho0| / rho0 above max_density_deviation (3 %);
!>   outside     a fluid particle beyond a wall (y < 0 or y > height);
!>   speed       |v| above max_speed_factor (50) x V_ref.
!> The check is a single pass over the fluid, run every check_interval steps.
module sph_stability
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_reduction, only: output_index
  use sph_text, only: number_text, int_text
  use sph_particles, only: state_t
  use sph_solids, only: body_holding
  use sph_periodic, only: cell_box
  implicit none
  private
  public :: find_blow_up, diagnosis_t, row_spread, row_watch_t, watch_rows, watch_spread

  !> What a failed check found: the criterion, where and when, the values
  !> there, and a paragraph for people (message). Written as diagnosis.json
  !> (sph_output).
  type :: diagnosis_t
    character(len=:), allocatable :: criterion   !< non-finite, density, outside, inside body, speed
    integer :: step = 0
    real(dp) :: time = 0
    integer :: particle = 0      !< 1-based, among the fluid particles of the nx columns
    real(dp) :: x = 0, y = 0, u = 0, v = 0, rho = 0, p = 0
    real(dp) :: value = 0, threshold = 0
    character(len=:), allocatable :: message
  end type diagnosis_t

  !> The early warning (docs/physics.md, "The x-varying instability"): in a
  !> run that starts invariant along x on the full lattice, the checks also
  !> follow the spread of u along the rows. It starts near rounding (1e-14
  !> V_ref); the watch notes when it first passes each decade from 1e-12 up,
  !> and when it has grown by three decades at a steady exponential rate,
  !> warns once, with the rate: long before the density criterion fires
  !> (at a spread of about 1e-2).
  type :: row_watch_t
    real(dp) :: crossed(4) = -1      !< times the spread passed 1e-12, 1e-11, 1e-10, 1e-9
    integer :: decades = 0           !< decades passed from 1e-12
    logical :: warned = .false.
    real(dp) :: rate = 0             !< the growth rate warned of [1/s]
    character(len=:), allocatable :: message
  end type row_watch_t

  !> The spread (over V_ref) the watch starts from, and the one at which it
  !> warns: three decades of steady growth above the floor.
  real(dp), parameter :: watch_floor = 1.0e-12_dp, watch_spread = 1.0e3_dp * watch_floor

contains

  !> The largest spread of u along a row of the lattice, over V_ref: how far
  !> the flow has left translation invariance (0 with one column stepped).
  !> Rows are rows of particles as they were laid out (sph_particles).
  real(dp) function row_spread(case, u) result(spread)
    type(case_t), intent(in) :: case
    real(dp), intent(in) :: u(:)
    integer :: row, first, last
    spread = 0
    do row = 1, case%ny
      first = (row - 1) * case%columns + 1
      last = row * case%columns
      spread = max(spread, maxval(u(first:last)) - minval(u(first:last)))
    end do
    spread = spread / case%v_ref
  end function row_spread

  !> Follows the spread along the rows at time t; sets watch%message (once)
  !> when it grows exponentially by three decades from 1e-12.
  subroutine watch_rows(case, watch, t, u)
    type(case_t), intent(in) :: case
    type(row_watch_t), intent(inout) :: watch
    real(dp), intent(in) :: t
    real(dp), intent(in) :: u(:)
    real(dp) :: spread, first, second
    integer :: k
    character(len=120) :: remedy

    if (watch%warned) return
    spread = row_spread(case, u)
    do while (watch%decades < 4)
      if (spread < watch_floor * 10.0_dp**watch%decades) exit
      watch%decades = watch%decades + 1
      k = watch%decades
      watch%crossed(k) = t
      if (k == 4) then
        ! Steady growth: the two decades took times within a factor 3.
        first = watch%crossed(2) - watch%crossed(1)
        second = watch%crossed(3) - watch%crossed(2)
        if (first > 0 .and. second > 0 .and. max(first, second) < 3 * min(first, second)) then
          watch%rate = log(1.0e3_dp) / (t - watch%crossed(1))
          if (case%shift_particles) then
            remedy = 'a larger shifting_coefficient damps it harder (docs/physics.md)'
          else
            remedy = 'shifting = ''on'' damps this mode'
          end if
          watch%warned = .true.
          watch%message = 'warning: an x-varying mode grows along the rows at ' &
            // number_text(watch%rate * case%height**2 / case%nu) // ' nu/height^2 (' &
            // number_text(watch%rate) // ' /s; the spread of u along a row passed ' &
            // number_text(watch_spread) // ' V_ref at t = ' // number_text(t) &
            // ' s): the flow is leaving' &
            // ' translation invariance; ' // trim(remedy)
        end if
      end if
    end do
  end subroutine watch_rows

  !> status = 0 if the fluid of the state is sound, else 3 with the
  !> diagnosis.
  subroutine find_blow_up(case, s, status, diagnosis)
    type(case_t), intent(in) :: case
    type(state_t), intent(in) :: s
    integer, intent(out) :: status
    type(diagnosis_t), intent(out) :: diagnosis
    integer :: i, worst, inside, step
    real(dp) :: value, threshold, speed_limit, depth
    character(len=16) :: criterion
    character(len=1024) :: text

    status = 0
    worst = 0
    step = s%step
    associate (n => s%n_fluid, x => s%x, y => s%y, u => s%u, v => s%v, rho => s%rho, &
        p => s%p)
      do i = 1, n
        if (.not. (abs(x(i)) < huge(1.0_dp) .and. abs(y(i)) < huge(1.0_dp) &
            .and. abs(u(i)) < huge(1.0_dp) .and. abs(v(i)) < huge(1.0_dp) &
            .and. abs(rho(i)) < huge(1.0_dp))) then
          worst = i
          criterion = 'non-finite'
          value = huge(1.0_dp)
          threshold = huge(1.0_dp)
          text = 'a position, velocity or density became NaN or infinite'
          exit
        end if
      end do
      if (worst == 0) then
        worst = maxloc(abs(rho(:n) - case%rho0), dim=1)
        value = abs(rho(worst) - case%rho0) / case%rho0
        threshold = case%max_density_deviation
        criterion = 'density'
        text = 'the density deviates from rho0 by ' // trim(number_text(100 * value)) &
          // ' %, above max_density_deviation = ' // trim(number_text(100 * threshold)) &
          // ' %: pressure waves are not resolved (dt against the acoustic limit,' &
          // ' or c too low for the flow speed)'
        if (value <= threshold) worst = 0
      end if
      if (worst == 0) then
        do i = 1, n
          if (y(i) < 0 .or. y(i) > case%height) then
            worst = i
            criterion = 'outside'
            value = y(i)
            threshold = case%height
            text = 'a fluid particle crossed a wall (y outside [0, height]): the' &
              // ' wall did not hold it, the step is far too large or the' &
              // ' particle distribution broke down'
            exit
          end if
        end do
      end if
      if (worst == 0 .and. case%n_bodies > 0) then
        do i = 1, n
          call body_holding(s%solids, cell_box(case), s%x(i), s%y(i), inside, depth)
          if (depth > 0.5_dp * case%cutoff) then
            worst = i
            criterion = 'inside body'
            value = depth
            threshold = 0.5_dp * case%cutoff
            text = 'a fluid particle is ' // trim(number_text(depth / case%dx)) &
              // ' dx inside body ' // trim(int_text(s%solids(inside)%number)) &
              // ', past half the kernel support: the body''s particles did not hold it' &
              // ' (the step is far too large, or the particle distribution broke down)'
            exit
          end if
        end do
      end if
      if (worst == 0) then
        speed_limit = case%max_speed_factor * case%v_ref
        worst = maxloc(u(:n)**2 + v(:n)**2, dim=1)
        value = sqrt(u(worst)**2 + v(worst)**2)
        threshold = speed_limit
        criterion = 'speed'
        text = 'a particle moves at ' // trim(number_text(value / case%v_ref)) &
          // ' V_ref, above max_speed_factor = ' // trim(number_text(case%max_speed_factor)) &
          // ': the scheme amplifies instead of damping (dt against the viscous' &
          // ' limit, for this integrator)'
        if (value <= threshold) worst = 0
      end if
    end associate
    if (worst == 0) return

    status = 3
    text = 'unstable run: ' // trim(criterion) // ' at step ' // trim(int_text(step)) &
      // ', t = ' // trim(number_text(step * case%dt_used)) // ' s, fluid particle ' &
      // trim(int_text(output_index(case, worst))) // ' at (x, y) = (' &
      // trim(number_text(s%x(worst))) &
      // ', ' // trim(number_text(s%y(worst))) // ') m: ' // trim(text) &
      // '. dt = ' // trim(number_text(case%dt_used)) // ' s is ' &
      // trim(number_text(case%dt_used / case%dt_viscous)) // ' of the viscous and ' &
      // trim(number_text(case%dt_used / case%dt_acoustic)) // ' of the acoustic limit.'
    ! Particles streaming past a body lose their arrangement within a few
    ! dx travelled unless shifted (docs/physics.md, "Bodies").
    if (case%n_bodies > 0 .and. .not. case%shift_particles) text = trim(text) &
      // ' With a body, fluid streaming past it needs shifting: shifting = ''on'',' &
      // ' shifting_coefficient = 5, density_reinit = 1 (docs/physics.md, "Bodies").'
    ! Member by member: gfortran garbles deferred-length texts in a
    ! structure constructor.
    diagnosis%criterion = trim(criterion)
    diagnosis%step = step
    diagnosis%time = step * case%dt_used
    diagnosis%particle = output_index(case, worst)
    diagnosis%x = s%x(worst); diagnosis%y = s%y(worst)
    diagnosis%u = s%u(worst); diagnosis%v = s%v(worst)
    diagnosis%rho = s%rho(worst); diagnosis%p = s%p(worst)
    diagnosis%value = value; diagnosis%threshold = threshold
    diagnosis%message = trim(text)

  end subroutine find_blow_up

end module sph_stability
