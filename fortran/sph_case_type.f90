!> A case: its settings (sph_settings, from the table) and the numbers
!> derived from them (sph_case_derive). Every module of the core reads the
!> case through this type; only sph_case makes one.
module sph_case_type
  use sph_kinds, only: dp
  use sph_settings, only: settings_t
  implicit none
  private
  public :: case_t

  type, extends(settings_t) :: case_t
    character(len=:), allocatable :: source   !< the case file, '' for none
    ! Choices, as the constants of the modules that act on them.
    integer :: kernel_kind = 0       !< sph_kernels
    integer :: search_kind = 0       !< sph_neighbours
    integer :: integrator_kind = 0   !< sph_time_stepping
    integer :: wall_rule_kind = 0    !< sph_walls
    integer :: continuity_kind = 0   !< sph_equations
    ! Particles: those stepped (n_fluid, n_wall, n_total in `columns` columns
    ! over the periodic length `period`) and those of the case's nx columns,
    ! which every output shows (n_fluid_out, n_total_out); the two differ
    ! when the run steps one column for the lattice (sph_reduction).
    integer :: layers = 0            !< virtual layers a wall
    integer :: n_fluid = 0, n_wall = 0, n_total = 0
    integer :: n_fluid_out = 0, n_total_out = 0
    integer :: columns = 0           !< columns stepped: nx, or 1
    real(dp) :: period = 0           !< periodic length stepped: columns dx
    integer :: images = 0            !< periodic images each way within the support
    logical :: watch_rows = .false.  !< the early warning applies (sph_stability)
    character(len=:), allocatable :: reduction_note   !< which lattice and why
    real(dp) :: dx = 0, h = 0, cutoff = 0, skin = 0
    ! Flow (docs/physics.md, "Reference speed and sound speed").
    real(dp) :: v_ref = 0, reynolds = 0, c = 0, mach = 0
    !> An oscillating drive (sph_drive; docs/physics.md, "Oscillating drive"):
    !> any amplitude non-zero; omega = 2 pi oscillation_frequency.
    logical :: oscillating = .false.
    real(dp) :: omega = 0
    real(dp) :: force_peak = 0           !< largest |F(t)|, for the limits and c
    !> Scales of the wall shear stress [Pa] and flow rate [m^2/s] errors (sph_exact)
    real(dp) :: wall_shear_scale = 0, flow_rate_scale = 0
    ! Time step (docs/physics.md, "Time-step limits").
    real(dp) :: dt_acoustic = 0, dt_force = 0, dt_viscous = 0, dt_used = 0
    real(dp) :: dt_oscillation = 0   !< a period / 100 with an oscillating drive, else huge
    integer :: n_steps = 0
    !> euler: the density from the velocities after the kick, which keeps
    !> the acoustic modes stable (docs/physics.md, "Time stepping")
    logical :: semi_implicit_density = .false.
    ! Particle shifting (sph_growth; docs/physics.md, "Particle shifting").
    logical :: shift_particles = .false.
    real(dp) :: shift_diffusivity = 0   !< D of dr = -D dt grad C [m^2/s]
    character(len=:), allocatable :: shifting_note
    integer :: reinit_interval = 0       !< steps between summation densities, 0 = none
    real(dp) :: density_sum_scale = 1    !< 1 / (sum_j W_ij dx^2 on the initial lattice)
    ! Morris's operator on the lattice (docs/physics.md, "Lattice sums").
    real(dp) :: viscous_lattice_sum = 1, viscous_scale = 1
    character(len=:), allocatable :: out_dir   !< output_dir, or output/<case name>
    character(len=:), allocatable :: warnings  !< lines printed before a run
  end type case_t

end module sph_case_type
