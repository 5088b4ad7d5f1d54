!> The run's files, each written here and only here, for both front ends:
!>
!>   summary.json          settings, derived numbers, outcome, timing, build,
!>                         restart and checkpoint, the errors at every snapshot
!>   profiles.csv          t,x,y,u,v,rho,p,u_exact of every fluid particle at
!>                         every snapshot (write_profiles)
!>   forces.csv            the force and torque on every solid and the fluid's
!>                         flow rate and momentum, every force_interval steps
!>                         and at every snapshot (force_header, force_row)
!>   diagnosis.json        what failed, where and when (unstable runs)
!>   last_good_state.csv   t,x,y,u,v,rho,p of the fluid at the last check that
!>                         passed (unstable runs)
!>
!> (The ParaView series is written by sph_vtk, checkpoints by sph_checkpoint.)
!> Numbers are written with 17 significant digits, so they read back to the
!> same doubles. Every file goes through sph_files (temporary name, checked
!> writes, rename).
module sph_output
  use sph_kinds, only: dp
  use sph_case_type, only: case_t, derived_json
  use sph_settings, only: settings_json
  use sph_record, only: snapshot_record_t, record_json
  use sph_stability, only: diagnosis_t, row_watch_t, watch_spread
  use sph_json, only: json_object_t, json_array_t
  use sph_files, only: output_file_t, open_output, write_line, close_output
  use sph_report, only: solids_json
  use sph_solids, only: solid_t, body, bottom_wall
  use sph_packing, only: packing_t
  use sph_text, only: int_text, number_json
  implicit none
  private
  public :: profile_header, profile_header_of, write_profile_rows, write_state_file, write_text_file
  public :: summary_json, diagnosis_json, early_warning_json, run_summary_t
  public :: force_header, force_row

  !> What summary.json says of the run besides the case and the snapshots.
  type :: run_summary_t
    character(len=:), allocatable :: front_end, outcome
    character(len=:), allocatable :: signal           !< what interrupted it, '' for none
    integer :: steps = 0, start_step = 0, threads = 1
    integer :: particles = 0          !< in the case's nx columns, now
    integer :: stepped_particles = 0  !< stepped, now
    integer :: neighbour_builds = 0   !< builds of the neighbour list by this run
    real(dp) :: wall_seconds = 0, write_seconds = 0, particle_steps_per_second = 0
    character(len=:), allocatable :: restarted_from   !< the checkpoint, '' for none
    character(len=:), allocatable :: checkpoint       !< the last written, '' for none
    character(len=:), allocatable :: warnings         !< JSON strings, comma-separated
    type(row_watch_t) :: watch                        !< the early warning, if given
    type(packing_t) :: packing                        !< the fluid's packing, if done
  end type run_summary_t

  character(len=*), parameter :: profile_header = 't,x,y,u,v,rho,p,u_exact'
  character(len=*), parameter :: state_header = 't,x,y,u,v,rho,p'
  character(len=*), parameter :: row_format = '(es0.16e3, *(:, ",", es0.16e3))'

