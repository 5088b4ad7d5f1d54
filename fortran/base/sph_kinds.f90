!> Working precision of the whole core. Kept in its own module, listed first
!> among the f2py inputs, so that f2py maps real(dp) to C double.
module sph_kinds
  implicit none
  private
  public :: dp

  integer, parameter :: dp = kind(1.0d0)
end module sph_kinds
