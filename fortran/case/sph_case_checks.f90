!> The checks of a case that are more than a range or a choice (those come
!> from the table, sph_settings): they need several settings or derived
!> numbers. Each refusal is one line naming the setting, its value and what
!> is accepted, and its kind (sph_refusals) is the status: a value alone
!> out of bounds, settings that do not go together, or a limit of the
!> method or the machine. A broken stability limit is refused unless
!> allow_unstable, which turns it into a warning.
module sph_case_checks
  use sph_kinds, only: dp
  use sph_case_type, only: case_t
  use sph_case_derive, only: support_cells, max_particles
  use sph_schedule, only: max_steps, max_output_times
  use sph_text, only: number_text, int_text
  use sph_refusals, only: refused_value, refused_combination, refused_limit
  use sph_settings, only: body_particles_fitted
  use sph_settings, only: wall_rule_mirror, wall_rule_shepard, setting_count, setting_names, &
    setting_groups, setting_types, setting_list_size, setting_value, setting_optional
  use sph_solids, only: solid_t, motion_t, solids_of, first_body, pose_at, moves
  use sph_periodic, only: periodic_box_t, cell_box, separation, wrap_everywhere, wrap_periodic
  use sph_shapes, only: shape_extent, inscribed_radius, shape_outline, signed_distance, &
    reach_radius, shape_polygon
  use sph_shape_checks, only: size_setting, size_problem
  use sph_body_particles, only: fitted_layers
  implicit none
  private
  public :: check_case

  character(len=*), parameter :: lower_dt = 'lower it, use dt = 0 for the largest' &
    // ' stable step'


