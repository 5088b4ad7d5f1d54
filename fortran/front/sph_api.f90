!> The f2py boundary: plain arrays, scalars and strings in; status codes and
!> text replies out. A call that answers with text (JSON, or the message of
!> a refusal) returns its length, n_reply; fetch_reply then copies it out.
!> A case crosses as its canonical key=value text (case_load returns it),
!> never as a path, so nothing is read from disk after case_load.
!> Status: 0 success, 3 unstable run, else a refusal (the reply says why):
!> 2 bad input of the API's own, or a kind of sph_refusals, whose name
!> refusal_kind gives.
module sph_api
  use sph_kinds, only: dp
  use sph_case, only: case_t, load_case, case_text
  use sph_report, only: case_json, case_report
  use sph_provenance, only: provenance_json
  use sph_output, only: diagnosis_json, early_warning_json
  use sph_record, only: record_json
  use sph_json, only: json_object_t
  use sph_exact, only: exact_u => exact_velocity, errors_u => velocity_errors, &
    exact_wall_shear, exact_flow_rate
  use sph_drive, only: drive_of
  use sph_settings, only: choice_index, kernel_auto
  use sph_kernels, only: kernel_values, kernel_gradient_factors, &
    kernel_table_t, build_kernel_table, table_value, table_force
  use sph_neighbours, only: neighbour_list_t, build_neighbour_list
  use sph_verlet, only: skin_used
  use sph_reduction, only: output_count
  use sph_run, only: run_t, start_run, step_run, interrupt_run, fluid_state, restart_case, &
    add_fluid, event_chunk, &
    event_snapshot, event_finished, event_unstable, event_interrupted
  use sph_registry, only: slots, new_slot, free_slot, valid_handle, reply, set_reply
  use sph_text, only: int_text
  use sph_refusals, only: refusal_name
  implicit none
  private
  public :: case_load, case_load_restart, build_provenance, fetch_reply, refusal_kind
  public :: exact_profile, profile_errors, exact_wall_measures
  public :: run_create, run_step, run_interrupt, run_fluid, run_free, run_add_fluid
  public :: kernel, kernel_table, neighbours, list_skin_used

