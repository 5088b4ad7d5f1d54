!> When a loop over particles is worth several threads: opening a parallel
!> region costs a few microseconds, more than the work of a small loop, so
!> a run of few particles (one column stepped, say) steps on one thread.
!> Every particle's result is computed the same way either way, so the
!> numbers do not depend on this (or on the thread count).
module sph_threads
  implicit none
  private
  public :: parallel_min_particles

  !> Loops over fewer particles run on one thread. Measured on 2 cores
  !> (benchmarks/speed.py): the paper case on one column (88 particles)
  !> steps 1.3x faster on one thread than on two; 20 x 40 (960 particles)
  !> gains from the second thread.
  integer, parameter :: parallel_min_particles = 400
end module sph_threads
