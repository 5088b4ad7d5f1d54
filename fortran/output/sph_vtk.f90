!> ParaView output: one VTK XML unstructured grid a snapshot
!> (particles_NNNN.vtu, one VTK_VERTEX cell a particle, every particle,
!> virtual ones included) and the series that lists them with their times
!> (particles.pvd). The arrays are raw binary in the appended section, each
!> after a UInt64 byte count, in the machine's byte order (declared in the
!> header). Point data: velocity (3 components, z = 0), density, pressure,
!> u_exact (the exact solution at a fluid particle's y, the wall's speed for
!> a virtual particle; left out for a scene with no exact solution, given
!> as an empty array) and kind (0 fluid, 1 bottom wall, 2 top wall, 3 body).
module sph_vtk
  use sph_kinds, only: dp
  use sph_files, only: output_file_t, open_output, write_bytes, write_values, close_output
  use sph_text, only: int_text, long_text, number_json
  implicit none
  private
  public :: write_vtu, write_pvd, vtu_name

contains

  !> particles_0007.vtu for snapshot 7 (0 is the initial state).
  function vtu_name(number) result(name)
    integer, intent(in) :: number
    character(len=:), allocatable :: name
    character(len=32) :: buffer
    write (buffer, '(a, i4.4, a)') 'particles_', number, '.vtu'
    name = trim(buffer)
  end function vtu_name

  subroutine write_vtu(path, t, x, y, u, v, rho, p, u_exact, kind, ok, message)
    character(len=*), intent(in) :: path
    real(dp), intent(in) :: t
    real(dp), intent(in) :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, intent(in) :: kind(:)
    logical, intent(out) :: ok
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: file
    character(len=*), parameter :: nl = achar(10)
    character(len=:), allocatable :: head
    integer(8) :: n, offset, sizes(9)
    integer(8) :: k
    integer :: a
    real(dp), allocatable :: triples(:)

    n = size(x)
    ! Bytes of each array: velocity, density, pressure, u_exact, kind,
    ! points, connectivity, offsets, types.
    sizes = [24 * n, 8 * n, 8 * n, 8 * n, 4 * n, 24 * n, 8 * n, 8 * n, n]
    offset = 0
    head = '<?xml version="1.0"?>' // nl &
      // '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="' // byte_order() &
      // '" header_type="UInt64">' // nl // ' <UnstructuredGrid>' // nl &
      // '  <FieldData>' // nl &
      // '   <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">' &
      // number_json(t) // '</DataArray>' // nl // '  </FieldData>' // nl &
      // '  <Piece NumberOfPoints="' // long_text(n) // '" NumberOfCells="' &
      // long_text(n) // '">' // nl &
      // '   <PointData Scalars="density" Vectors="velocity">' // nl &
      // array('Float64', 'velocity', 3, 1) // array('Float64', 'density', 1, 2) &
      // array('Float64', 'pressure', 1, 3) // exact_array() &
      // array('Int32', 'kind', 1, 5) // '   </PointData>' // nl &
      // '   <Points>' // nl // array('Float64', 'Points', 3, 6) // '   </Points>' // nl &
      // '   <Cells>' // nl // array('Int64', 'connectivity', 1, 7) &
      // array('Int64', 'offsets', 1, 8) // array('UInt8', 'types', 1, 9) &
      // '   </Cells>' // nl // '  </Piece>' // nl // ' </UnstructuredGrid>' // nl &
      // ' <AppendedData encoding="raw">' // nl // '  _'
    call open_output(file, path, .true.)
    call write_bytes(file, head)
    allocate (triples(3 * n))
    do a = 1, int(n)
      triples(3 * a - 2) = u(a); triples(3 * a - 1) = v(a); triples(3 * a) = 0
    end do
    call write_values(file, [sizes(1)]); call write_values(file, triples)
    call write_values(file, [sizes(2)]); call write_values(file, rho)
    call write_values(file, [sizes(3)]); call write_values(file, p)
    if (size(u_exact) > 0) then
      call write_values(file, [sizes(4)]); call write_values(file, u_exact)
    end if
    call write_values(file, [sizes(5)]); call write_values(file, int(kind, 4))
    do a = 1, int(n)
      triples(3 * a - 2) = x(a); triples(3 * a - 1) = y(a); triples(3 * a) = 0
    end do
    call write_values(file, [sizes(6)]); call write_values(file, triples)
    call write_values(file, [sizes(7)]); call write_values(file, [(k - 1, k = 1, n)])
    call write_values(file, [sizes(8)]); call write_values(file, [(k, k = 1, n)])
    call write_values(file, [sizes(9)])
    call write_values(file, [(1_1, k = 1, n)])   ! VTK_VERTEX
    call write_bytes(file, nl // ' </AppendedData>' // nl // '</VTKFile>' // nl)
    call close_output(file, ok, message)

  contains

    !> u_exact's element, or nothing without an exact solution.
    function exact_array() result(element)
      character(len=:), allocatable :: element
      element = ''
      if (size(u_exact) > 0) element = array('Float64', 'u_exact', 1, 4)
    end function exact_array

    !> The DataArray element of array k; its data start after those before it.
    function array(type, name, components, k) result(element)
      character(len=*), intent(in) :: type, name
      integer, intent(in) :: components, k
      character(len=:), allocatable :: element
      element = '    <DataArray type="' // type // '" Name="' // name // '"'
      if (components > 1) element = element // ' NumberOfComponents="' &
        // int_text(components) // '"'
      element = element // ' format="appended" offset="' // long_text(offset) // '"/>' // nl
      offset = offset + 8 + sizes(k)
    end function array

  end subroutine write_vtu

  !> The series: every snapshot file with its time, for ParaView.
  subroutine write_pvd(path, times, names, ok, message)
    character(len=*), intent(in) :: path
    real(dp), intent(in) :: times(:)
    character(len=*), intent(in) :: names(:)
    logical, intent(out) :: ok
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: file
    character(len=*), parameter :: nl = achar(10)
    character(len=:), allocatable :: text
    integer :: k

    text = '<?xml version="1.0"?>' // nl // '<VTKFile type="Collection" version="0.1"' &
      // ' byte_order="' // byte_order() // '">' // nl // ' <Collection>' // nl
    do k = 1, size(times)
      text = text // '  <DataSet timestep="' // number_json(times(k)) &
        // '" group="" part="0" file="' // trim(names(k)) // '"/>' // nl
    end do
    text = text // ' </Collection>' // nl // '</VTKFile>' // nl
    call open_output(file, path, .true.)
    call write_bytes(file, text)
    call close_output(file, ok, message)
  end subroutine write_pvd

  !> The byte order the arrays are written in (this machine's).
  function byte_order() result(order)
    character(len=:), allocatable :: order
    integer(4), parameter :: one = 1
    character(len=4) :: bytes
    bytes = transfer(one, bytes)
    if (iachar(bytes(1:1)) == 1) then
      order = 'LittleEndian'
    else
      order = 'BigEndian'
    end if
  end function byte_order

end module sph_vtk
