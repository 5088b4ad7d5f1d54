!> The run's files, each written here and only here, for both front ends:
!>
!>   summary.json          settings, derived numbers, outcome, timing, build,
!>                         restart and checkpoint, the errors at every snapshot
!>   profiles.csv          t,x,y,u,v,rho,p,u_exact of every fluid particle at
!>                         every snapshot (write_profiles)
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
  use sph_case_type, only: case_t
  use sph_report, only: case_json
  use sph_files, only: output_file_t, open_output, write_line, close_output
  use sph_text, only: number_json, int_text, json_string
  implicit none
  private
  public :: profile_header, write_profile_rows, write_state_file, write_text_file
  public :: summary_json, snapshot_record_t, snapshot_json
  public :: record_fields, record_values, record_of

  character(len=*), parameter :: profile_header = 't,x,y,u,v,rho,p,u_exact'
  character(len=*), parameter :: state_header = 't,x,y,u,v,rho,p'
  character(len=*), parameter :: row_format = '(es0.16e3, *(:, ",", es0.16e3))'

  !> One snapshot in the summary: its time, step, errors against the exact
  !> solution, the velocity change since the previous one and the spread of
  !> u along the rows (both over V_ref); the wall shear stresses and the flow
  !> rate, of the particles and exact (sph_flow_measures), and their errors
  !> over the case's scales.
  type :: snapshot_record_t
    real(dp) :: t = 0
    real(dp) :: t_output = 0   !< the output time asked for (t: the step's time at or past it)
    integer :: step = 0
    real(dp) :: l2 = 0, linf = 0, change = 0
    real(dp) :: spread = 0   !< the largest spread of u along a row, over V_ref
    real(dp) :: tau_bottom = 0, tau_top = 0, tau_bottom_exact = 0, tau_top_exact = 0  !< Pa
    real(dp) :: flow_rate = 0, flow_rate_exact = 0     !< m^2/s
    real(dp) :: tau_error = 0, flow_rate_error = 0     !< over wall_shear_scale, flow_rate_scale
  end type snapshot_record_t

  !> The numbers of a record, as record_values lists them (checkpoints).
  integer, parameter :: record_fields = 15

contains

  !> A record's numbers in a fixed order (the step exact as a double), for
  !> the checkpoint; record_of reads them back.
  pure function record_values(r) result(values)
    type(snapshot_record_t), intent(in) :: r
    real(dp) :: values(record_fields)
    values = [r%t, r%t_output, real(r%step, dp), r%l2, r%linf, r%change, r%spread, &
      r%tau_bottom, r%tau_top, r%tau_bottom_exact, r%tau_top_exact, r%flow_rate, &
      r%flow_rate_exact, r%tau_error, r%flow_rate_error]
  end function record_values

  pure function record_of(values) result(r)
    real(dp), intent(in) :: values(record_fields)
    type(snapshot_record_t) :: r
    r%t = values(1); r%t_output = values(2); r%step = nint(values(3))
    r%l2 = values(4); r%linf = values(5); r%change = values(6); r%spread = values(7)
    r%tau_bottom = values(8); r%tau_top = values(9)
    r%tau_bottom_exact = values(10); r%tau_top_exact = values(11)
    r%flow_rate = values(12); r%flow_rate_exact = values(13)
    r%tau_error = values(14); r%flow_rate_error = values(15)
  end function record_of

  !> The rows of one snapshot: one a fluid particle.
  subroutine write_profile_rows(file, t, x, y, u, v, rho, p, u_exact)
    type(output_file_t), intent(inout) :: file
    real(dp), intent(in) :: t
    real(dp), intent(in) :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    character(len=256) :: row
    integer :: i, ios

    do i = 1, size(x)
      if (.not. file%ok) return
      write (row, row_format, iostat=ios) t, x(i), y(i), u(i), v(i), rho(i), p(i), &
        u_exact(i)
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
  function summary_json(case, front_end, outcome, signal, steps, start_step, threads, &
      wall_seconds, write_seconds, particle_steps_per_second, records, provenance, &
      restarted_from, checkpoint, warnings) result(json)
    type(case_t), intent(in) :: case
    character(len=*), intent(in) :: front_end, outcome, provenance
    character(len=*), intent(in) :: signal       !< what interrupted the run, '' for none
    character(len=*), intent(in) :: restarted_from, checkpoint  !< '' for none
    character(len=*), intent(in) :: warnings   !< JSON strings, comma-separated
    integer, intent(in) :: steps, start_step, threads
    real(dp), intent(in) :: wall_seconds, write_seconds, particle_steps_per_second
    type(snapshot_record_t), intent(in) :: records(:)
    character(len=:), allocatable :: json, whole
    character(len=*), parameter :: nl = achar(10)
    integer :: k

    json = '{"front_end": ' // json_string(front_end) // ',' // nl &
      // ' "case": ' // json_string(case%source) // ',' // nl &
      // ' "outcome": ' // json_string(outcome) // ',' // nl &
      // ' "signal": ' // optional_string(signal) // ',' // nl &
      // ' "restarted_from": ' // restart_json(restarted_from, start_step) // ',' // nl &
      // ' "checkpoint": ' // optional_string(checkpoint) // ',' // nl &
      // ' "warnings": [' // warnings // '],' // nl &
      // ' "steps": ' // int_text(steps) // ', "particles": ' // int_text(case%n_total_out) &
      // ', "stepped_particles": ' // int_text(case%n_total) &
      // ', "threads": ' // int_text(threads) // ',' // nl &
      // ' "wall_seconds": ' // number_json(wall_seconds) // ',' // nl &
      // ' "write_seconds": ' // number_json(write_seconds) // ',' // nl &
      // ' "particle_steps_per_second": ' // number_json(particle_steps_per_second) &
      // ',' // nl // ' "build": ' // provenance // ',' // nl // ' "snapshots": ['
    do k = 1, size(records)
      if (k > 1) json = json // ','
      json = json // nl // '  ' // snapshot_json(records(k))
    end do
    whole = case_json(case)
    ! The settings and derived objects, without case_json's outer braces.
    json = json // nl // ' ],' // nl // ' ' // whole(2:len(whole) - 1) // '}'
  end function summary_json

  !> One snapshot's numbers as a JSON object (summary.json and the API's
  !> snapshot events).
  function snapshot_json(r) result(json)
    type(snapshot_record_t), intent(in) :: r
    character(len=:), allocatable :: json
    json = '{"t": ' // number_json(r%t) // ', "t_output": ' // number_json(r%t_output) &
      // ', "step": ' // int_text(r%step) &
      // ', "l2": ' // number_json(r%l2) // ', "linf": ' // number_json(r%linf) &
      // ', "change": ' // number_json(r%change) // ', "spread": ' // number_json(r%spread) &
      // ', "tau_bottom": ' // number_json(r%tau_bottom) &
      // ', "tau_bottom_exact": ' // number_json(r%tau_bottom_exact) &
      // ', "tau_top": ' // number_json(r%tau_top) &
      // ', "tau_top_exact": ' // number_json(r%tau_top_exact) &
      // ', "flow_rate": ' // number_json(r%flow_rate) &
      // ', "flow_rate_exact": ' // number_json(r%flow_rate_exact) &
      // ', "tau_error": ' // number_json(r%tau_error) &
      // ', "flow_rate_error": ' // number_json(r%flow_rate_error) // '}'
  end function snapshot_json

  !> {"checkpoint": path, "step": the step it continued from}, or null.
  function restart_json(checkpoint, step) result(json)
    character(len=*), intent(in) :: checkpoint
    integer, intent(in) :: step
    character(len=:), allocatable :: json
    json = 'null'
    if (len(checkpoint) > 0) json = '{"checkpoint": ' // json_string(checkpoint) &
      // ', "step": ' // int_text(step) // '}'
  end function restart_json

  !> A JSON string, or null for ''.
  function optional_string(text) result(json)
    character(len=*), intent(in) :: text
    character(len=:), allocatable :: json
    if (len(text) == 0) then
      json = 'null'
    else
      json = json_string(text)
    end if
  end function optional_string

end module sph_output