contains

  !> Loads the case file `path` ('' for none) with `overrides` (key=value
  !> lines). Reply: {"settings", "derived", "report", "text"} (text: the
  !> canonical key=value lines), or the message of the refusal.
  subroutine case_load(path, overrides, source, status, n_reply)
    character(len=*), intent(in) :: path, overrides, source
    integer, intent(out) :: status, n_reply
    type(case_t) :: case
    character(len=:), allocatable :: message

    call load_case(path, overrides, case, status, message, source)
    n_reply = case_reply(case, status, message)
  end subroutine case_load

  !> The case of a checkpoint (its settings and source) with `overrides`,
  !> for a restart without the case file. Reply as for case_load.
  subroutine case_load_restart(checkpoint, overrides, status, n_reply)
    character(len=*), intent(in) :: checkpoint, overrides
    integer, intent(out) :: status, n_reply
    type(case_t) :: case
    character(len=:), allocatable :: message

    call restart_case(checkpoint, overrides, case, status, message)
    n_reply = case_reply(case, status, message)
  end subroutine case_load_restart

  !> The reply of case_load: the case as JSON, or the message of the refusal.
  integer function case_reply(case, status, message) result(n_reply)
    type(case_t), intent(in) :: case
    integer, intent(in) :: status
    character(len=*), intent(in) :: message
    type(json_object_t) :: j
    if (status /= 0) then
      n_reply = set_reply(message)
      return
    end if
    call j%add_members(case_json(case))
    call j%add('report', case_report(case))
    call j%add('text', case_text(case))
    call j%add('source', case%source)
    n_reply = set_reply(j%text())
  end function case_reply

  !> Reply: the build and machine as JSON (sph_provenance).
  subroutine build_provenance(n_reply)
    integer, intent(out) :: n_reply
    n_reply = set_reply(provenance_json())
  end subroutine build_provenance

  !> Reply: the name of the refusal of this status ('value', 'restart', ...;
  !> sph_refusals).
  subroutine refusal_kind(status, n_reply)
    integer, intent(in) :: status
    integer, intent(out) :: n_reply
    n_reply = set_reply(refusal_name(status))
  end subroutine refusal_kind

  !> The bytes of the last reply.
  subroutine fetch_reply(n, bytes)
    integer, intent(in) :: n
    integer(1), intent(out) :: bytes(n)
    integer :: k, code
    bytes = 0
    if (.not. allocated(reply)) return
    do k = 1, min(n, len(reply))
      code = iachar(reply(k:k))
      if (code > 127) code = code - 256
      bytes(k) = int(code, 1)
    end do
  end subroutine fetch_reply

  !> The exact u(y, t) of a case (given by its text), u(k) at (y(k), t(k)):
  !> a profile at one time, a history at one height, or any mix. Each run
  !> of equal times is one call of exact_u (the time factors once).
  subroutine exact_profile(text, m, y, t, u, status, n_reply)
    character(len=*), intent(in) :: text
    integer, intent(in) :: m
    real(dp), intent(in) :: y(m)
    real(dp), intent(in) :: t(m)      !< u(k) is at (y(k), t(k))
    real(dp), intent(out) :: u(m)
    integer, intent(out) :: status, n_reply
    type(case_t) :: case
    character(len=:), allocatable :: message
    integer :: first, last

    u = 0
    n_reply = 0
    call load_case('', text, case, status, message)
    if (status /= 0) then
      n_reply = set_reply(message)
      return
    end if
    first = 1
    do while (first <= m)
      last = first
      do while (last < m)
        if (t(last + 1) /= t(first)) exit
        last = last + 1
      end do
      call exact_u(drive_of(case), y(first:last), t(first), u(first:last))
      first = last + 1
    end do
  end subroutine exact_profile

  !> Relative L2 and Linf errors of u(y) at time t against the exact solution.
  subroutine profile_errors(text, m, y, u, t, l2, linf, status, n_reply)
    character(len=*), intent(in) :: text
    integer, intent(in) :: m
    real(dp), intent(in) :: y(m), u(m)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: l2, linf
    integer, intent(out) :: status, n_reply
    type(case_t) :: case
    character(len=:), allocatable :: message

    l2 = 0
    linf = 0
    n_reply = 0
    call load_case('', text, case, status, message)
    if (status /= 0) then
      n_reply = set_reply(message)
      return
    end if
    call errors_u(drive_of(case), case%v_ref, y, u, t, l2, linf)
  end subroutine profile_errors

  !> The exact wall shear stresses [Pa] at y = 0 and y = height and the flow
  !> rate per unit depth [m^2/s] at the times t.
  subroutine exact_wall_measures(text, m, t, tau_bottom, tau_top, flow_rate, status, n_reply)
    character(len=*), intent(in) :: text
    integer, intent(in) :: m
    real(dp), intent(in) :: t(m)
    real(dp), intent(out) :: tau_bottom(m), tau_top(m), flow_rate(m)
    integer, intent(out) :: status, n_reply
    type(case_t) :: case
    character(len=:), allocatable :: message
    integer :: k

    tau_bottom = 0; tau_top = 0; flow_rate = 0
    n_reply = 0
    call load_case('', text, case, status, message)
    if (status /= 0) then
      n_reply = set_reply(message)
      return
    end if
    do k = 1, m
      call exact_wall_shear(drive_of(case), t(k), tau_bottom(k), tau_top(k))
      flow_rate(k) = exact_flow_rate(drive_of(case), t(k))
    end do
    tau_bottom = case%rho0 * tau_bottom
    tau_top = case%rho0 * tau_top
  end subroutine exact_wall_measures

  !> Starts a run of the case `text` (source: the case's name in reports
  !> and files), from rest or (restart /= '') from a checkpoint. With
  !> write_files, the run writes out_dir. handle > 0 on success (step: the
  !> step it starts from); else the refusal's status and the reply says why.
  subroutine run_create(text, source, out_dir, front_end, restart, write_files, handle, &
      step, status, n_reply)
    character(len=*), intent(in) :: text, source, out_dir, front_end, restart
    logical, intent(in) :: write_files
    integer, intent(out) :: handle, step, status, n_reply
    type(case_t) :: case
    character(len=:), allocatable :: message

    handle = 0
    step = 0
    n_reply = 0
    call load_case('', text, case, status, message, source)
    if (status == 0) then
      handle = new_slot()
      call start_run(slots(handle)%run, case, out_dir, front_end, write_files, restart, &
        status, message)
      step = slots(handle)%run%state%step
      if (status /= 0) then
        call free_slot(handle)
        handle = 0
      end if
    end if
    if (status /= 0) n_reply = set_reply(message)
  end subroutine run_create

  !> Advances a run to its next snapshot or for at most max_seconds (0: no
  !> limit). event: 0 time is up, 1 snapshot, 2 finished, 3 unstable,
  !> 4 a file could not be written. Reply: a JSON object with the event's
  !> name, the line to print and the event's numbers.
  subroutine run_step(handle, max_seconds, event, step, n_reply)
    integer, intent(in) :: handle
    real(dp), intent(in) :: max_seconds
    integer, intent(out) :: event, step, n_reply

    step = 0
    event = 4
    n_reply = set_reply('{"event": "failed", "line": "no run with this handle"}')
    if (.not. valid_handle(handle)) return
    call step_run(slots(handle)%run, max_seconds, event)
    step = slots(handle)%run%state%step
    n_reply = set_reply(event_json(slots(handle)%run, event))
  end subroutine run_step

  !> Stops a run where it is: with files, a checkpoint, the snapshots so
  !> far and the summary (outcome 'interrupted', and the signal). event 5, or 3 if the
  !> state fails the blow-up checks, or 4 if a file cannot be written.
  subroutine run_interrupt(handle, signal, event, n_reply)
    integer, intent(in) :: handle
    character(len=*), intent(in) :: signal   !< its name ('SIGTERM'), '' for an interrupt
    integer, intent(out) :: event, n_reply

    event = 4
    n_reply = set_reply('{"event": "failed", "line": "no run with this handle"}')
    if (.not. valid_handle(handle)) return
    call interrupt_run(slots(handle)%run, signal, event)
    n_reply = set_reply(event_json(slots(handle)%run, event))
  end subroutine run_interrupt

  !> A run's event as JSON: its name, the snapshot's measures or the
  !> diagnosis, and what the front ends show (outcome, steps, timing,
  !> threads, the checkpoint, warnings, the line to print).
  function event_json(run, event) result(json)
    type(run_t), intent(in) :: run
    integer, intent(in) :: event
    character(len=:), allocatable :: json
    type(json_object_t) :: j

    select case (event)
    case (event_chunk)
      call j%add('event', 'chunk')
    case (event_snapshot)
      call j%add('event', 'snapshot')
      call j%add_members(record_json(run%records(run%n_done)))
    case (event_unstable)
      call j%add('event', 'unstable')
      call j%add_json('diagnosis', diagnosis_json(run%diagnosis))
    case (event_finished)
      call j%add('event', 'finished')
    case (event_interrupted)
      call j%add('event', 'interrupted')
    case default
      call j%add('event', 'failed')
    end select
    call j%add('outcome', run%outcome)
    call j%add('steps', run%state%step)
    call j%add('n_fluid', output_count(run%case, run%state, .true.))
    call j%add('n_stepped', size(run%state%x))
    call j%add('wall_seconds', run%wall_seconds)
    call j%add('write_seconds', run%write_seconds)
    call j%add('threads', run%threads)
    call j%add('neighbour_builds', run%work%list%builds)
    call j%add('checkpoint', run%checkpoint)
    call j%add('warning', run%warning)
    call j%add_json('early_warning', early_warning_json(run%work%watch, run%case))
    call j%add('line', run%line)
    json = j%text()
  end function event_json

  !> The fluid of a run as it is now, in the case's nx columns (n = the
  !> n_fluid of its last event): after a snapshot, the snapshot; after a
  !> blow-up, the last state that passed the checks.
  subroutine run_fluid(handle, n, x, y, u, v, rho, p, status)
    integer, intent(in) :: handle, n
    real(dp), intent(out) :: x(n), y(n), u(n), v(n), rho(n), p(n)
    integer, intent(out) :: status
    real(dp), allocatable :: xs(:), ys(:), us(:), vs(:), rhos(:), ps(:)

    x = 0; y = 0; u = 0; v = 0; rho = 0; p = 0
    status = 2
    if (.not. valid_handle(handle)) return
    call fluid_state(slots(handle)%run, xs, ys, us, vs, rhos, ps)
    if (n /= size(xs)) return
    x = xs; y = ys; u = us; v = vs; rho = rhos; p = ps
    status = 0
  end subroutine run_fluid

  !> For tests: m fluid particles entering a run between its steps, at
  !> (x, y) with velocity (u, v) (sph_run, add_fluid: status 2 where it
  !> refuses them).
  subroutine run_add_fluid(handle, m, x, y, u, v, status)
    integer, intent(in) :: handle, m
    real(dp), intent(in) :: x(m), y(m), u(m), v(m)
    integer, intent(out) :: status
    status = 2
    if (.not. valid_handle(handle)) return
    call add_fluid(slots(handle)%run, x, y, u, v, status)
  end subroutine run_add_fluid

  subroutine run_free(handle)
    integer, intent(in) :: handle
    call free_slot(handle)
  end subroutine run_free

  !> W(r) and F(r) = (1/r) dW/dr of a named kernel, for tests.
  subroutine kernel(name, h, m, r, w, f, status)
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: h
    integer, intent(in) :: m
    real(dp), intent(in) :: r(m)
    real(dp), intent(out) :: w(m), f(m)
    integer, intent(out) :: status

    w = 0
    f = 0
    status = 2
    ! A kernel by name: 'auto' is a rule of the case, not a kernel.
    if (choice_index('kernel', name) == 0 .or. choice_index('kernel', name) == kernel_auto) return
    status = 0
    call kernel_values(choice_index('kernel', name), h, r**2, w)
    call kernel_gradient_factors(choice_index('kernel', name), h, m, r**2, f)
  end subroutine kernel

  !> W, F and G = r^2 F / (r^2 + (eta_factor h)^2) from the kernel table the
  !> force loops use, for tests against the exact functions.
  subroutine kernel_table(name, h, eta_factor, m, r, w, f, g, status)
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: h, eta_factor
    integer, intent(in) :: m
    real(dp), intent(in) :: r(m)
    real(dp), intent(out) :: w(m), f(m), g(m)
    integer, intent(out) :: status
    type(kernel_table_t) :: table
    integer :: k

    w = 0
    f = 0
    g = 0
    status = 2
    ! A kernel by name: 'auto' is a rule of the case, not a kernel.
    if (choice_index('kernel', name) == 0 .or. choice_index('kernel', name) == kernel_auto) return
    status = 0
    call build_kernel_table(choice_index('kernel', name), h, (eta_factor * h)**2, table)
    do k = 1, m
      w(k) = table_value(table, r(k)**2)
      call table_force(table, r(k)**2, f(k), g(k))
    end do
  end subroutine kernel_table

  !> Neighbour lists of the points (x, y) within `reach`, for tests: the
  !> neighbours of point i are index(start(i) : start(i+1) - 1), both
  !> relations together (a fluid point's fluid neighbours, then its solid
  !> ones). Points 1..n_fluid are fluid, the rest solid; length_y > 0:
  !> periodic along y with that period. n_index returns the number of
  !> entries; the call fails with status 2 if index is too short.
  subroutine neighbours(all_pair, length, length_y, reach, n, x, y, n_fluid, start, &
      capacity, index, n_index, status)
    logical, intent(in) :: all_pair
    real(dp), intent(in) :: length, length_y, reach
    integer, intent(in) :: n
    real(dp), intent(in) :: x(n), y(n)
    integer, intent(in) :: n_fluid
    integer, intent(out) :: start(n + 1)
    integer, intent(in) :: capacity
    integer, intent(out) :: index(capacity)
    integer, intent(out) :: n_index, status
    type(neighbour_list_t) :: list
    integer :: unwrapped(n)

    unwrapped = 0
    call build_neighbour_list(all_pair, length, length_y, reach, x, y, n_fluid, unwrapped, &
      unwrapped, reach, list)
    start = list%all%start
    n_index = list%all%start(n + 1) - 1
    index = 0
    status = 0
    if (n_index > capacity) then
      status = 2
      return
    end if
    index(:n_index) = list%all%index(:n_index)
  end subroutine neighbours

  !> For tests: the skin that moving the points from (x0, y0) to (x, y)
  !> has used of a list built at (x0, y0) (sph_neighbours, skin_used).
  !> x, y within the periods; wraps, wraps_y the periods each point has
  !> crossed since (x0, y0); strip_width as the time stepping's (dx).
  subroutine list_skin_used(length, length_y, cutoff, strip_width, n, x0, y0, n_fluid, x, y, &
      wraps, wraps_y, used)
    real(dp), intent(in) :: length, length_y, cutoff, strip_width
    integer, intent(in) :: n
    real(dp), intent(in) :: x0(n), y0(n), x(n), y(n)
    integer, intent(in) :: n_fluid, wraps(n), wraps_y(n)
    real(dp), intent(out) :: used
    type(neighbour_list_t) :: list
    integer :: unwrapped(n)

    unwrapped = 0
    call build_neighbour_list(.false., length, length_y, cutoff, x0, y0, n_fluid, unwrapped, &
      unwrapped, strip_width, list)
    used = skin_used(list%built, length, cutoff, x, y, wraps, wraps_y)
  end subroutine list_skin_used

end module sph_api
