!> What the pair loops (sph_equations, sph_density) read and keep: the
!> particles' columns, each inner pair's terms, each contact pair's
!> geometry, the concentration gradient, and on the one-column lattice each
!> pair's sums over its periodic images, with their sizes, which follow the
!> state's counts and the list's pairs (fit_pair_scratch).
module sph_pair_scratch
  use sph_kinds, only: dp
  use sph_kernels, only: kernel_table_t, table_interval
  use sph_particles, only: state_t
  use sph_neighbours, only: neighbour_list_t
  use sph_periodic, only: periodic_box_t, separation, wrap_everywhere
  implicit none
  private
  public :: pair_scratch_t, fit_pair_scratch, tabulate_images
  public :: col_x, col_y, col_u, col_v, col_p_rho2, col_inv_rho, col_mass, col_weight, &
    col_volume, col_u_div, col_v_div
  public :: term_div, term_ax, term_ay, term_geo_x, term_geo_y, contact_beta, contact_fx, &
    contact_fy, contact_moment

  !> Columns of the particles the pair loops read (a row a particle, set
  !> each step by sph_equations' fill_columns): position, velocity,
  !> P / rho^2, 1 / rho, m, the continuity weight w (m, or m / rho for
  !> 'volume'), the volume m / rho, and a solid particle's velocity in the
  !> continuity term (for a wall its own, the virtual one; for a body its
  !> body's).
  integer, parameter :: col_x = 1, col_y = 2, col_u = 3, col_v = 4, col_p_rho2 = 5, &
    col_inv_rho = 6, col_mass = 7, col_weight = 8, col_volume = 9, col_u_div = 10, &
    col_v_div = 11, n_columns = 11

  !> Columns of what the inner loop keeps of each pair (i, j > i), by pair
  !> number (sph_neighbours): j's shares of the continuity rate and of the
  !> two accelerations, and the pair geometry F x_ij summed over the images
  !> (kept for the semi-implicit density and shifting). A contact pair
  !> keeps its geometry (columns 1 and 2), under the mirror rule its factor
  !> beta (contact_beta), the force of the fluid particle on the solid
  !> particle (contact_fx, contact_fy: what the solid's force sums) and its
  !> moment about the solid particle when it acts half way between the two
  !> (contact_moment: what the solid's torque adds); a solid particle takes
  !> no share of the rates.
  integer, parameter :: term_div = 1, term_ax = 2, term_ay = 3, term_geo_x = 4, &
    term_geo_y = 5, n_terms = 5, contact_beta = 3, contact_fx = 4, contact_fy = 5, &
    contact_moment = 6, n_contact_terms = 6

  type :: pair_scratch_t
    real(dp), allocatable :: q(:, :)          !< (particles, n_columns)
    real(dp), allocatable :: inner(:, :)      !< (>= inner pairs, n_terms)
    real(dp), allocatable :: contact(:, :)    !< (>= contact pairs, 6): F x_ib, beta, force,
                                              !< its moment
    !> The fluid's concentration gradient grad C_i = sum_j V_j grad_i W_ij
    !> (shifting; zeros without).
    real(dp), allocatable :: grad_cx(:), grad_cy(:)   !< (fluid particles)
    !> The one-column lattice's sums over each pair's images of F, F dx and
    !> G (tabulate_images; no rows where only the nearest image counts).
    real(dp), allocatable :: inner_images(:, :), contact_images(:, :)  !< (pairs, 3)
    !> The contact pairs keep their forces (contact_fx, ...) at this
    !> evaluation: where the solids' forces are asked for (a row of
    !> forces.csv, a snapshot), not at every step.
    logical :: keep_forces = .true.
  end type pair_scratch_t

contains

  !> Sizes the scratch for the state's particles and the list's pairs, with
  !> room for 1/8 more pairs so that rebuilt lists rarely reallocate; it
  !> follows the counts when they change.
  subroutine fit_pair_scratch(box, s, list, scratch)
    type(periodic_box_t), intent(in) :: box
    type(state_t), intent(in) :: s
    type(neighbour_list_t), intent(in) :: list
    type(pair_scratch_t), intent(inout) :: scratch
    integer :: n_contact

    if (allocated(scratch%q)) then
      if (size(scratch%q, 1) /= size(s%x) .or. size(scratch%grad_cx) /= s%n_fluid) &
        deallocate (scratch%q, scratch%grad_cx, scratch%grad_cy)
    end if
    if (.not. allocated(scratch%q)) allocate (scratch%q(size(s%x), n_columns), &
      scratch%grad_cx(s%n_fluid), scratch%grad_cy(s%n_fluid), source=0.0_dp)
    call fit_rows(scratch%inner, list%n_pairs, n_terms)
    n_contact = list%contact%start(size(list%contact%start)) - 1
    call fit_rows(scratch%contact, n_contact, n_contact_terms)
    call fit_rows(scratch%inner_images, merge(list%n_pairs, 0, box%images > 0), 3)
    call fit_rows(scratch%contact_images, merge(n_contact, 0, box%images > 0), 3)

  contains

    subroutine fit_rows(a, rows, columns)
      real(dp), allocatable, intent(inout) :: a(:, :)
      integer, intent(in) :: rows, columns
      if (allocated(a)) then
        if (size(a, 1) >= rows) return
        deallocate (a)
      end if
      allocate (a(rows + rows / 8, columns))
    end subroutine fit_rows

  end subroutine fit_pair_scratch

  !> The sums over the periodic images m of each pair, |m| <= box%images
  !> (sph_periodic; those beyond the support add exact zeros), of F, F dx
  !> and G: the inner pairs by pair number and the contact pairs by entry,
  !> for the one-column lattice, before its pair loops (which then carry no
  !> loop over images). The particles' columns must be filled.
  subroutine tabulate_images(box, table, list, scratch)
    type(periodic_box_t), intent(in) :: box
    type(kernel_table_t), intent(in) :: table
    type(neighbour_list_t), intent(in) :: list
    type(pair_scratch_t), intent(inout) :: scratch
    integer :: i, k
    associate (inner => list%inner, contact => list%contact)
      do i = 1, size(inner%start) - 1
        do k = list%split(i), inner%start(i + 1) - 1
          scratch%inner_images(k + list%upper_base(i) - list%split(i), :) &
            = image_sums(i, inner%index(k))
        end do
        do k = contact%start(i), contact%start(i + 1) - 1
          scratch%contact_images(k, :) = image_sums(i, contact%index(k))
        end do
      end do
    end associate

  contains

    !> [sum F, sum F dx, sum G] of the pair (i, j).
    function image_sums(i, j) result(sums)
      integer, intent(in) :: i, j
      real(dp) :: sums(3)
      real(dp) :: x_ij, y_ij, dx, f, frac
      integer :: m, node
      call separation(box, wrap_everywhere(box), scratch%q(i, col_x), scratch%q(i, col_y), &
        scratch%q(j, col_x), scratch%q(j, col_y), x_ij, y_ij)
      sums = 0
      do m = -box%images, box%images
        dx = x_ij + m * box%length
        call table_interval(table, dx * dx + y_ij * y_ij, node, frac)
        f = table%force(1, node) + frac * table%force(2, node)
        sums(1) = sums(1) + f
        sums(2) = sums(2) + f * dx
        ! G's node and slope added to the sum one after the other: the
        ! numbers of the paper's cases, bit for bit, as they were first run.
        sums(3) = sums(3) + table%force(3, node) + frac * table%force(4, node)
      end do
    end function image_sums

  end subroutine tabulate_images

end module sph_pair_scratch
