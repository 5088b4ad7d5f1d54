!> Where a result was computed: the build (version, commit, native or
!> portable, compiler) and the machine (CPU model, threads). Every
!> summary.json carries it, and the benchmarks put it in their results.
module sph_provenance
  use sph_build_info, only: build_version, build_commit, build_native, build_compiler
  use sph_json, only: json_object_t
  !$ use omp_lib, only: omp_get_max_threads
  implicit none
  private
  public :: provenance_json, thread_count, cpu_model

contains

  !> OpenMP's thread count (OMP_NUM_THREADS, or all cores).
  integer function thread_count()
    thread_count = 1
    !$ thread_count = omp_get_max_threads()
  end function thread_count

  function provenance_json() result(json)
    character(len=:), allocatable :: json
    type(json_object_t) :: j
    call j%add('version', build_version)
    call j%add('commit', build_commit)
    call j%add('native', build_native)
    call j%add('compiler', build_compiler)
    call j%add('cpu', cpu_model())
    call j%add('threads', thread_count())
    json = j%text()
  end function provenance_json

  !> The "model name" line of /proc/cpuinfo ('unknown' where there is none).
  function cpu_model() result(model)
    character(len=:), allocatable :: model
    character(len=512) :: line
    integer :: unit, ios, colon

    model = 'unknown'
    open (newunit=unit, file='/proc/cpuinfo', status='old', action='read', iostat=ios)
    if (ios /= 0) return
    do
      read (unit, '(a)', iostat=ios) line
      if (ios /= 0) exit
      if (index(line, 'model name') == 1) then
        colon = index(line, ':')
        model = trim(adjustl(line(colon + 1:)))
        exit
      end if
    end do
    close (unit)
  end function cpu_model

end module sph_provenance