contains

  !> profiles.csv's header: without u_exact for a scene with no exact solution.
  function profile_header_of(exact_known) result(header)
    logical, intent(in) :: exact_known
    character(len=:), allocatable :: header
    header = profile_header
    if (.not. exact_known) header = profile_header(:index(profile_header, ',u_exact') - 1)
  end function profile_header_of

  !> forces.csv's header: t, step, the flow rate and the fluid's momentum,
  !> then each body's force and torque (body_<n>_fx, _fy, _torque; n its
  !> number in &bodies), then each wall's force (bottom_wall_fx, ...).
  function force_header(solids) result(header)
    type(solid_t), intent(in) :: solids(:)
    character(len=:), allocatable :: header, name
    integer :: k
    header = 't,step,flow_rate,momentum_x,momentum_y'
    do k = 1, size(solids)
      if (solids(k)%kind /= body) cycle
      name = 'body_' // int_text(solids(k)%number)
      header = header // ',' // name // '_fx,' // name // '_fy,' // name // '_torque'
    end do
    do k = 1, size(solids)
      if (solids(k)%kind == body) cycle
      name = trim(merge('bottom_wall', 'top_wall   ', solids(k)%kind == bottom_wall))
      header = header // ',' // name // '_fx,' // name // '_fy'
    end do
  end function force_header

  !> A line of forces.csv from a row of the force history (sph_time_stepping,
  !> record_forces: the step, Q, p_x, p_y, then each solid's F_x, F_y, T),
  !> in force_header's order; 17 digits.
  function force_row(solids, dt, row) result(line)
    type(solid_t), intent(in) :: solids(:)
    real(dp), intent(in) :: dt, row(:)
    character(len=:), allocatable :: line
    integer :: k
    line = number_json(row(1) * dt) // ',' // int_text(nint(row(1))) // ',' &
      // number_json(row(2)) // ',' // number_json(row(3)) // ',' // number_json(row(4))
    do k = 1, size(solids)
      if (solids(k)%kind /= body) cycle
      line = line // ',' // number_json(row(2 + 3 * k)) // ',' // number_json(row(3 + 3 * k)) &
        // ',' // number_json(row(4 + 3 * k))
    end do
    do k = 1, size(solids)
      if (solids(k)%kind == body) cycle
      line = line // ',' // number_json(row(2 + 3 * k)) // ',' // number_json(row(3 + 3 * k))
    end do
  end function force_row

  !> The rows of one snapshot: one a fluid particle (u_exact empty: no such column).
  subroutine write_profile_rows(file, t, x, y, u, v, rho, p, u_exact)
    type(output_file_t), intent(inout) :: file
    real(dp), intent(in) :: t
    real(dp), intent(in) :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    character(len=256) :: row
    integer :: i, ios

    do i = 1, size(x)
      if (.not. file%ok) return
      if (size(u_exact) > 0) then
        write (row, row_format, iostat=ios) t, x(i), y(i), u(i), v(i), rho(i), p(i), &
          u_exact(i)
      else
        write (row, row_format, iostat=ios) t, x(i), y(i), u(i), v(i), rho(i), p(i)
      end if
      call write_line(file, trim(row))
    end do
  end subroutine write_profile_rows

  !> last_good_state.csv and the like: the fluid at one time.
  subroutine write_state_file(path, t, x, y, u, v, rho, p, ok, message)
    character(len=*), intent(in) :: path
    real(dp), intent(in) :: t
    real(dp), intent(in) :: x(:), y(:), u(:), v(:), rho(:), p(:)
    logical, intent(out) :: ok
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: file
    character(len=256) :: row
    integer :: i, ios

    call open_output(file, path, .false.)
    call write_line(file, state_header)
    do i = 1, size(x)
      if (.not. file%ok) exit
      write (row, row_format, iostat=ios) t, x(i), y(i), u(i), v(i), rho(i), p(i)
      call write_line(file, trim(row))
    end do
    call close_output(file, ok, message)
  end subroutine write_state_file

  subroutine write_text_file(path, text, ok, message)
    character(len=*), intent(in) :: path, text
    logical, intent(out) :: ok
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: file
    call open_output(file, path, .false.)
    call write_line(file, text)
    call close_output(file, ok, message)
  end subroutine write_text_file

  !> summary.json. Both front ends write the same fields; they differ only
  !> in front_end and in the timing fields.
  function summary_json(case, run, records, provenance) result(json)
    type(case_t), intent(in) :: case
    type(run_summary_t), intent(in) :: run
    type(snapshot_record_t), intent(in) :: records(:)
    character(len=*), intent(in) :: provenance   !< the build and machine, JSON
    character(len=:), allocatable :: json
    type(json_object_t) :: j, restart
    type(json_array_t) :: snapshots
    integer :: k

    call j%add('front_end', run%front_end)
    call j%new_line()
    call j%add('case', case%source)
    call j%new_line()
    call j%add('outcome', run%outcome)
    call j%new_line()
    call add_optional(j, 'signal', run%signal)
    call j%new_line()
    if (len(run%restarted_from) > 0) then
      call restart%add('checkpoint', run%restarted_from)
      call restart%add('step', run%start_step)
      call j%add_json('restarted_from', restart%text())
    else
      call j%add_null('restarted_from')
    end if
    call j%new_line()
    call add_optional(j, 'checkpoint', run%checkpoint)
    call j%new_line()
    call j%add_json('warnings', '[' // run%warnings // ']')
    call j%new_line()
    call j%add_json('early_warning', early_warning_json(run%watch, case))
    call j%new_line()
    call j%add('steps', run%steps)
    call j%add('particles', run%particles)
    call j%add('stepped_particles', run%stepped_particles)
    call j%add('threads', run%threads)
    call j%add('neighbour_builds', run%neighbour_builds)
    call j%new_line()
    call j%add('wall_seconds', run%wall_seconds)
    call j%new_line()
    call j%add('write_seconds', run%write_seconds)
    call j%new_line()
    call j%add('particle_steps_per_second', run%particle_steps_per_second)
    call j%new_line()
    call j%add_json('build', provenance)
    call j%new_line()
    do k = 1, size(records)
      call snapshots%add_json(record_json(records(k)))
    end do
    call j%add_json('snapshots', snapshots%text(by_line=.true.))
    call j%new_line()
    call j%add_json('settings', settings_json(case%settings_t))
    call j%add_json('derived', derived_json(case))
    call j%new_line()
    call j%add_json('solids', solids_json(case))
    if (run%packing%done) then
      call j%new_line()
      call j%add_json('packing', packing_json(run%packing))
    end if
    json = j%text()
  end function summary_json

  !> What the packing of the fluid did (sph_packing).
  function packing_json(packing) result(json)
    type(packing_t), intent(in) :: packing
    character(len=:), allocatable :: json
    type(json_object_t) :: j
    call j%add('stored', packing%stored)
    call j%add('iterations', packing%iterations)
    call j%add('seconds', packing%seconds)
    call j%add('residual_start', packing%residual_start)
    call j%add('residual', packing%residual)
    call j%add('largest_step', packing%largest_step)
    call j%add('density_deviation', packing%density_deviation)
    json = j%text()
  end function packing_json

  !> diagnosis.json, and the diagnosis of the API's unstable event.
  function diagnosis_json(d) result(json)
    type(diagnosis_t), intent(in) :: d
    character(len=:), allocatable :: json
    type(json_object_t) :: j
    call j%add('criterion', d%criterion)
    call j%add('step', d%step)
    call j%add('time', d%time)
    call j%add('particle', d%particle)
    call j%add('x', d%x)
    call j%add('y', d%y)
    call j%add('u', d%u)
    call j%add('v', d%v)
    call j%add('rho', d%rho)
    call j%add('p', d%p)
    call j%add('value', d%value)
    call j%add('threshold', d%threshold)
    call j%add('message', d%message)
    json = j%text()
  end function diagnosis_json

  !> The early warning of an x-varying mode as numbers (null if none was
  !> given): its growth rate, in 1/s and in nu/height^2 (the unit of the
  !> stability study), and the time at which the spread of u along a row
  !> passed spread (1e-9 V_ref).
  function early_warning_json(watch, case) result(json)
    type(row_watch_t), intent(in) :: watch
    type(case_t), intent(in) :: case
    character(len=:), allocatable :: json
    type(json_object_t) :: j
    if (.not. watch%warned) then
      json = 'null'
      return
    end if
    call j%add('rate_per_second', watch%rate)
    call j%add('rate_nu_per_height2', watch%rate * case%height**2 / case%nu)
    call j%add('time', watch%crossed(4))
    call j%add('spread', watch_spread)
    json = j%text()
  end function early_warning_json

  !> A text member, or null for ''.
  subroutine add_optional(j, key, text)
    type(json_object_t), intent(inout) :: j
    character(len=*), intent(in) :: key, text
    if (len(text) == 0) then
      call j%add_null(key)
    else
      call j%add(key, text)
    end if
  end subroutine add_optional

end module sph_output
