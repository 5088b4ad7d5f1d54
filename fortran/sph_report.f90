!> A case as people read it (the report both front ends print before a
!> run) and as programs read it (JSON: the settings and the derived numbers).
module sph_report
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_settings, only: settings_json
  use sph_text, only: number_text, number_json, int_text, json_string, sci, fixed, &
    logical_json
  implicit none
  private
  public :: case_json, derived_json, case_report

contains

  !> {"settings": {...}, "derived": {...}}
  function case_json(case) result(json)
    type(case_t), intent(in) :: case
    character(len=:), allocatable :: json
    json = '{"settings": ' // settings_json(case%settings_t) // ', "derived": ' &
      // derived_json(case) // '}'
  end function case_json

  function derived_json(c) result(json)
    type(case_t), intent(in) :: c
    character(len=:), allocatable :: json
    json = '{' // jr('dx', c%dx) // jr('h', c%h) // jr('cutoff', c%cutoff) &
      // ji('layers', c%layers) // ji('n_fluid', c%n_fluid_out) &
      // ji('n_wall', c%n_total_out - c%n_fluid_out) // ji('n_total', c%n_total_out) &
      // ji('columns', c%columns) // ji('n_stepped', c%n_total) &
      // jr('period', c%period) // ji('images', c%images) &
      // '"reduction": ' // json_string(c%reduction_note) // ', ' &
      // jr('v_ref', c%v_ref) // jr('reynolds', c%reynolds) &
      // jr('c', c%c) // jr('mach', c%mach) &
      // jr('dt_acoustic', c%dt_acoustic) // jr('dt_force', c%dt_force) &
      // jr('dt_viscous', c%dt_viscous) // jr('dt', c%dt_used) &
      // ji('n_steps', c%n_steps) &
      // jr('viscous_lattice_sum', c%viscous_lattice_sum) &
      // jr('viscous_scale', c%viscous_scale) &
      // '"v_ref_of": ' // json_string(trim(merge('periodic state', 'steady state  ', &
      c%oscillating))) // ', ' &
      // jr('womersley_number', womersley_number(c)) &
      // jr('dt_oscillation', c%dt_oscillation) &
      // jr('wall_shear_scale', c%wall_shear_scale) &
      // jr('flow_rate_scale', c%flow_rate_scale) &
      // '"shifting": ' // logical_json(c%shift_particles) // ', ' &
      // jr('shift_diffusivity', c%shift_diffusivity) &
      // ji('density_reinit_interval', c%reinit_interval) &
      // '"semi_implicit_density": ' // logical_json(c%semi_implicit_density) // ', ' &
      // '"output_dir": ' // json_string(c%out_dir) // '}'
  contains
    function jr(name, value) result(text)
      character(len=*), intent(in) :: name
      real(dp), intent(in) :: value
      character(len=:), allocatable :: text
      text = '"' // name // '": ' // number_json(value) // ', '
    end function jr
    function ji(name, value) result(text)
      character(len=*), intent(in) :: name
      integer, intent(in) :: value
      character(len=:), allocatable :: text
      text = '"' // name // '": ' // int_text(value) // ', '
    end function ji
  end function derived_json

  !> The derived numbers as the lines both front ends print before a run.
  function case_report(c) result(text)
    type(case_t), intent(in) :: c
    character(len=:), allocatable :: text
    character(len=*), parameter :: nl = achar(10)

    text = 'particles    ' // int_text(c%n_fluid_out) // ' fluid (' // int_text(c%nx) &
      // ' x ' // int_text(c%ny) // ') + ' // int_text(c%n_total_out - c%n_fluid_out) &
      // ' virtual (' // int_text(c%layers) // ' layers a wall) = ' &
      // int_text(c%n_total_out) // nl
    if (c%columns == c%nx) then
      text = text // 'lattice      all ' // int_text(c%nx) // ' columns stepped (' &
        // c%reduction_note // ')' // nl
    else
      text = text // 'lattice      1 column stepped for all ' // int_text(c%nx) &
        // ', with its periodic images (' // c%reduction_note // ')' // nl
    end if
    text = text // 'resolution   dx = ' // sci(c%dx) // ' m, h = ' // sci(c%h) // ' m (' &
      // fixed(c%h_factor) // ' dx), ' // c%kernel // ' kernel, support ' &
      // fixed(c%cutoff / c%h) // ' h' // nl
    text = text // 'flow         F = ' // sci(c%body_force) // ' m/s^2, walls ' &
      // sci(c%u_bottom) // ' / ' // sci(c%u_top) // ' m/s, nu = ' // sci(c%nu) &
      // ' m^2/s' // nl
    if (c%oscillating) text = text // 'oscillating  amplitudes F ' &
      // sci(c%body_force_amplitude) // ' m/s^2, walls ' // sci(c%u_bottom_amplitude) &
      // ' / ' // sci(c%u_top_amplitude) // ' m/s at ' // number_text(c%oscillation_frequency) &
      // ' Hz, Womersley number (height/2) sqrt(w/nu) = ' // fixed(womersley_number(c)) // nl
    text = text // 'reference    V_ref = ' // sci(c%v_ref) // ' m/s'
    if (c%oscillating) then
      text = text // ' (the periodic state''s largest |u| over a period)'
    else
      text = text // ' (the steady profile''s largest |u|)'
    end if
    text = text // ', Re = V_ref height / nu = ' // number_text(c%reynolds) // nl
    text = text // 'sound speed  c = ' // sci(c%c) // ' m/s'
    if (c%sound_speed > 0) then
      text = text // ' (set)'
    else
      text = text // ' (Morris: c^2 = max(V^2, nu V/L, F L) / 0.01)'
    end if
    text = text // ', Mach ' // fixed(c%mach) // nl
    text = text // 'time step    dt = ' // sci(c%dt_used) // ' s'
    if (c%dt == 0) text = text // ' (dt = 0: the smallest limit)'
    text = text // nl
    text = text // '  acoustic   0.25 h / c          = ' // sci(c%dt_acoustic) &
      // ' s, dt is ' // fixed(c%dt_used / c%dt_acoustic) // ' of it' // nl
    if (c%force_peak /= 0) then
      text = text // '  force      0.25 sqrt(h / |F|)  = ' // sci(c%dt_force) &
        // ' s, dt is ' // fixed(c%dt_used / c%dt_force) // ' of it' // nl
    else
      text = text // '  force      0.25 sqrt(h / |F|)  = none (F = 0)' // nl
    end if
    text = text // '  viscous    0.125 h^2 / nu      = ' // sci(c%dt_viscous) &
      // ' s, dt is ' // fixed(c%dt_used / c%dt_viscous) // ' of it' // nl
    if (c%oscillating) text = text // '  period     1 / (100 f)         = ' &
      // sci(c%dt_oscillation) // ' s, dt is ' // fixed(c%dt_used / c%dt_oscillation) &
      // ' of it' // nl
    text = text // 'stability    ' // c%shifting_note
    if (c%reinit_interval > 0) text = text // '; density re-initialised every ' &
      // int_text(c%reinit_interval) // ' steps'
    if (c%semi_implicit_density) text = text // '; euler: density from the kicked' &
      // ' velocities (c^2 dt / nu = ' // number_text(c%c**2 * c%dt_used / c%nu) // ')'
    text = text // nl
    text = text // 'run          ' // int_text(c%n_steps) // ' steps to t_end = ' &
      // number_text(c%t_end) // ' s, integrator ' // c%integrator // ', search ' &
      // c%neighbour_search // ', walls ' // c%wall_rule // ', eta ' &
      // number_text(c%eta_factor) // ' h, viscous factor ' // fixed(c%viscous_scale) &
      // nl // c%warnings
  end function case_report

  !> alpha = (height / 2) sqrt(omega / nu); 0 for a steady drive.
  pure real(dp) function womersley_number(c) result(alpha)
    type(case_t), intent(in) :: c
    alpha = 0
    if (c%oscillating) alpha = c%height / 2 * sqrt(c%omega / c%nu)
  end function womersley_number

end module sph_report
