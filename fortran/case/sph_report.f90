!> A case as people read it (the report both front ends print before a
!> run) and as programs read it (JSON: the settings and the derived numbers).
module sph_report
  use sph_kinds, only: dp
  use sph_case_type, only: case_t, derived_json
  use sph_settings, only: settings_json
  use sph_json, only: json_object_t, json_array_t
  use sph_values, only: reals_json
  use sph_text, only: number_text, int_text, sci, fixed
  use sph_solids, only: solid_t, motion_t, solids_of, first_body, bottom_wall, top_wall, body, &
    moves
  use sph_periodic, only: cell_box
  use sph_shapes, only: shape_names, shape_description, shape_outline, shape_area, &
    shape_moment
  implicit none
  private
  public :: case_json, case_report, solids_json, solid_name

  !> Every how many outline points the JSON keeps (sph_shapes: 512 a body,
  !> 128 kept: enough to draw).
  integer, parameter :: outline_stride = 4

  real(dp), parameter :: pi = 3.14159265358979323846_dp

contains

  !> {"settings": {...}, "derived": {...}, "solids": [...]}
  function case_json(case) result(json)
    type(case_t), intent(in) :: case
    character(len=:), allocatable :: json
    type(json_object_t) :: j
    call j%add_json('settings', settings_json(case%settings_t))
    call j%add_json('derived', derived_json(case))
    call j%add_json('solids', solids_json(case))
    json = j%text()
  end function case_json

  !> The solids of the case (sph_solids), each as {"id", "name", "kind"
  !> (its particles' kind), "shape", "area", "moment" (the polar second
  !> moment of area about the reference point), "reference_point",
  !> "outline": {"x": [...], "y": [...]}} (a closed outline
  !> counter-clockwise, unwrapped across the periods; a wall's, its line
  !> over the period).
  function solids_json(case) result(json)
    type(case_t), intent(in) :: case
    character(len=:), allocatable :: json
    type(solid_t), allocatable :: solids(:)
    type(json_array_t) :: list
    integer :: k
    solids = solids_of(case)
    do k = 1, size(solids)
      call list%add_json(solid_json(solids(k)))
    end do
    json = list%text(by_line=.true.)

  contains

    function solid_json(solid) result(json)
      type(solid_t), intent(in) :: solid
      character(len=:), allocatable :: json
      type(json_object_t) :: one, outline
      real(dp), allocatable :: x(:), y(:), r(:)
      associate (shape => solid%shape)
        call shape_outline(shape, cell_box(case), x, y, r)
        if (size(x) > 2) then
          x = x(::outline_stride)
          y = y(::outline_stride)
        end if
        call outline%add_json('x', reals_json(x))
        call outline%add_json('y', reals_json(y))
        call one%add('id', solid%id)
        call one%add('name', solid_name(solid))
        call one%add('kind', solid%kind)
        call one%add('shape', trim(shape_names(shape%kind)))
        call one%add('area', shape_area(shape))
        call one%add('moment', shape_moment(shape))
        call one%add_json('reference_point', reals_json([shape%x_ref, shape%y_ref]))
        call one%add_json('outline', outline%text())
        if (solid%kind == body) call one%add_json('motion', motion_json(solid%motion))
      end associate
      json = one%text()
    end function solid_json

    !> A body's motion as the settings give it (sph_solids, motion_t).
    function motion_json(m) result(json)
      type(motion_t), intent(in) :: m
      character(len=:), allocatable :: json
      type(json_object_t) :: j
      call j%add('u', m%u)
      call j%add('v', m%v)
      call j%add('spin', m%spin)
      call j%add('amplitude_x', m%amplitude_x)
      call j%add('amplitude_y', m%amplitude_y)
      call j%add('amplitude_angle', m%amplitude_angle)
      call j%add('frequency', m%omega / (2 * pi))
      call j%add('phase', m%phase)
      json = j%text()
    end function motion_json

  end function solids_json

  !> A body's motion in the report's words: 'held fixed', or what moves it
  !> (sph_solids, the law of &bodies).
  function motion_description(m) result(text)
    type(motion_t), intent(in) :: m
    character(len=:), allocatable :: text
    if (.not. moves(m)) then
      text = 'held fixed'
      return
    end if
    text = 'moving:'
    if (m%u /= 0 .or. m%v /= 0) text = text // ' velocity (' // sci(m%u) // ', ' &
      // sci(m%v) // ') m/s'
    if (m%spin /= 0) text = text // ' spin ' // sci(m%spin) // ' 1/s'
    if (m%omega > 0 .and. (m%amplitude_x /= 0 .or. m%amplitude_y /= 0 &
        .or. m%amplitude_angle /= 0)) text = text // ' oscillating (' &
      // sci(m%amplitude_x) // ', ' // sci(m%amplitude_y) // ') m, ' &
      // sci(m%amplitude_angle) // ' rad at ' // number_text(m%omega / (2 * pi)) &
      // ' Hz, phase ' // number_text(m%phase)
  end function motion_description

  !> 'bottom wall', 'top wall', 'body 1', ...
  function solid_name(solid) result(name)
    type(solid_t), intent(in) :: solid
    character(len=:), allocatable :: name
    select case (solid%kind)
    case (bottom_wall)
      name = 'bottom wall'
    case (top_wall)
      name = 'top wall'
    case default
      name = 'body ' // int_text(solid%number)
    end select
  end function solid_name

  !> The derived numbers as the lines both front ends print before a run.
  function case_report(c) result(text)
    type(case_t), intent(in) :: c
    character(len=:), allocatable :: text
    character(len=*), parameter :: nl = achar(10)
    integer :: k
    type(solid_t), allocatable :: solids(:)

    text = 'particles    ' // int_text(c%n_fluid_out) // ' fluid (' // int_text(c%nx) &
      // ' x ' // int_text(c%ny) // ') + '
    if (c%periodic_y) then
      text = text // int_text(c%n_body_out) // ' of bodies (periodic across y, no walls)'
    else
      text = text // int_text(c%n_total_out - c%n_fluid_out) // ' virtual (' &
        // int_text(c%layers) // ' layers a wall'
      if (c%n_bodies > 0) text = text // ', ' // int_text(c%n_body_out) // ' of bodies'
      text = text // ')'
    end if
    text = text // ' = ' // int_text(c%n_total_out) // nl
    solids = solids_of(c)
    do k = first_body(c), size(solids)
      text = text // column_name(solid_name(solids(k))) &
        // shape_description(solids(k)%shape, c%dx) // ', ' &
        // motion_description(solids(k)%motion) // nl
    end do
    if (c%n_bodies > 0) text = text // 'solid        phi = ' // fixed(c%solid_fraction) &
      // ' (nominal), phi_eff = 1 - n_fluid dx^2 / (length height) = ' &
      // fixed(c%solid_fraction_effective) // '; no exact solution: the report gives Q,' &
      // ' K and the forces' // nl
    if (c%columns == c%nx) then
      text = text // 'lattice      all ' // int_text(c%nx) // ' columns stepped (' &
        // c%reduction_note // ')' // nl
    else
      text = text // 'lattice      1 column stepped for all ' // int_text(c%nx) &
        // ', with its periodic images (' // c%reduction_note // ')' // nl
    end if
    text = text // 'resolution   dx = ' // sci(c%dx) // ' m, h = ' // sci(c%h) // ' m (' &
      // fixed(c%h_factor_used) // ' dx), ' // c%kernel_used // ' kernel, support ' &
      // fixed(c%cutoff / c%h) // ' h (' // c%kernel_note // ')' // nl
    text = text // 'flow         F = ' // sci(c%body_force) // ' m/s^2, '
    if (.not. c%periodic_y) text = text // 'walls ' // sci(c%u_bottom) // ' / ' &
      // sci(c%u_top) // ' m/s, '
    text = text // 'nu = ' // sci(c%nu) // ' m^2/s' // nl
    if (c%oscillating) text = text // 'oscillating  amplitudes F ' &
      // sci(c%body_force_amplitude) // ' m/s^2, walls ' // sci(c%u_bottom_amplitude) &
      // ' / ' // sci(c%u_top_amplitude) // ' m/s at ' // number_text(c%oscillation_frequency) &
      // ' Hz, Womersley number (height/2) sqrt(w/nu) = ' // fixed(c%womersley_number) // nl
    text = text // 'reference    V_ref = ' // sci(c%v_ref) // ' m/s'
    if (c%reference_speed > 0) then
      text = text // ' (reference_speed)'
    else if (c%n_bodies > 0) then
      text = text // ' (' // c%v_ref_of // ')'
    else if (c%oscillating) then
      text = text // ' (the periodic state''s largest |u| over a period)'
    else
      text = text // ' (the steady profile''s largest |u|)'
    end if
    text = text // ', Re = V_ref height / nu = ' // number_text(c%reynolds) // nl
    text = text // 'sound speed  c = ' // sci(c%c) // ' m/s'
    if (c%sound_speed > 0) then
      text = text // ' (set)'
    else
      text = text // ' (Morris: c^2 = max(V^2, nu V/L, F L) / 0.01'
      if (c%body_acceleration_peak > c%force_peak) text = text // ', F the bodies'' acceleration'
      text = text // ')'
    end if
    text = text // ', Mach ' // fixed(c%mach) // nl
    text = text // 'time step    dt = ' // sci(c%dt_used) // ' s'
    if (c%dt == 0) text = text // ' (dt = 0: the smallest limit)'
    text = text // nl
    text = text // '  acoustic   0.25 h / c          = ' // sci(c%dt_acoustic) &
      // ' s, dt is ' // fixed(c%dt_used / c%dt_acoustic) // ' of it' // nl
    if (c%body_acceleration_peak > c%force_peak) then
      text = text // '  force      0.25 sqrt(h / |a|)  = ' // sci(c%dt_force) &
        // ' s, dt is ' // fixed(c%dt_used / c%dt_force) // ' of it (a: the bodies'' ' &
        // 'acceleration)' // nl
    else if (c%force_peak /= 0) then
      text = text // '  force      0.25 sqrt(h / |F|)  = ' // sci(c%dt_force) &
        // ' s, dt is ' // fixed(c%dt_used / c%dt_force) // ' of it' // nl
    else
      text = text // '  force      0.25 sqrt(h / |F|)  = none (F = 0)' // nl
    end if
    text = text // '  viscous    0.125 h^2 / nu      = ' // sci(c%dt_viscous) &
      // ' s, dt is ' // fixed(c%dt_used / c%dt_viscous) // ' of it' // nl
    if (c%oscillating .or. c%bodies_oscillate) text = text &
      // '  period     1 / (100 f)         = ' &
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

  !> A name as the report's first column (13 characters).
  function column_name(name) result(text)
    character(len=*), intent(in) :: name
    character(len=13) :: text
    text = name
  end function column_name

end module sph_report
