!> The f2py boundary: plain arrays, scalars and strings in; status codes and
!> messages out. A case is named by its file path and its overrides
!> (key=value lines), and read afresh by each call (read_case is cheap), so
!> no state hides between calls: the caller owns every particle array.
!> Status: 0 success, 2 bad input (message says why), 3 unstable run.
module sph_api
  use sph_kinds, only: dp
  use sph_case, only: case_t, read_case, read_sized_case, case_json, &
    case_report, output_schedule, message_len
  use sph_particles, only: setup_state => initial_state
  use sph_time_stepping, only: advance_state => advance
  use sph_exact, only: exact_u => exact_velocity, errors_u => velocity_errors
  use sph_kernels, only: kernel_id, kernel_values, kernel_gradient_factors, &
    kernel_table_t, build_kernel_table, table_value, table_force
  use sph_neighbours, only: neighbour_list_t, build_neighbour_list
  implicit none

contains

  !> Settings and derived numbers as JSON, and the report both front ends
  !> print before a run.
  subroutine load_case(path, overrides, status, message, json, report)
    character(len=*), intent(in) :: path, overrides
    integer, intent(out) :: status
    character(len=1024), intent(out) :: message
    character(len=16384), intent(out) :: json
    character(len=4096), intent(out) :: report
    type(case_t) :: case
    character(len=message_len) :: msg

    json = ''
    report = ''
    call read_case(path, overrides, case, status, msg)
    message = msg
    if (status /= 0) return
    json = case_json(case)
    report = case_report(case)
  end subroutine load_case

  !> Steps at which snapshots are taken (n_out of them, at most n_max).
  subroutine output_steps(path, overrides, n_max, steps, n_out, status, message)
    character(len=*), intent(in) :: path, overrides
    integer, intent(in) :: n_max
    integer, intent(out) :: steps(n_max)
    integer, intent(out) :: n_out, status
    character(len=1024), intent(out) :: message
    type(case_t) :: case
    integer, allocatable :: schedule(:)
    character(len=message_len) :: msg

    steps = 0
    n_out = 0
    call read_case(path, overrides, case, status, msg)
    message = msg
    if (status /= 0) return
    call output_schedule(case, n_out, schedule)
    n_out = min(n_out, n_max)
    steps(:n_out) = schedule(:n_out)
  end subroutine output_steps

  subroutine initial_state(path, overrides, n, x, y, u, v, rho, p, mass, kind, &
      status, message)
    character(len=*), intent(in) :: path, overrides
    integer, intent(in) :: n
    real(dp), intent(inout) :: x(n), y(n), u(n), v(n), rho(n), p(n), mass(n)
    integer, intent(inout) :: kind(n)
    integer, intent(out) :: status
    character(len=1024), intent(out) :: message
    type(case_t) :: case

    call read_sized_case(path, overrides, n, case, status, message)
    if (status /= 0) return
    call setup_state(case, x, y, u, v, rho, p, mass, kind)
  end subroutine initial_state

  !> Advances the state from `step` to `target_step`; see sph_time_stepping.
  subroutine advance(path, overrides, n, x, y, u, v, rho, p, mass, kind, &
      drho, ax, ay, step, target_step, status, message, diagnosis, change, &
      rebuilds)
    character(len=*), intent(in) :: path, overrides
    integer, intent(in) :: n
    real(dp), intent(inout) :: x(n), y(n), u(n), v(n), rho(n), p(n), mass(n)
    integer, intent(inout) :: kind(n)
    real(dp), intent(inout) :: drho(n), ax(n), ay(n)
    integer, intent(inout) :: step
    integer, intent(in) :: target_step
    integer, intent(out) :: status
    character(len=1024), intent(out) :: message
    character(len=2048), intent(out) :: diagnosis
    real(dp), intent(out) :: change
    integer, intent(out) :: rebuilds
    type(case_t) :: case

    diagnosis = ''
    change = 0
    rebuilds = 0
    call read_sized_case(path, overrides, n, case, status, message)
    if (status /= 0) return
    call advance_state(case, x, y, u, v, rho, p, mass, kind, drho, ax, ay, &
      step, target_step, status, diagnosis, change, rebuilds)
  end subroutine advance

  !> The exact u(y, t) of the case (sph_exact).
  subroutine exact_velocity(path, overrides, m, y, t, u, status, message)
    character(len=*), intent(in) :: path, overrides
    integer, intent(in) :: m
    real(dp), intent(in) :: y(m)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: u(m)
    integer, intent(out) :: status
    character(len=1024), intent(out) :: message
    type(case_t) :: case
    character(len=message_len) :: msg

    u = 0
    call read_case(path, overrides, case, status, msg)
    message = msg
    if (status /= 0) return
    call exact_u(case%height, case%nu, case%body_force, case%u_bottom, &
      case%u_top, y, t, u)
  end subroutine exact_velocity

  !> Relative L2 and Linf errors of u(y) at time t against the exact solution.
  subroutine velocity_errors(path, overrides, m, y, u, t, l2, linf, status, message)
    character(len=*), intent(in) :: path, overrides
    integer, intent(in) :: m
    real(dp), intent(in) :: y(m), u(m)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: l2, linf
    integer, intent(out) :: status
    character(len=1024), intent(out) :: message
    type(case_t) :: case
    character(len=message_len) :: msg

    l2 = 0
    linf = 0
    call read_case(path, overrides, case, status, msg)
    message = msg
    if (status /= 0) return
    call errors_u(case%height, case%nu, case%body_force, case%u_bottom, &
      case%u_top, case%v_ref, y, u, t, l2, linf)
  end subroutine velocity_errors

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
    if (kernel_id(name) == 0) return
    status = 0
    call kernel_values(kernel_id(name), h, r**2, w)
    call kernel_gradient_factors(kernel_id(name), h, m, r**2, f)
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
    if (kernel_id(name) == 0) return
    status = 0
    call build_kernel_table(kernel_id(name), h, (eta_factor * h)**2, table)
    do k = 1, m
      w(k) = table_value(table, r(k)**2)
      call table_force(table, r(k)**2, f(k), g(k))
    end do
  end subroutine kernel_table

  !> Neighbour lists of the points (x, y) within `reach`, for tests: the
  !> neighbours of point i are index(start(i) : start(i+1) - 1). kind as in
  !> sph_particles (0 fluid). n_index returns the number of entries; the call
  !> fails with status 2 if index is too short.
  subroutine neighbours(all_pair, length, reach, n, x, y, kind, start, &
      capacity, index, n_index, status)
    logical, intent(in) :: all_pair
    real(dp), intent(in) :: length, reach
    integer, intent(in) :: n
    real(dp), intent(in) :: x(n), y(n)
    integer, intent(in) :: kind(n)
    integer, intent(out) :: start(n + 1)
    integer, intent(in) :: capacity
    integer, intent(out) :: index(capacity)
    integer, intent(out) :: n_index, status
    type(neighbour_list_t) :: list

    call build_neighbour_list(all_pair, length, reach, x, y, kind, list)
    start = list%start
    n_index = list%start(n + 1) - 1
    index = 0
    status = 0
    if (n_index > capacity) then
      status = 2
      return
    end if
    index(:n_index) = list%index(:n_index)
  end subroutine neighbours

end module sph_api
