!> A channel-flow case: its settings, their defaults, how they are read from
!> a namelist file plus key=value overrides, how they are checked, and the
!> numbers derived from them (PHYSICS.md: sound speed, time-step limits,
!> reference speed). Both front ends (the Python extension and the
!> executable) load cases through read_case, so defaults, validation and
!> derived numbers live here and nowhere else.
module sph_case
  use sph_kinds, only: dp
  use sph_kernels, only: kernel_id, kernel_support, kernel_gradient_factors
  use sph_exact, only: steady_reference_speed
  implicit none
  private
  public :: case_t, read_case, read_sized_case, case_json, case_report, output_schedule
  public :: max_output_times, message_len, number_text, number_json, int_text
  public :: search_all_pair, search_cell, integrator_euler, integrator_kdk
  public :: wall_rule_shepard, wall_rule_mirror
  public :: continuity_mass, continuity_volume

  integer, parameter :: max_output_times = 64
  !> Limits that keep a run within memory: snapshots are held until written.
  integer, parameter :: max_snapshots = 1000
  integer(8), parameter :: max_particles = 10000000_8
  integer, parameter :: text_len = 256
  integer, parameter :: message_len = 1024

  integer, parameter :: search_all_pair = 1, search_cell = 2
  integer, parameter :: integrator_euler = 1, integrator_kdk = 2
  integer, parameter :: wall_rule_shepard = 1, wall_rule_mirror = 2
  integer, parameter :: continuity_mass = 1, continuity_volume = 2

  !> Safety factor on the smallest of the three Morris limits when dt = 0.
  !> The limits already hold Morris's own margins (0.25, 0.125); the stress
  !> test (benchmarks/stress.py) finds euler stable up to about 2.5 times the
  !> viscous limit and kdk up to about 1.5 times, so 1 keeps a margin of at
  !> least 1.5 for both integrators.
  real(dp), parameter :: auto_dt_safety = 1.0_dp

  !> All settings: name, namelist group, kind of value. Names are unique
  !> across groups, so a key=value override needs no group.
  integer, parameter :: n_settings = 34
  character(len=*), parameter :: setting_names(n_settings) = [character(len=21) :: &
    'length', 'height', 'nx', 'ny', 'wall_layers', 'jitter', 'seed', &
    'rho0', 'nu', 'sound_speed', 'body_force', &
    'u_bottom', 'u_top', 'wall_rule', 'mirror_beta_max', &
    'dt', 't_end', 'h_factor', 'kernel', 'neighbour_search', 'integrator', &
    'eta_factor', 'viscosity_correction', 'continuity_form', 'skin_factor', &
    'steady_tol', 'allow_unstable', 'max_density_deviation', &
    'check_interval', 'max_speed_factor', &
    'output_interval', 'output_times', 'output_dir', 'write_profiles']
  character(len=*), parameter :: setting_groups(n_settings) = [character(len=8) :: &
    'domain', 'domain', 'domain', 'domain', 'domain', 'domain', 'domain', &
    'fluid', 'fluid', 'fluid', 'fluid', &
    'walls', 'walls', 'walls', 'walls', &
    'numerics', 'numerics', 'numerics', 'numerics', 'numerics', 'numerics', &
    'numerics', 'numerics', 'numerics', 'numerics', &
    'numerics', 'numerics', 'numerics', &
    'numerics', 'numerics', &
    'output', 'output', 'output', 'output']
  character(len=*), parameter :: setting_kinds(n_settings) = [character(len=7) :: &
    'real', 'real', 'integer', 'integer', 'integer', 'real', 'integer', &
    'real', 'real', 'real', 'real', &
    'real', 'real', 'text', 'real', &
    'real', 'real', 'real', 'text', 'text', 'text', &
    'real', 'logical', 'text', 'real', &
    'real', 'logical', 'real', &
    'integer', 'real', &
    'real', 'reals', 'text', 'logical']
  character(len=*), parameter :: group_names(5) = [character(len=8) :: &
    'domain', 'fluid', 'walls', 'numerics', 'output']

  !> Settings (namelist names) and the numbers derived from them.
  type :: case_t
    character(len=text_len) :: source = ''   !< case file path, '' for defaults
    ! &domain
    real(dp) :: length = 5.0e-4_dp      !< periodic length along x [m]
    real(dp) :: height = 1.0e-3_dp      !< distance between the walls [m]
    integer :: nx = 40                  !< fluid particles along x
    integer :: ny = 80                  !< fluid particles across the channel
    integer :: wall_layers = 0          !< virtual layers per wall, 0 = as the kernel needs
    real(dp) :: jitter = 0.0_dp         !< random initial displacement, fraction of dx
    integer :: seed = 1                 !< seed of the jitter
    ! &fluid
    real(dp) :: rho0 = 1000.0_dp        !< reference density [kg/m^3]
    real(dp) :: nu = 1.0e-6_dp          !< kinematic viscosity [m^2/s]
    real(dp) :: sound_speed = 0.0_dp    !< c [m/s], 0 = Morris's choice
    real(dp) :: body_force = 0.0_dp     !< F along x [m/s^2]
    ! &walls
    real(dp) :: u_bottom = 0.0_dp       !< bottom wall speed along x [m/s]
    real(dp) :: u_top = 0.0_dp          !< top wall speed along x [m/s]
    character(len=16) :: wall_rule = 'shepard'
    real(dp) :: mirror_beta_max = 1.5_dp !< cap of Morris's mirror factor
    ! &numerics
    real(dp) :: dt = 0.0_dp             !< time step [s], 0 = largest stable
    real(dp) :: t_end = 1.0_dp          !< end time [s]
    real(dp) :: h_factor = 1.1_dp       !< h / dx
    character(len=16) :: kernel = 'quintic'
    character(len=16) :: neighbour_search = 'cell'
    character(len=16) :: integrator = 'euler'
    real(dp) :: eta_factor = 0.01_dp    !< eta / h in Morris's viscous term
    logical :: viscosity_correction = .false.
    character(len=16) :: continuity_form = 'mass'
    real(dp) :: skin_factor = 0.1_dp    !< Verlet skin / h
    real(dp) :: steady_tol = 0.0_dp     !< stop when max |du| per output < tol V_ref
    logical :: allow_unstable = .false.
    real(dp) :: max_density_deviation = 0.03_dp
    integer :: check_interval = 10      !< steps between blow-up checks
    real(dp) :: max_speed_factor = 50.0_dp
    ! &output
    real(dp) :: output_interval = 0.1_dp
    real(dp) :: output_times(max_output_times) = -1.0_dp
    character(len=text_len) :: output_dir = ''
    logical :: write_profiles = .true.

    ! Derived by derive_case.
    integer :: kernel_kind = 0, search_kind = 0, integrator_kind = 0
    integer :: wall_rule_kind = 0, continuity_kind = 0
    integer :: layers = 0                !< wall layers used
    integer :: n_fluid = 0, n_wall = 0, n_total = 0
    integer :: n_steps = 0               !< steps to t_end
    real(dp) :: dx = 0, h = 0, cutoff = 0, skin = 0
    real(dp) :: v_ref = 0, reynolds = 0, c = 0, mach = 0
    real(dp) :: dt_acoustic = 0, dt_force = 0, dt_viscous = 0, dt_used = 0
    real(dp) :: viscous_lattice_sum = 1  !< Morris operator on y^2 / exact
    real(dp) :: viscous_scale = 1        !< factor on the viscous term
    character(len=text_len) :: out_dir = '' !< output_dir, or output/<case name>
    character(len=message_len) :: warnings = ''
  end type case_t