contains

  subroutine check_case(c, status, message)
    type(case_t), intent(inout) :: c
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    real(dp) :: dx_y, cells
    integer :: k, n_out
    logical :: refused

    status = 0
    message = ''
    c%warnings = ''

    ! Geometry (docs/physics.md, "Geometry").
    dx_y = c%height / c%ny
    if (abs(c%dx - dx_y) > 1.0e-9_dp * c%dx) then
      status = refused_combination
      message = 'settings nx = ' // int_text(c%nx) // ' and ny = ' // int_text(c%ny) &
        // ' are not accepted together: particles must be square, length/nx = height/ny,' &
        // ' but length/nx = ' // number_text(c%dx) // ' m and height/ny = ' &
        // number_text(dx_y) // ' m (with length = ' // number_text(c%length) &
        // ' m and height = ' // number_text(c%height) // ' m, ny must be nx height/length' &
        // ' = ' // number_text(c%nx * c%height / c%length) // ')'
      return
    end if
    if (c%h_factor > 0 .and. c%h_factor < 0.5_dp) then
      call refuse('h_factor', number_text(c%h_factor), 'a number in [0, 4] (smoothing' &
        // ' length h / dx, 0.5 to 4; 0 = the kernel''s)', refused_value)
      return
    end if
    cells = support_cells(c)
    if (c%wall_layers > 0 .and. c%layers < cells - 1.0e-9_dp .and. .not. c%periodic_y) then
      call refuse('wall_layers', int_text(c%wall_layers), 'at least ' &
        // int_text(ceiling(cells - 1.0e-9_dp)) // ' layers: wall_layers dx must reach' &
        // ' the ' // c%kernel_used // ' kernel support ' // number_text(cells) // ' dx')
      return
    end if
    if (c%height < c%cutoff) then
      call refuse('ny', int_text(c%ny), 'at least ' // int_text(ceiling(cells)) &
        // ' particles across: the channel must be as wide as the kernel support')
      return
    end if
    if (real(c%nx, dp) * (real(c%ny, dp) + 2 * real(c%layers, dp)) > max_particles) then
      call refuse('nx', int_text(c%nx), 'nx x ny (plus wall layers) at most ' &
        // number_text(max_particles) // ' particles (memory)', refused_limit)
      return
    end if
    call check_bodies()
    if (len(message) > 0) return
    if (c%n_bodies > 0) call check_paths()
    if (len(message) > 0) return

    ! Flow (docs/physics.md, "Reference speed and sound speed").
    if (c%oscillating .and. .not. (c%oscillation_frequency > 0)) then
      call refuse('oscillation_frequency', number_text(c%oscillation_frequency), &
        'a frequency > 0 [Hz]: body_force_amplitude, u_bottom_amplitude or' &
        // ' u_top_amplitude is non-zero')
      return
    end if
    if (.not. (c%v_ref > 0)) then
      if (c%periodic_y) then
        call refuse('body_force', number_text(c%body_force), 'a non-zero force:' &
          // ' nothing drives this flow (periodic_y has no walls to move)')
      else
        call refuse('body_force', number_text(c%body_force), &
          'a non-zero force or wall speed: nothing drives this flow')
      end if
      return
    end if
    if (.not. (c%v_ref < huge(1.0_dp))) then
      call refuse('nu', number_text(c%nu), 'a viscosity for which the steady' &
        // ' speed F L^2 / (8 nu) is finite')
      return
    end if
    if (.not. (c%c < huge(1.0_dp))) then
      call refuse('body_force', number_text(c%body_force), 'a force for which' &
        // ' Morris''s sound speed is finite')
      return
    end if

    ! Run length and snapshots.
    if (c%t_end / c%dt_used > max_steps) then
      call refuse('t_end', number_text(c%t_end), 'at most ' // number_text(max_steps) &
        // ' steps of dt = ' // number_text(c%dt_used) // ' s', refused_limit)
      return
    end if
    do k = 2, size(c%output_times)
      if (c%output_times(k) <= c%output_times(k - 1)) then
        call refuse('output_times', number_text(c%output_times(k)), &
          'increasing times: it follows ' // number_text(c%output_times(k - 1)), refused_value)
        return
      end if
    end do
    if (size(c%output_times) > 0) then
      n_out = size(c%output_times)
    else
      n_out = int(min(c%t_end / c%output_interval, 1.0e9_dp))
    end if
    if (n_out > max_output_times) then
      if (size(c%output_times) > 0) then
        call refuse('output_times', int_text(n_out) // ' times', 'at most ' &
          // int_text(max_output_times) // ' output times', refused_limit)
      else
        call refuse('output_interval', number_text(c%output_interval), 'at most ' &
          // int_text(max_output_times) // ' output times up to t_end', refused_limit)
      end if
      return
    end if

    ! Stability (docs/physics.md, "Time-step limits").
    refused = .false.
    if (c%dt_used > c%dt_viscous * (1 + 1.0e-12_dp)) &
      call unstable('dt', c%dt_used, 'exceeds the viscous limit 0.125 h^2/nu', &
        c%dt_viscous, lower_dt)
    if (c%dt_used > c%dt_acoustic * (1 + 1.0e-12_dp) .and. .not. refused) &
      call unstable('dt', c%dt_used, 'exceeds the acoustic limit 0.25 h/c', &
        c%dt_acoustic, lower_dt)
    if (c%dt_used > c%dt_force * (1 + 1.0e-12_dp) .and. .not. refused) &
      call unstable('dt', c%dt_used, 'exceeds the force limit 0.25 sqrt(h/|F|)', &
        c%dt_force, lower_dt)
    if (c%dt_used > c%dt_oscillation * (1 + 1.0e-12_dp) .and. .not. refused) &
      call unstable('dt', c%dt_used, 'follows the oscillation with fewer than 100 steps' &
        // ' a period: it exceeds', c%dt_oscillation, lower_dt)
    ! (Morris's c gives Mach 0.1 itself where V^2 is the largest term: the
    ! slack of the other limits keeps its rounding from refusing it.)
    if (c%mach > 0.1_dp * (1 + 1.0e-12_dp) .and. .not. refused) &
      call unstable('sound_speed', c%c, 'is below the weakly compressible bound: Mach ' &
        // number_text(c%mach) // ' > 0.1 needs c >=', 10 * c%v_ref, &
        'raise it, use sound_speed = 0 for Morris''s choice')
    if (refused) return
    if (c%oscillation_frequency > 0 .and. .not. c%oscillating) c%warnings = c%warnings &
      // 'warning: oscillation_frequency = ' // number_text(c%oscillation_frequency) &
      // ' has no effect: every amplitude is 0' // achar(10)

  contains

    !> The scene's bodies and the periodic y (docs/physics.md, "Bodies" and
    !> "Solids"): the lists of &bodies, one value a body; then each body's
    !> shape (sph_shapes) within the cell, thick enough for the kernel
    !> support, and at least dx of fluid from the walls, its own periodic
    !> images and the other bodies. The extents and the gaps come from the
    !> outline (a root found along each ray): a slack of 1e-9 keeps its
    !> rounding from refusing a body exactly at a bound.
    subroutine check_bodies()
      integer :: k, m, p, first
      real(dp) :: gap, extent(4), thickness, size_value, d, nx, ny
      type(solid_t), allocatable :: solids(:)
      type(periodic_box_t) :: box
      real(dp), allocatable :: ox(:), oy(:), r(:)
      character(len=:), allocatable :: size_name, body_text, problem_name, problem_value, &
        problem_accepted

      first = 0
      do k = 1, setting_count
        if (setting_groups(k) /= 'bodies') cycle
        if (setting_types(k) /= 'reals' .and. setting_types(k) /= 'texts') cycle
        if (first == 0) first = k
        associate (given => setting_list_size(c%settings_t, k), &
            expected => setting_list_size(c%settings_t, first))
          if (given == 0 .and. setting_optional(k)) cycle
          if (given /= expected) then
            message = 'setting ' // trim(setting_names(k)) // ' = ' &
              // setting_value(c%settings_t, k, .false.) // ' is not accepted: ' &
              // count_text(given) // ' given, ' // int_text(expected) &
              // ' expected (one per body, as ' // trim(setting_names(first))
            if (setting_optional(k) .and. setting_types(k) == 'reals') &
              message = message // ', or none: 0 for every body'
            if (setting_optional(k) .and. setting_types(k) == 'texts') &
              message = message // ', or none: the first choice for every body'
            message = message // ')'
            status = refused_combination
            return
          end if
        end associate
      end do
      if (c%periodic_y) then
        if (c%n_bodies == 0) then
          call refuse('periodic_y', '.true.', '.false. without a body (&bodies): a body' &
            // ' force alone accelerates a periodic fluid forever')
        else if (c%u_bottom /= 0 .or. c%u_bottom_amplitude /= 0) then
          call refuse('u_bottom', number_text(merge(c%u_bottom, c%u_bottom_amplitude, &
            c%u_bottom /= 0)), '0 with periodic_y = .true. (there are no walls)')
        else if (c%u_top /= 0 .or. c%u_top_amplitude /= 0) then
          call refuse('u_top', number_text(merge(c%u_top, c%u_top_amplitude, c%u_top /= 0)), &
            '0 with periodic_y = .true. (there are no walls)')
        else if (c%wall_layers /= 0) then
          call refuse('wall_layers', int_text(c%wall_layers), &
            '0 with periodic_y = .true. (there are no walls)')
        else if (c%wall_rule_kind /= wall_rule_shepard) then
          call refuse('wall_rule', "'" // c%wall_rule // "'", &
            "'shepard' with periodic_y = .true. (there are no walls)")
        end if
        if (len(message) > 0) return
      end if
      if (c%n_bodies > 0 .and. c%wall_rule_kind == wall_rule_mirror) then
        call refuse('wall_rule', "'mirror'", "'shepard' with a body: the mirror rule is" &
          // ' defined across y only, for flat walls')
        return
      end if
      solids = solids_of(c)
      box = cell_box(c)
      do k = first_body(c), size(solids)
        associate (shape => solids(k)%shape, number => solids(k)%number)
          body_text = 'body ' // int_text(number)
          call size_setting(shape, size_name, size_value)
          extent = shape_extent(shape, box)
          thickness = inscribed_radius(shape, box)
          call size_problem(shape, problem_name, problem_value, problem_accepted)
          call signed_distance(shape, box, shape%x_ref, shape%y_ref, d, nx, ny)
          if (len(problem_name) > 0) then
            call refuse(problem_name, problem_value, problem_accepted // ' (' // body_text // ')')
          else if (shape%kind == shape_polygon .and. reach_radius(shape) > 0.5_dp &
              * (min(c%length, merge(c%height, huge(1.0_dp), c%periodic_y)) - c%dx)) then
            ! Its distance is taken to the nearest image of its reference point.
            call refuse('body_vertices', '(' // number_text(reach_radius(shape)) // ' m from' &
              // ' its reference point)', 'a polygon reaching at most (period - dx) / 2 = ' &
              // number_text(0.5_dp * (min(c%length, merge(c%height, huge(1.0_dp), &
              c%periodic_y)) - c%dx)) // ' m from its reference point (' // body_text // ')')
          else if (shape%kind == shape_polygon .and. c%body_particles_kind &
              == body_particles_fitted .and. -d < (fitted_layers(c%dx, c%cutoff) - 0.5_dp) &
              * c%dx * (1 - 1.0e-9_dp)) then
            ! Its fitted layers are traced along rays from the reference point.
            call refuse('body_vertices', '(its reference point ' // number_text(-d / c%dx) &
              // ' dx deep)', 'a polygon whose reference point lies at least ' &
              // number_text(fitted_layers(c%dx, c%cutoff) - 0.5_dp) // ' dx inside it, as' &
              // ' deep as its last fitted layer (' // body_text // ')')
          else if (shape%x_ref >= c%length) then
            call refuse('body_x', number_text(shape%x_ref), 'a position in [0, length = ' &
              // number_text(c%length) // ' m) (' // body_text // ')')
          else if (c%periodic_y .and. (shape%y_ref < 0 .or. shape%y_ref >= c%height)) then
            call refuse('body_y', number_text(shape%y_ref), 'a position in [0, height = ' &
              // number_text(c%height) // ' m) with periodic_y (' // body_text // ')')
          else if (thickness < c%cutoff * (1 - 1.0e-9_dp)) then
            call refuse(size_name, number_text(size_value), 'a body at least the kernel' &
              // ' support ' // number_text(c%cutoff) // ' m = ' // number_text(support_cells(c)) &
              // ' dx thick (' // body_text // ' is ' // number_text(thickness / c%dx) &
              // ' dx from its centre to its surface: too thin for the support; raise nx' &
              // ' and ny)')
          else if (extent(2) - extent(1) > (c%length - c%dx) * (1 + 1.0e-9_dp)) then
            call refuse(size_name, number_text(size_value), 'a body at most length - dx = ' &
              // number_text(c%length - c%dx) // ' m across x (' // body_text &
              // ' overlaps its own periodic image along x or leaves no fluid between)')
          else if (c%periodic_y .and. extent(4) - extent(3) > (c%height - c%dx) &
              * (1 + 1.0e-9_dp)) then
            call refuse(size_name, number_text(size_value), 'a body at most height - dx = ' &
              // number_text(c%height - c%dx) // ' m across y (' // body_text &
              // ' overlaps its own periodic image along y or leaves no fluid between)')
          else if (.not. c%periodic_y .and. (extent(3) < c%dx * (1 - 1.0e-9_dp) &
              .or. extent(4) > c%height - c%dx * (1 - 1.0e-9_dp))) then
            call refuse('body_y', number_text(shape%y_ref), 'a body at least dx = ' &
              // number_text(c%dx) // ' m from each wall (' // body_text // ' spans y = ' &
              // number_text(extent(3)) // ' to ' // number_text(extent(4)) &
              // ' m: it overlaps a wall or leaves no fluid between)')
          end if
        end associate
        if (len(message) > 0) return
        ! The gap to the bodies before: the least signed distance from body
        ! k of the outline of body m.
        call shape_outline(solids(k)%shape, box, ox, oy, r)
        do m = first_body(c), k - 1
          gap = huge(1.0_dp)
          do p = 1, size(ox)
            call signed_distance(solids(m)%shape, box, ox(p), oy(p), d, nx, ny)
            gap = min(gap, d)
          end do
          if (gap < c%dx * (1 - 1.0e-9_dp)) then
            call refuse('body_x', number_text(solids(k)%shape%x_ref), 'bodies at least dx = ' &
              // number_text(c%dx) // ' m apart: body ' // int_text(solids(k)%number) &
              // ' overlaps body ' // int_text(solids(m)%number) &
              // ' or leaves no fluid between (gap ' // number_text(gap) // ' m)')
            return
          end if
        end do
      end do
    end subroutine check_bodies

    !> The moving bodies (docs/physics.md, "Moving solids"): an amplitude
    !> needs its body's frequency; and on its path to t_end each body keeps
    !> at least dx from each wall and from every other body, sampled at
    !> steps that move no body by more than dx / 10 (at most
    !> max_path_samples; a body turning about its reference point is
    !> taken as the disc it sweeps).
    subroutine check_paths()
      integer, parameter :: max_path_samples = 1000000
      type(solid_t), allocatable :: solids(:)
      type(periodic_box_t) :: box
      real(dp), allocatable :: low(:), high(:), reach(:), x(:), y(:)
      real(dp) :: t, dt_path, dx, dy, angle, extent(4), gap, d_x, d_y
      integer :: k, m, n, step, n_samples, crossed

      solids = solids_of(c)
      box = cell_box(c)
      n = size(solids)
      allocate (low(n), high(n), reach(n), x(n), y(n))
      do k = first_body(c), n
        associate (mo => solids(k)%motion, number => solids(k)%number)
          if ((mo%amplitude_x /= 0 .or. mo%amplitude_y /= 0 .or. mo%amplitude_angle /= 0) &
              .and. .not. (mo%omega > 0)) then
            call refuse('body_frequency', '0', 'a frequency > 0 [Hz] for body ' &
              // int_text(number) // ': an amplitude of its motion is not 0')
            return
          end if
          extent = shape_extent(solids(k)%shape, box)
          reach(k) = reach_radius(solids(k)%shape)
          low(k) = extent(3) - solids(k)%y0
          high(k) = extent(4) - solids(k)%y0
          if (mo%spin /= 0 .or. mo%amplitude_angle /= 0) then
            low(k) = -reach(k)
            high(k) = reach(k)
          end if
        end associate
      end do
      dt_path = c%t_end
      if (c%body_speed_peak > 0) dt_path = 0.1_dp * c%dx / c%body_speed_peak
      n_samples = int(min(real(max_path_samples, dp), c%t_end / dt_path + 1))
      do step = 0, n_samples
        t = c%t_end * step / n_samples
        do k = first_body(c), n
          call pose_at(solids(k)%motion, t, dx, dy, angle)
          x(k) = solids(k)%x0 + dx
          y(k) = solids(k)%y0 + dy
          crossed = 0
          call wrap_periodic(x(k), c%length, crossed)
          if (c%periodic_y) call wrap_periodic(y(k), c%height, crossed)
          if (.not. c%periodic_y .and. moves(solids(k)%motion)) then
            gap = min(y(k) + low(k), c%height - (y(k) + high(k)))   ! (y not wrapped)
            if (gap < c%dx * (1 - 1.0e-9_dp)) then
              call refuse(path_setting(solids(k)%motion, .true.), &
                path_value(solids(k)%motion, .true.), 'a motion that keeps body ' &
                // int_text(solids(k)%number) // ' at least dx = ' // number_text(c%dx) &
                // ' m from each wall to t_end = ' // number_text(c%t_end) // ' s (at t = ' &
                // number_text(t) // ' s it comes within ' // number_text(max(gap, 0.0_dp)) &
                // ' m of the ' // trim(merge('bottom', 'top   ', y(k) + low(k) < c%height &
                - (y(k) + high(k)))) // ' wall)')
              return
            end if
          end if
          do m = first_body(c), k - 1
            if (.not. (moves(solids(k)%motion) .or. moves(solids(m)%motion))) cycle
            call separation(box, wrap_everywhere(box), x(k), y(k), x(m), y(m), d_x, d_y)
            gap = hypot(d_x, d_y) - reach(k) - reach(m)
            if (gap < c%dx * (1 - 1.0e-9_dp)) then
              associate (mover => solids(merge(k, m, moves(solids(k)%motion))))
                call refuse(path_setting(mover%motion, .false.), &
                  path_value(mover%motion, .false.), 'a motion that keeps bodies ' &
                  // int_text(solids(m)%number) // ' and ' // int_text(solids(k)%number) &
                  // ' at least dx = ' // number_text(c%dx) // ' m apart to t_end = ' &
                  // number_text(c%t_end) // ' s (at t = ' // number_text(t) // ' s their' &
                  // ' gap is ' // number_text(gap) // ' m)')
              end associate
              return
            end if
          end do
        end do
      end do
    end subroutine check_paths

    !> The motion setting a refused path names: the first that is not 0,
    !> across y first for a wall (across) or along x first for a body.
    function path_setting(mo, across) result(name)
      type(motion_t), intent(in) :: mo
      logical, intent(in) :: across
      character(len=:), allocatable :: name
      real(dp) :: values(6)
      character(len=20) :: names(6)
      call path_settings(mo, across, names, values)
      name = trim(names(first_nonzero(values)))
    end function path_setting

    !> The value of the setting path_setting names.
    function path_value(mo, across) result(text)
      type(motion_t), intent(in) :: mo
      logical, intent(in) :: across
      character(len=:), allocatable :: text
      real(dp) :: values(6)
      character(len=20) :: names(6)
      call path_settings(mo, across, names, values)
      text = number_text(values(first_nonzero(values)))
    end function path_value

    !> The first of the values that is not 0 (the first if all are).
    pure integer function first_nonzero(values) result(k)
      real(dp), intent(in) :: values(:)
      do k = 1, size(values)
        if (values(k) /= 0) return
      end do
      k = 1
    end function first_nonzero

    subroutine path_settings(mo, across, names, values)
      type(motion_t), intent(in) :: mo
      logical, intent(in) :: across
      character(len=20), intent(out) :: names(6)
      real(dp), intent(out) :: values(6)
      if (across) then
        names = [character(len=20) :: 'body_v', 'body_amplitude_y', 'body_spin', &
          'body_amplitude_angle', 'body_u', 'body_amplitude_x']
        values = [mo%v, mo%amplitude_y, mo%spin, mo%amplitude_angle, mo%u, mo%amplitude_x]
      else
        names = [character(len=20) :: 'body_u', 'body_amplitude_x', 'body_v', &
          'body_amplitude_y', 'body_spin', 'body_amplitude_angle']
        values = [mo%u, mo%amplitude_x, mo%v, mo%amplitude_y, mo%spin, mo%amplitude_angle]
      end if
    end subroutine path_settings

    !> '1 value', '2 values'.
    function count_text(n) result(text)
      integer, intent(in) :: n
      character(len=:), allocatable :: text
      text = int_text(n) // trim(merge(' value ', ' values', n == 1))
    end function count_text

    !> Refuses setting `name`: settings that do not go together unless
    !> another kind is given.
    subroutine refuse(name, value, accepted, kind)
      character(len=*), intent(in) :: name, value, accepted
      integer, intent(in), optional :: kind
      status = refused_combination
      if (present(kind)) status = kind
      message = 'setting ' // name // ' = ' // trim(adjustl(value)) &
        // ' is not accepted: expected ' // accepted
    end subroutine refuse

    !> A limit is broken: refuse or, with allow_unstable, warn.
    subroutine unstable(name, value, what, bound, remedy)
      character(len=*), intent(in) :: name, what, remedy
      real(dp), intent(in) :: value, bound
      character(len=:), allocatable :: text

      text = name // ' = ' // number_text(value) // ' ' // what // ' ' // number_text(bound)
      if (c%allow_unstable) then
        c%warnings = c%warnings // 'warning: ' // text // ' (allow_unstable = .true.)' &
          // achar(10)
      else
        message = 'setting ' // text // '; ' // remedy // ', or set allow_unstable = .true.'
        status = refused_limit
        refused = .true.
      end if
    end subroutine unstable

  end subroutine check_case

end module sph_case_checks