contains

  !> Reads a case: defaults, then the namelist file `path` ('' for none),
  !> then `overrides` (key=value entries separated by newlines or ';'),
  !> then validates and derives. status = 0 on success, 2 on bad input with
  !> a one-line `message` naming the setting, the value and what is accepted.
  subroutine read_case(path, overrides, case, status, message)
    character(len=*), intent(in) :: path
    character(len=*), intent(in) :: overrides
    type(case_t), intent(out) :: case
    integer, intent(out) :: status
    character(len=message_len), intent(out) :: message

    ! Namelist variables: locals with the settings' names.
    real(dp) :: length, height, jitter
    integer :: nx, ny, wall_layers, seed
    real(dp) :: rho0, nu, sound_speed, body_force
    real(dp) :: u_bottom, u_top
    character(len=16) :: wall_rule
    real(dp) :: mirror_beta_max
    real(dp) :: dt, t_end, h_factor, eta_factor, skin_factor, steady_tol
    real(dp) :: max_density_deviation, max_speed_factor
    character(len=16) :: kernel, neighbour_search, integrator, continuity_form
    logical :: viscosity_correction, allow_unstable, write_profiles
    integer :: check_interval
    real(dp) :: output_interval, output_times(max_output_times)
    character(len=text_len) :: output_dir

    namelist /domain/ length, height, nx, ny, wall_layers, jitter, seed
    namelist /fluid/ rho0, nu, sound_speed, body_force
    namelist /walls/ u_bottom, u_top, wall_rule, mirror_beta_max
    namelist /numerics/ dt, t_end, h_factor, kernel, neighbour_search, &
      integrator, eta_factor, viscosity_correction, continuity_form, &
      skin_factor, steady_tol, allow_unstable, max_density_deviation, &
      check_interval, max_speed_factor
    namelist /output/ output_interval, output_times, output_dir, write_profiles

    status = 0
    message = ''
    case%source = path
    call copy_from_case()
    if (len_trim(path) > 0) call read_file()
    if (status == 0) call apply_overrides()
    if (status /= 0) return
    call copy_to_case()
    call derive_case(case, status, message)

  contains

    subroutine copy_from_case()
      length = case%length; height = case%height; nx = case%nx; ny = case%ny
      wall_layers = case%wall_layers; jitter = case%jitter; seed = case%seed
      rho0 = case%rho0; nu = case%nu; sound_speed = case%sound_speed
      body_force = case%body_force
      u_bottom = case%u_bottom; u_top = case%u_top; wall_rule = case%wall_rule
      mirror_beta_max = case%mirror_beta_max
      dt = case%dt; t_end = case%t_end; h_factor = case%h_factor
      kernel = case%kernel; neighbour_search = case%neighbour_search
      integrator = case%integrator; eta_factor = case%eta_factor
      viscosity_correction = case%viscosity_correction
      continuity_form = case%continuity_form; skin_factor = case%skin_factor
      steady_tol = case%steady_tol; allow_unstable = case%allow_unstable
      max_density_deviation = case%max_density_deviation
      check_interval = case%check_interval
      max_speed_factor = case%max_speed_factor
      output_interval = case%output_interval; output_times = case%output_times
      output_dir = case%output_dir; write_profiles = case%write_profiles
    end subroutine copy_from_case

    subroutine copy_to_case()
      case%length = length; case%height = height; case%nx = nx; case%ny = ny
      case%wall_layers = wall_layers; case%jitter = jitter; case%seed = seed
      case%rho0 = rho0; case%nu = nu; case%sound_speed = sound_speed
      case%body_force = body_force
      case%u_bottom = u_bottom; case%u_top = u_top; case%wall_rule = wall_rule
      case%mirror_beta_max = mirror_beta_max
      case%dt = dt; case%t_end = t_end; case%h_factor = h_factor
      case%kernel = kernel; case%neighbour_search = neighbour_search
      case%integrator = integrator; case%eta_factor = eta_factor
      case%viscosity_correction = viscosity_correction
      case%continuity_form = continuity_form; case%skin_factor = skin_factor
      case%steady_tol = steady_tol; case%allow_unstable = allow_unstable
      case%max_density_deviation = max_density_deviation
      case%check_interval = check_interval
      case%max_speed_factor = max_speed_factor
      case%output_interval = output_interval; case%output_times = output_times
      case%output_dir = output_dir; case%write_profiles = write_profiles
    end subroutine copy_to_case

    !> Reads one `name = value` text into its group; ios /= 0 if it fails.
    subroutine read_assignment(group, text, ios, iomsg)
      character(len=*), intent(in) :: group, text
      integer, intent(out) :: ios
      character(len=*), intent(inout) :: iomsg
      character(len=len(text) + 32) :: buffer

      buffer = '&' // trim(group) // ' ' // trim(text) // ' /'
      select case (trim(group))
      case ('domain')
        read (buffer, nml=domain, iostat=ios, iomsg=iomsg)
      case ('fluid')
        read (buffer, nml=fluid, iostat=ios, iomsg=iomsg)
      case ('walls')
        read (buffer, nml=walls, iostat=ios, iomsg=iomsg)
      case ('numerics')
        read (buffer, nml=numerics, iostat=ios, iomsg=iomsg)
      case default
        read (buffer, nml=output, iostat=ios, iomsg=iomsg)
      end select
    end subroutine read_assignment

    subroutine read_file()
      integer :: unit, ios, g
      character(len=512) :: iomsg
      logical :: present(size(group_names))

      open (newunit=unit, file=trim(path), status='old', action='read', &
        iostat=ios, iomsg=iomsg)
      if (ios /= 0) then
        status = 2
        message = 'case file ' // trim(path) // ': cannot be opened (' &
          // trim(iomsg) // ')'
        return
      end if
      call check_file_names(unit, path, present, status, message)
      do g = 1, size(group_names)
        if (status /= 0) exit
        ! An absent group keeps its defaults. (gfortran may report a bad
        ! value as end of file, so presence comes from the scan.)
        if (.not. present(g)) cycle
        rewind (unit)
        select case (g)
        case (1)
          read (unit, nml=domain, iostat=ios, iomsg=iomsg)
        case (2)
          read (unit, nml=fluid, iostat=ios, iomsg=iomsg)
        case (3)
          read (unit, nml=walls, iostat=ios, iomsg=iomsg)
        case (4)
          read (unit, nml=numerics, iostat=ios, iomsg=iomsg)
        case (5)
          read (unit, nml=output, iostat=ios, iomsg=iomsg)
        end select
        if (ios /= 0) call locate_bad_value(unit, group_names(g), iomsg)
      end do
      close (unit)
    end subroutine read_file

    !> The group failed to read although every name in it is known: find the
    !> assignment whose value is bad by reading each one on its own.
    subroutine locate_bad_value(unit, group, iomsg)
      integer, intent(in) :: unit
      character(len=*), intent(in) :: group
      character(len=*), intent(in) :: iomsg
      character(len=1024) :: line, assignment
      character(len=32) :: current, name, in_group
      character(len=256) :: single_msg
      integer :: ios, line_no, start, k, n_found
      integer :: starts(64), ends(64)

      status = 2
      message = 'case file ' // trim(path) // ': group &' // trim(group) &
        // ' cannot be read (' // trim(iomsg) // ')'
      rewind (unit)
      current = ''
      line_no = 0
      do
        read (unit, '(a)', iostat=ios) line
        if (ios /= 0) exit
        line_no = line_no + 1
        call strip_comment(line)
        in_group = line_group(line, current)
        call track_group(line, current)
        if (trim(in_group) /= trim(group)) cycle
        call find_assignments(line, starts, ends, n_found)
        do k = 1, n_found
          assignment = line(starts(k):ends(k))
          start = index(assignment, '=')
          name = lower(adjustl(assignment(:start - 1)))
          single_msg = ''
          call read_assignment(group, assignment, ios, single_msg)
          if (ios /= 0) then
            message = 'case file ' // trim(path) // ' line ' &
              // trim(int_text(line_no)) // ': ' // trim(name) // ' = ' &
              // trim(adjustl(assignment(start + 1:))) // ' is not ' &
              // trim(kind_text(name)) 
            return
          end if
        end do
      end do
    end subroutine locate_bad_value

    subroutine apply_overrides()
      integer :: first, last, eq, ios, k
      character(len=len(overrides)) :: entry
      character(len=32) :: name
      character(len=512) :: value, iomsg

      first = 1
      do while (first <= len(overrides))
        last = first
        do while (last <= len(overrides))
          if (overrides(last:last) == achar(10) .or. &
              overrides(last:last) == ';') exit
          last = last + 1
        end do
        entry = adjustl(overrides(first:last - 1))
        first = last + 1
        if (len_trim(entry) == 0) cycle
        eq = index(entry, '=')
        if (eq < 2) then
          status = 2
          message = 'override "' // trim(entry) // '" is not of the form key=value'
          return
        end if
        name = lower(adjustl(entry(:eq - 1)))
        value = adjustl(entry(eq + 1:))
        k = setting_index(name)
        if (k == 0) then
          status = 2
          message = 'unknown setting "' // trim(name) // '" (accepted: ' &
            // trim(accepted_names()) // ')'
          return
        end if
        if (setting_kinds(k) == 'text') then
          if (value(1:1) /= "'" .and. value(1:1) /= '"') &
            value = "'" // trim(value) // "'"
        end if
        if (setting_kinds(k) == 'reals') then
          ! output_times= (empty) clears the list: output_interval applies.
          output_times = -1.0_dp
          if (len_trim(value) == 0) cycle
        end if
        iomsg = ''
        call read_assignment(setting_groups(k), trim(name) // ' = ' // &
          trim(value), ios, iomsg)
        if (ios /= 0 .or. len_trim(value) == 0) then
          status = 2
          message = 'setting ' // trim(name) // ' = ' // trim(value) &
            // ' is not ' // trim(kind_text(name))
          return
        end if
      end do
    end subroutine apply_overrides

  end subroutine read_case

  !> Reads the case and checks that the caller's arrays hold its particles.
  subroutine read_sized_case(path, overrides, n, case, status, message)
    character(len=*), intent(in) :: path, overrides
    integer, intent(in) :: n
    type(case_t), intent(out) :: case
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=message_len) :: msg

    call read_case(path, overrides, case, status, msg)
    message = msg
    if (status /= 0) return
    if (n /= case%n_total) then
      status = 2
      write (message, '(a, i0, a, i0)') 'state arrays hold ', n, &
        ' particles, the case has ', case%n_total
    end if
  end subroutine read_sized_case

  !> Checks every `&group` and `name =` of the file against the table of
  !> settings, so that a misspelt name is reported with its line.
  subroutine check_file_names(unit, path, present, status, message)
    integer, intent(in) :: unit
    character(len=*), intent(in) :: path
    logical, intent(out) :: present(:)   !< per group_names: found in the file
    integer, intent(inout) :: status
    character(len=message_len), intent(inout) :: message
    character(len=1024) :: line
    character(len=32) :: current, name, in_group
    integer :: ios, line_no, k, n_found, eq, amp
    integer :: starts(64), ends(64)

    current = ''
    line_no = 0
    present = .false.
    rewind (unit)
    do
      read (unit, '(a)', iostat=ios) line
      if (ios /= 0) exit
      line_no = line_no + 1
      call strip_comment(line)
      amp = index(line, '&')
      if (amp > 0) then
        name = lower(group_token(line(amp + 1:)))
        where (group_names == name) present = .true.
        if (.not. any(group_names == name)) then
          status = 2
          message = 'case file ' // trim(path) // ' line ' &
            // trim(int_text(line_no)) // ': unknown group &' // trim(name) &
            // ' (accepted: &domain, &fluid, &walls, &numerics, &output)'
          return
        end if
      end if
      in_group = line_group(line, current)
      call track_group(line, current)
      call find_assignments(line, starts, ends, n_found)
      do k = 1, n_found
        eq = index(line(starts(k):ends(k)), '=')
        name = lower(adjustl(line(starts(k):starts(k) + eq - 2)))
        if (index(name, '(') > 0) name = name(:index(name, '(') - 1)
        if (len_trim(in_group) == 0) then
          status = 2
          message = 'case file ' // trim(path) // ' line ' &
            // trim(int_text(line_no)) // ': ' // trim(name) &
            // ' is outside any &group ... / block'
          return
        end if
        if (setting_index(name) == 0) then
          status = 2
          message = 'case file ' // trim(path) // ' line ' &
            // trim(int_text(line_no)) // ': unknown setting "' // trim(name) &
            // '" in &' // trim(in_group) // ' (accepted: ' &
            // trim(group_members(in_group)) // ')'
          return
        end if
        if (setting_groups(setting_index(name)) /= in_group) then
          status = 2
          message = 'case file ' // trim(path) // ' line ' &
            // trim(int_text(line_no)) // ': setting ' // trim(name) &
            // ' belongs in &' // trim(setting_groups(setting_index(name))) &
            // ', not in &' // trim(in_group)
          return
        end if
        if (len_trim(line(starts(k) + eq:ends(k))) == 0) then
          status = 2
          message = 'case file ' // trim(path) // ' line ' &
            // trim(int_text(line_no)) // ': setting ' // trim(name) &
            // ' has no value (expected ' // trim(kind_text(name)) // ')'
          return
        end if
      end do
    end do
    if (len_trim(current) > 0) then
      status = 2
      message = 'case file ' // trim(path) // ': group &' // trim(current) &
        // ' is not closed with /'
    end if
  end subroutine check_file_names

  !> The group the assignments of a line belong to: the one it opens, or
  !> the one open at its start.
  function line_group(line, current) result(group)
    character(len=*), intent(in) :: line, current
    character(len=32) :: group
    integer :: amp
    group = current
    amp = index(line, '&')
    if (amp > 0) group = lower(group_token(line(amp + 1:)))
  end function line_group

  !> Follows `&group` openings and `/` closings along a comment-free line.
  subroutine track_group(line, current)
    character(len=*), intent(in) :: line
    character(len=*), intent(inout) :: current
    integer :: k
    logical :: quoted
    character(len=1) :: quote

    quoted = .false.
    quote = ' '
    do k = 1, len_trim(line)
      if (quoted) then
        if (line(k:k) == quote) quoted = .false.
      else if (line(k:k) == "'" .or. line(k:k) == '"') then
        quoted = .true.
        quote = line(k:k)
      else if (line(k:k) == '&') then
        current = lower(group_token(line(k + 1:)))
      else if (line(k:k) == '/') then
        current = ''
      end if
    end do
  end subroutine track_group

  !> Finds the `name = value` assignments of a comment-free line: starts(k)
  !> is where the k-th name begins, ends(k) where its value ends.
  subroutine find_assignments(line, starts, ends, n_found)
    character(len=*), intent(in) :: line
    integer, intent(out) :: starts(:), ends(:)
    integer, intent(out) :: n_found
    integer :: k, j, last
    logical :: quoted
    character(len=1) :: quote

    n_found = 0
    quoted = .false.
    quote = ' '
    last = len_trim(line)
    do k = 1, last
      if (quoted) then
        if (line(k:k) == quote) quoted = .false.
        cycle
      end if
      select case (line(k:k))
      case ("'", '"')
        quoted = .true.
        quote = line(k:k)
      case ('/')
        if (n_found > 0) ends(n_found) = min(ends(n_found), k - 1)
        last = k - 1
      case ('=')
        j = k - 1
        do while (j > 0)
          if (line(j:j) /= ' ') exit
          j = j - 1
        end do
        if (j > 0) then
          if (line(j:j) == ')') then
            do while (j > 1)
              if (line(j:j) == '(') exit
              j = j - 1
            end do
            j = j - 1
          end if
        end if
        do while (j > 0)
          if (.not. is_name_char(line(j:j))) exit
          j = j - 1
        end do
        if (n_found > 0) ends(n_found) = j
        if (n_found < size(starts)) n_found = n_found + 1
        starts(n_found) = j + 1
        ends(n_found) = len_trim(line)
      end select
    end do
    do k = 1, n_found
      ends(k) = min(ends(k), max(last, starts(k)))
      do while (ends(k) > starts(k))
        if (line(ends(k):ends(k)) /= ',' .and. line(ends(k):ends(k)) /= ' ') exit
        ends(k) = ends(k) - 1
      end do
    end do
  end subroutine find_assignments

  !> Removes a `!` comment (outside quotes) from a line.
  pure subroutine strip_comment(line)
    character(len=*), intent(inout) :: line
    integer :: k
    logical :: quoted
    character(len=1) :: quote

    quoted = .false.
    quote = ' '
    do k = 1, len_trim(line)
      if (quoted) then
        if (line(k:k) == quote) quoted = .false.
      else if (line(k:k) == "'" .or. line(k:k) == '"') then
        quoted = .true.
        quote = line(k:k)
      else if (line(k:k) == '!') then
        line(k:) = ''
        return
      end if
    end do
  end subroutine strip_comment

  pure function group_token(text) result(token)
    character(len=*), intent(in) :: text
    character(len=32) :: token
    integer :: k

    token = ''
    do k = 1, min(len(text), len(token))
      if (.not. is_name_char(text(k:k))) exit
      token(k:k) = text(k:k)
    end do
  end function group_token

  pure logical function is_name_char(ch)
    character(len=1), intent(in) :: ch
    is_name_char = (ch >= 'a' .and. ch <= 'z') .or. (ch >= 'A' .and. ch <= 'Z') &
      .or. (ch >= '0' .and. ch <= '9') .or. ch == '_'
  end function is_name_char

  pure integer function setting_index(name)
    character(len=*), intent(in) :: name
    integer :: k
    setting_index = 0
    do k = 1, n_settings
      if (trim(setting_names(k)) == trim(name)) then
        setting_index = k
        return
      end if
    end do
  end function setting_index

  function kind_text(name) result(text)
    character(len=*), intent(in) :: name
    character(len=48) :: text
    integer :: k

    k = setting_index(name)
    text = 'a valid value'
    if (k == 0) return
    select case (trim(setting_kinds(k)))
    case ('real')
      text = 'a real number'
    case ('integer')
      text = 'a whole number'
    case ('logical')
      text = '.true. or .false.'
    case ('reals')
      text = 'a list of real numbers'
    case default
      text = 'a quoted string'
    end select
  end function kind_text

  function accepted_names() result(text)
    character(len=message_len) :: text
    integer :: k
    text = trim(setting_names(1))
    do k = 2, n_settings
      text = trim(text) // ', ' // trim(setting_names(k))
    end do
  end function accepted_names

  function group_members(group) result(text)
    character(len=*), intent(in) :: group
    character(len=message_len) :: text
    integer :: k
    text = ''
    do k = 1, n_settings
      if (setting_groups(k) /= group) cycle
      if (len_trim(text) > 0) text = trim(text) // ', '
      text = trim(text) // trim(setting_names(k))
    end do
  end function group_members

  pure function lower(text) result(out)
    character(len=*), intent(in) :: text
    character(len=len(text)) :: out
    integer :: k
    out = text
    do k = 1, len(text)
      if (out(k:k) >= 'A' .and. out(k:k) <= 'Z') &
        out(k:k) = achar(iachar(out(k:k)) + 32)
    end do
  end function lower

  !> Validates the settings and fills the derived numbers (PHYSICS.md).
  subroutine derive_case(case, status, message)
    type(case_t), intent(inout) :: case
    integer, intent(out) :: status
    character(len=message_len), intent(out) :: message
    real(dp) :: dx_y, support_cells, limit
    logical :: refused

    status = 2
    message = ''
    associate (c => case)
      ! Geometry.
      if (.not. (c%length > 0)) then
        call refuse('length', number_text(c%length), 'a length > 0 [m]'); return
      end if
      if (.not. (c%height > 0)) then
        call refuse('height', number_text(c%height), 'a height > 0 [m]'); return
      end if
      if (c%nx < 1) then
        call refuse('nx', int_text(c%nx), 'a whole number >= 1'); return
      end if
      if (c%ny < 2) then
        call refuse('ny', int_text(c%ny), 'a whole number >= 2'); return
      end if
      c%dx = c%length / c%nx
      dx_y = c%height / c%ny
      if (abs(c%dx - dx_y) > 1.0e-9_dp * c%dx) then
        call refuse('ny', int_text(c%ny), 'particles must be square: length/nx = ' &
          // trim(number_text(c%dx)) // ' m but height/ny = ' &
          // trim(number_text(dx_y)) // ' m'); return
      end if
      if (.not. (c%jitter >= 0 .and. c%jitter < 0.5_dp)) then
        call refuse('jitter', number_text(c%jitter), 'a fraction of dx in [0, 0.5)'); return
      end if

      ! Fluid.
      if (.not. (c%rho0 > 0)) then
        call refuse('rho0', number_text(c%rho0), 'a density > 0 [kg/m^3]'); return
      end if
      if (.not. (c%nu > 0)) then
        call refuse('nu', number_text(c%nu), 'a viscosity > 0 [m^2/s]'); return
      end if
      if (.not. (c%sound_speed >= 0)) then
        call refuse('sound_speed', number_text(c%sound_speed), &
          'a speed >= 0 [m/s] (0 = Morris''s choice)'); return
      end if
      if (.not. (abs(c%body_force) < huge(1.0_dp))) then
        call refuse('body_force', number_text(c%body_force), 'a finite number [m/s^2]'); return
      end if
      if (.not. (abs(c%u_bottom) < huge(1.0_dp))) then
        call refuse('u_bottom', number_text(c%u_bottom), 'a finite speed [m/s]'); return
      end if
      if (.not. (abs(c%u_top) < huge(1.0_dp))) then
        call refuse('u_top', number_text(c%u_top), 'a finite speed [m/s]'); return
      end if

      ! Choices.
      c%kernel_kind = kernel_id(c%kernel)
      if (c%kernel_kind == 0) then
        call refuse('kernel', c%kernel, "one of 'quintic', 'cubic', 'wendland'"); return
      end if
      select case (trim(c%neighbour_search))
      case ('all-pair'); c%search_kind = search_all_pair
      case ('cell'); c%search_kind = search_cell
      case default
        call refuse('neighbour_search', c%neighbour_search, "one of 'cell', 'all-pair'"); return
      end select
      select case (trim(c%integrator))
      case ('euler'); c%integrator_kind = integrator_euler
      case ('kdk'); c%integrator_kind = integrator_kdk
      case default
        call refuse('integrator', c%integrator, "one of 'euler', 'kdk'"); return
      end select
      select case (trim(c%wall_rule))
      case ('shepard'); c%wall_rule_kind = wall_rule_shepard
      case ('mirror'); c%wall_rule_kind = wall_rule_mirror
      case default
        call refuse('wall_rule', c%wall_rule, "one of 'shepard', 'mirror'"); return
      end select
      select case (trim(c%continuity_form))
      case ('mass'); c%continuity_kind = continuity_mass
      case ('volume'); c%continuity_kind = continuity_volume
      case default
        call refuse('continuity_form', c%continuity_form, "one of 'mass', 'volume'"); return
      end select

      if (.not. (c%mirror_beta_max >= 1 .and. c%mirror_beta_max < huge(1.0_dp))) then
        call refuse('mirror_beta_max', number_text(c%mirror_beta_max), &
          'a cap >= 1 (Morris: 1.5)'); return
      end if

      ! Kernel and neighbours.
      if (.not. (c%h_factor >= 0.5_dp .and. c%h_factor <= 4.0_dp)) then
        call refuse('h_factor', number_text(c%h_factor), 'h / dx in [0.5, 4]'); return
      end if
      if (.not. (c%eta_factor >= 0 .and. c%eta_factor <= 1)) then
        call refuse('eta_factor', number_text(c%eta_factor), 'eta / h in [0, 1]'); return
      end if
      if (.not. (c%skin_factor >= 0 .and. c%skin_factor <= 1)) then
        call refuse('skin_factor', number_text(c%skin_factor), 'skin / h in [0, 1]'); return
      end if
      c%h = c%h_factor * c%dx
      c%cutoff = kernel_support(c%kernel_kind) * c%h
      c%skin = c%skin_factor * c%h
      support_cells = c%cutoff / c%dx
      if (c%wall_layers < 0) then
        call refuse('wall_layers', int_text(c%wall_layers), &
          'a whole number >= 0 (0 = as many as the kernel support needs)'); return
      end if
      ! The wall must be as thick as the kernel support, so that a fluid
      ! particle at the wall still has a full support (wall_layers dx >= 3h
      ! for the quintic: the paper's four layers at h = 1.1 dx).
      if (c%wall_layers == 0) then
        c%layers = ceiling(support_cells - 1.0e-9_dp)
      else
        c%layers = c%wall_layers
        if (c%layers < support_cells - 1.0e-9_dp) then
          call refuse('wall_layers', int_text(c%wall_layers), 'at least ' &
            // trim(int_text(ceiling(support_cells - 1.0e-9_dp))) &
            // ' layers: wall_layers dx must reach the ' // trim(c%kernel) &
            // ' kernel support ' // trim(number_text(support_cells)) // ' dx'); return
        end if
      end if
      if (c%length <= 2.0_dp * (c%cutoff + c%skin)) then
        call refuse('nx', int_text(c%nx), 'at least ' &
          // trim(int_text(floor(2.0_dp * (c%cutoff + c%skin) / c%dx) + 1)) &
          // ' particles along x: the periodic length must exceed twice the' &
          // ' kernel support plus skin'); return
      end if
      if (c%height < c%cutoff) then
        call refuse('ny', int_text(c%ny), 'at least ' &
          // trim(int_text(ceiling(support_cells))) &
          // ' particles across: the channel must be as wide as the kernel support'); return
      end if
      if (int(c%nx, 8) * c%ny * (1 + 2 * c%layers / real(c%ny, dp)) > max_particles) then
        call refuse('nx', int_text(c%nx), 'nx x ny (plus wall layers) at most ' &
          // trim(number_text(real(max_particles, dp))) // ' particles (memory)'); return
      end if
      c%n_fluid = c%nx * c%ny
      c%n_wall = 2 * c%layers * c%nx
      c%n_total = c%n_fluid + c%n_wall

      ! Flow and sound speed (PHYSICS.md: Morris's choice of c).
      c%v_ref = steady_reference_speed(c%height, c%nu, c%body_force, &
        c%u_bottom, c%u_top)
      if (.not. (c%v_ref > 0)) then
        call refuse('body_force', number_text(c%body_force), &
          'a non-zero force or wall speed: nothing drives this flow'); return
      end if
      if (.not. (c%v_ref < huge(1.0_dp))) then
        call refuse('nu', number_text(c%nu), 'a viscosity for which the steady' &
          // ' speed F L^2 / (8 nu) is finite'); return
      end if
      c%reynolds = c%v_ref * c%height / c%nu
      if (c%sound_speed > 0) then
        c%c = c%sound_speed
      else
        c%c = sqrt(max(c%v_ref**2, c%nu * c%v_ref / c%height, &
          abs(c%body_force) * c%height) / 0.01_dp)
      end if
      if (.not. (c%c < huge(1.0_dp))) then
        call refuse('body_force', number_text(c%body_force), 'a force for which' &
          // ' Morris''s sound speed is finite'); return
      end if
      c%mach = c%v_ref / c%c

      ! Time step limits (Morris 1997, PHYSICS.md).
      c%dt_acoustic = 0.25_dp * c%h / c%c
      if (c%body_force /= 0) then
        c%dt_force = 0.25_dp * sqrt(c%h / abs(c%body_force))
      else
        c%dt_force = huge(1.0_dp)
      end if
      c%dt_viscous = 0.125_dp * c%h**2 / c%nu
      limit = min(c%dt_acoustic, c%dt_force, c%dt_viscous)
      if (.not. (c%dt >= 0 .and. c%dt < huge(1.0_dp))) then
        call refuse('dt', number_text(c%dt), &
          'a step >= 0 [s] (0 = the largest stable step)'); return
      end if
      if (c%dt == 0) then
        c%dt_used = auto_dt_safety * limit
      else
        c%dt_used = c%dt
      end if
      if (.not. (c%t_end > 0 .and. c%t_end < huge(1.0_dp))) then
        call refuse('t_end', number_text(c%t_end), 'an end time > 0 [s]'); return
      end if
      if (c%t_end / c%dt_used > 2.0e9_dp) then
        call refuse('t_end', number_text(c%t_end), 'at most 2e9 steps of dt = ' &
          // trim(number_text(c%dt_used)) // ' s'); return
      end if
      c%n_steps = steps_to(c%t_end, c%dt_used)

      ! Accuracy correction of the viscous operator (PHYSICS.md).
      c%viscous_lattice_sum = viscous_lattice_sum(c%kernel_kind, &
        c%h_factor, c%eta_factor)
      c%viscous_scale = 1.0_dp
      if (c%viscosity_correction) c%viscous_scale = 1.0_dp / c%viscous_lattice_sum

      ! Run control.
      c%out_dir = c%output_dir
      if (len_trim(c%out_dir) == 0) c%out_dir = 'output/' // case_name(c%source)
      if (.not. (c%steady_tol >= 0)) then
        call refuse('steady_tol', number_text(c%steady_tol), &
          'a tolerance >= 0 (0 = run to t_end)'); return
      end if
      if (.not. (c%max_density_deviation > 0)) then
        call refuse('max_density_deviation', number_text(c%max_density_deviation), &
          'a fraction > 0 of rho0'); return
      end if
      if (.not. (c%max_speed_factor > 1)) then
        call refuse('max_speed_factor', number_text(c%max_speed_factor), &
          'a multiple > 1 of V_ref'); return
      end if
      if (c%check_interval < 1) then
        call refuse('check_interval', int_text(c%check_interval), &
          'a whole number of steps >= 1'); return
      end if
      if (.not. (c%output_interval > 0)) then
        call refuse('output_interval', number_text(c%output_interval), &
          'an interval > 0 [s]'); return
      end if
      if (count(c%output_times > 0) == 0 .and. &
          c%t_end / c%output_interval > max_snapshots) then
        call refuse('output_interval', number_text(c%output_interval), &
          'at most ' // trim(int_text(max_snapshots)) // ' output times up to t_end'); return
      end if
      if (.not. valid_output_times(c%output_times)) then
        call refuse('output_times', number_text(c%output_times(1)), &
          'increasing times > 0 [s]'); return
      end if

      ! Stability: refused unless the case asks to run regardless.
      c%warnings = ''
      refused = .false.
      if (c%dt_used > c%dt_viscous * (1 + 1.0e-12_dp)) &
        call unstable('dt', c%dt_used, 'the viscous limit 0.125 h^2/nu', c%dt_viscous)
      if (c%dt_used > c%dt_acoustic * (1 + 1.0e-12_dp) .and. .not. refused) &
        call unstable('dt', c%dt_used, 'the acoustic limit 0.25 h/c', c%dt_acoustic)
      if (c%dt_used > c%dt_force * (1 + 1.0e-12_dp) .and. .not. refused) &
        call unstable('dt', c%dt_used, 'the force limit 0.25 sqrt(h/|F|)', c%dt_force)
      if (c%mach > 0.1_dp .and. .not. refused) &
        call unstable('sound_speed', c%c, 'the weakly compressible bound: Mach ' &
          // trim(number_text(c%mach)) // ' > 0.1; it needs c >=', 10 * c%v_ref)
      if (refused) return
    end associate
    status = 0

  contains

    subroutine refuse(name, value, accepted)
      character(len=*), intent(in) :: name, value, accepted
      status = 2
      message = 'setting ' // trim(name) // ' = ' // trim(adjustl(value)) &
        // ' is not accepted: expected ' // trim(accepted)
    end subroutine refuse

    !> A limit is broken: refuse or, with allow_unstable, warn.
    subroutine unstable(name, value, what, bound)
      character(len=*), intent(in) :: name, what
      real(dp), intent(in) :: value, bound
      character(len=message_len) :: text

      text = trim(name) // ' = ' // trim(number_text(value)) // ' exceeds ' &
        // trim(what) // ' ' // trim(number_text(bound))
      if (case%allow_unstable) then
        case%warnings = trim(case%warnings) // 'warning: ' // trim(text) &
          // ' (allow_unstable = .true.)' // achar(10)
      else
        message = 'setting ' // trim(text) // '; lower it, use dt = 0 for the' &
          // ' largest stable step, or set allow_unstable = .true.'
        refused = .true.
      end if
    end subroutine unstable

  end subroutine derive_case

  !> Morris's viscous operator applied to u = y^2 on the infinite initial
  !> lattice, divided by the exact nu d2u/dy2 (PHYSICS.md): 0.9922 for the
  !> quintic, h = 1.1 dx, eta = 0.1 h. Lengths in units of dx.
  real(dp) function viscous_lattice_sum(kernel, h_factor, eta_factor) result(ratio)
    integer, intent(in) :: kernel
    real(dp), intent(in) :: h_factor, eta_factor
    integer :: i, j, reach, m
    real(dp), allocatable :: r2(:), y2(:), f(:)

    reach = ceiling(kernel_support(kernel) * h_factor) + 1
    allocate (r2((2 * reach + 1)**2), y2((2 * reach + 1)**2))
    m = 0
    do j = -reach, reach
      do i = -reach, reach
        if (i == 0 .and. j == 0) cycle
        m = m + 1
        r2(m) = real(i * i + j * j, dp)
        y2(m) = real(j * j, dp)
      end do
    end do
    allocate (f(m))
    call kernel_gradient_factors(kernel, h_factor, m, r2(:m), f)
    ! L u = sum_j V_j 2 nu r^2 F / (r^2 + eta^2) (u_i - u_j), with u_i = 0,
    ! u_j = y_j^2, V_j = 1; the exact value is 2 nu.
    ratio = -sum(f * r2(:m) * y2(:m) / (r2(:m) + (eta_factor * h_factor)**2))
  end function viscous_lattice_sum

  !> Steps of size dt that reach time t (a step may overshoot by < 1e-6 dt).
  pure integer function steps_to(t, dt)
    real(dp), intent(in) :: t, dt
    steps_to = max(0, ceiling(t / dt - 1.0e-6_dp))
  end function steps_to

  !> Listed output times must be positive and increasing; those past t_end
  !> are dropped by output_schedule (a shorter run of the same case file).
  pure logical function valid_output_times(times)
    real(dp), intent(in) :: times(:)
    integer :: k
    valid_output_times = .true.
    do k = 1, size(times)
      if (times(k) < 0) exit
      if (.not. (times(k) > 0 .and. times(k) < huge(1.0_dp))) &
        valid_output_times = .false.
      if (k > 1) then
        if (times(k) <= times(k - 1)) valid_output_times = .false.
      end if
    end do
  end function valid_output_times

  !> Output steps: the listed output_times, or every output_interval, and
  !> always t_end last. Each time is rounded to a whole step.
  subroutine output_schedule(case, n_out, out_steps)
    type(case_t), intent(in) :: case
    integer, intent(out) :: n_out
    integer, allocatable, intent(out) :: out_steps(:)
    integer :: k, n_listed, n_interval
    integer, allocatable :: steps(:)

    n_listed = count(case%output_times > 0 .and. &
      case%output_times <= case%t_end * (1 + 1.0e-12_dp))
    if (count(case%output_times > 0) > 0) then
      allocate (steps(n_listed + 1))
      do k = 1, n_listed
        steps(k) = steps_to(case%output_times(k), case%dt_used)
      end do
      n_out = n_listed
    else
      n_interval = int(case%t_end / case%output_interval + 1.0e-9_dp)
      allocate (steps(n_interval + 1))
      do k = 1, n_interval
        steps(k) = steps_to(k * case%output_interval, case%dt_used)
      end do
      n_out = n_interval
    end if
    if (n_out == 0) then
      n_out = 1
      steps(1) = case%n_steps
    else if (steps(n_out) < case%n_steps) then
      n_out = n_out + 1
      steps(n_out) = case%n_steps
    end if
    out_steps = steps(:n_out)
  end subroutine output_schedule

  !> The settings and derived numbers as one JSON object.
  function case_json(case) result(json)
    type(case_t), intent(in) :: case
    character(len=:), allocatable :: json
    integer :: k

    associate (c => case)
      json = '{"settings": {' &
        // jr('length', c%length) // jr('height', c%height) &
        // ji('nx', c%nx) // ji('ny', c%ny) // ji('wall_layers', c%wall_layers) &
        // jr('jitter', c%jitter) // ji('seed', c%seed) &
        // jr('rho0', c%rho0) // jr('nu', c%nu) // jr('sound_speed', c%sound_speed) &
        // jr('body_force', c%body_force) &
        // jr('u_bottom', c%u_bottom) // jr('u_top', c%u_top) &
        // js('wall_rule', c%wall_rule) // jr('mirror_beta_max', c%mirror_beta_max) &
        // jr('dt', c%dt) // jr('t_end', c%t_end) // jr('h_factor', c%h_factor) &
        // js('kernel', c%kernel) // js('neighbour_search', c%neighbour_search) &
        // js('integrator', c%integrator) // jr('eta_factor', c%eta_factor) &
        // jl('viscosity_correction', c%viscosity_correction) &
        // js('continuity_form', c%continuity_form) &
        // jr('skin_factor', c%skin_factor) // jr('steady_tol', c%steady_tol) &
        // jl('allow_unstable', c%allow_unstable) &
        // jr('max_density_deviation', c%max_density_deviation) &
        // ji('check_interval', c%check_interval) &
        // jr('max_speed_factor', c%max_speed_factor) &
        // jr('output_interval', c%output_interval) &
        // '"output_times": ['
      do k = 1, count(c%output_times > 0)
        if (k > 1) json = json // ', '
        json = json // trim(number_json(c%output_times(k)))
      end do
      json = json // '], ' // js('output_dir', c%output_dir) &
        // '"write_profiles": ' // trim(logical_json(c%write_profiles)) &
        // '}, "derived": {' &
        // jr('dx', c%dx) // jr('h', c%h) // jr('cutoff', c%cutoff) &
        // ji('layers', c%layers) // ji('n_fluid', c%n_fluid) &
        // ji('n_wall', c%n_wall) // ji('n_total', c%n_total) &
        // jr('v_ref', c%v_ref) // jr('reynolds', c%reynolds) &
        // jr('c', c%c) // jr('mach', c%mach) &
        // jr('dt_acoustic', c%dt_acoustic) // jr('dt_force', c%dt_force) &
        // jr('dt_viscous', c%dt_viscous) // jr('dt', c%dt_used) &
        // ji('n_steps', c%n_steps) &
        // jr('viscous_lattice_sum', c%viscous_lattice_sum) &
        // jr('viscous_scale', c%viscous_scale) &
        // '"output_dir": "' // json_escape(trim(c%out_dir)) // '"}}'
    end associate

  contains

    function jr(name, value) result(text)
      character(len=*), intent(in) :: name
      real(dp), intent(in) :: value
      character(len=:), allocatable :: text
      text = '"' // name // '": ' // trim(number_json(value)) // ', '
    end function jr

    function ji(name, value) result(text)
      character(len=*), intent(in) :: name
      integer, intent(in) :: value
      character(len=:), allocatable :: text
      text = '"' // name // '": ' // trim(int_text(value)) // ', '
    end function ji

    function jl(name, value) result(text)
      character(len=*), intent(in) :: name
      logical, intent(in) :: value
      character(len=:), allocatable :: text
      text = '"' // name // '": ' // trim(logical_json(value)) // ', '
    end function jl

    function js(name, value) result(text)
      character(len=*), intent(in) :: name, value
      character(len=:), allocatable :: text
      text = '"' // name // '": "' // json_escape(trim(value)) // '", '
    end function js

  end function case_json

  !> The derived numbers as the lines both front ends print before a run.
  function case_report(case) result(text)
    type(case_t), intent(in) :: case
    character(len=:), allocatable :: text
    character(len=*), parameter :: nl = achar(10)

    associate (c => case)
      text = 'particles    ' // trim(int_text(c%n_fluid)) // ' fluid (' &
        // trim(int_text(c%nx)) // ' x ' // trim(int_text(c%ny)) // ') + ' &
        // trim(int_text(c%n_wall)) // ' virtual (' // trim(int_text(c%layers)) &
        // ' layers a wall) = ' // trim(int_text(c%n_total)) // nl
      text = text // 'resolution   dx = ' // sci(c%dx) // ' m, h = ' // sci(c%h) &
        // ' m (' // fixed(c%h_factor) // ' dx), ' // trim(c%kernel) &
        // ' kernel, support ' // fixed(c%cutoff / c%h) // ' h' // nl
      text = text // 'flow         F = ' // sci(c%body_force) // ' m/s^2, walls ' &
        // sci(c%u_bottom) // ' / ' // sci(c%u_top) // ' m/s, nu = ' // sci(c%nu) &
        // ' m^2/s' // nl
      text = text // 'reference    V_ref = ' // sci(c%v_ref) // ' m/s, Re = V_ref' &
        // ' height / nu = ' // trim(number_text(c%reynolds)) // nl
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
      if (c%body_force /= 0) then
        text = text // '  force      0.25 sqrt(h / |F|)  = ' // sci(c%dt_force) &
          // ' s, dt is ' // fixed(c%dt_used / c%dt_force) // ' of it' // nl
      else
        text = text // '  force      0.25 sqrt(h / |F|)  = none (F = 0)' // nl
      end if
      text = text // '  viscous    0.125 h^2 / nu      = ' // sci(c%dt_viscous) &
        // ' s, dt is ' // fixed(c%dt_used / c%dt_viscous) // ' of it' // nl
      text = text // 'run          ' // trim(int_text(c%n_steps)) // ' steps to t_end = ' &
        // trim(number_text(c%t_end)) // ' s, integrator ' // trim(c%integrator) &
        // ', search ' // trim(c%neighbour_search) // ', walls ' // trim(c%wall_rule) &
        // ', eta ' // trim(number_text(c%eta_factor)) // ' h, viscous factor ' &
        // fixed(c%viscous_scale) // nl // trim(c%warnings)
    end associate

  contains

    function sci(x) result(s)
      real(dp), intent(in) :: x
      character(len=:), allocatable :: s
      character(len=24) :: buffer
      write (buffer, '(es12.4e3)') x
      s = trim(adjustl(buffer))
    end function sci

    !> Four decimals with a leading zero (f0.4 drops it); large or tiny
    !> numbers in exponent form.
    function fixed(x) result(s)
      real(dp), intent(in) :: x
      character(len=:), allocatable :: s
      character(len=32) :: buffer
      if (abs(x) >= 1.0e6_dp .or. (abs(x) < 1.0e-3_dp .and. x /= 0) &
          .or. .not. (abs(x) < huge(1.0_dp))) then
        s = trim(number_text(x))
        return
      end if
      write (buffer, '(f0.4)') x
      s = trim(adjustl(buffer))
      if (s(1:1) == '.') s = '0' // s
      if (len(s) > 1) then
        if (s(1:2) == '-.') s = '-0' // s(2:)
      end if
    end function fixed

  end function case_report

  !> File name without folder and extension: 'cases/couette.nml' -> 'couette'.
  pure function case_name(path) result(name)
    character(len=*), intent(in) :: path
    character(len=len(path) + 4) :: name
    integer :: slash, dot
    slash = index(path, '/', back=.true.)
    name = path(slash + 1:)
    dot = index(name, '.', back=.true.)
    if (dot > 1) name = name(:dot - 1)
    if (len_trim(name) == 0) name = 'case'
  end function case_name

  function json_escape(text) result(out)
    character(len=*), intent(in) :: text
    character(len=:), allocatable :: out
    integer :: k
    out = ''
    do k = 1, len(text)
      if (text(k:k) == '"' .or. text(k:k) == '\') then
        out = out // '\' // text(k:k)
      else
        out = out // text(k:k)
      end if
    end do
  end function json_escape

  !> A real as JSON: 17 significant digits (exact round trip), null if not
  !> finite (JSON has no infinity).
  function number_json(x) result(text)
    real(dp), intent(in) :: x
    character(len=32) :: text
    if (abs(x) < huge(1.0_dp)) then
      write (text, '(es24.16e3)') x
      text = adjustl(text)
    else
      text = 'null'
    end if
  end function number_json

  function logical_json(x) result(text)
    logical, intent(in) :: x
    character(len=5) :: text
    text = merge('true ', 'false', x)
  end function logical_json

  !> A real for messages, short: 0.0125, 1.5e-05, 100.
  function number_text(x) result(text)
    real(dp), intent(in) :: x
    character(len=32) :: text
    integer :: k

    if (x == 0) then
      text = '0'
    else if (abs(x) >= 1.0e-3_dp .and. abs(x) < 1.0e5_dp) then
      write (text, '(f0.6)') x
      k = len_trim(text)
      do while (text(k:k) == '0')
        k = k - 1
      end do
      if (text(k:k) == '.') k = k - 1
      text = text(:k)
      if (text(1:1) == '.') text = '0' // text
      if (text(1:2) == '-.') text = '-0' // text(2:)
    else if (abs(x) < huge(1.0_dp)) then
      write (text, '(es12.4e3)') x
      text = adjustl(text)
      ! 1.5000E-005 -> 1.5e-05 (a three-digit exponent keeps its digits)
      k = index(text, 'E')
      if (text(k + 2:k + 2) == '0') then
        text = text(:k - 1) // 'e' // text(k + 1:k + 1) // text(k + 3:)
      else
        text = text(:k - 1) // 'e' // text(k + 1:)
      end if
      do while (index(text, '0e') > 0 .and. index(text, '.0e') == 0)
        k = index(text, '0e')
        text = text(:k - 1) // text(k + 1:)
      end do
      k = index(text, '.0e')
      if (k > 0) text = text(:k - 1) // text(k + 2:)
    else
      text = 'infinite or NaN'
    end if
  end function number_text

  function int_text(i) result(text)
    integer, intent(in) :: i
    character(len=16) :: text
    write (text, '(i0)') i
  end function int_text

end module sph_case
