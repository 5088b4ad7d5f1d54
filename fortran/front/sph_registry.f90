!> What the f2py boundary keeps between calls, and only that: the runs in
!> progress, by handle, and the text of the last reply. (f2py cannot wrap a
!> module that holds derived types, so this lives apart from sph_api.)
module sph_registry
  use sph_run, only: run_t
  implicit none
  private
  public :: run_slot_t, slots, new_slot, free_slot, valid_handle, reply, set_reply

  type :: run_slot_t
    type(run_t), allocatable :: run
  end type run_slot_t

  type(run_slot_t), allocatable, target :: slots(:)
  !> The text of the last call that answers with text (JSON or a message).
  character(len=:), allocatable :: reply

contains

  !> A free slot (its run allocated, not yet started) and its handle.
  integer function new_slot() result(handle)
    type(run_slot_t), allocatable :: grown(:)
    integer :: k
    if (.not. allocated(slots)) allocate (slots(4))
    do k = 1, size(slots)
      if (.not. allocated(slots(k)%run)) then
        handle = k
        allocate (slots(k)%run)
        return
      end if
    end do
    allocate (grown(2 * size(slots)))
    do k = 1, size(slots)
      call move_alloc(slots(k)%run, grown(k)%run)
    end do
    handle = size(slots) + 1
    call move_alloc(grown, slots)
    allocate (slots(handle)%run)
  end function new_slot

  subroutine free_slot(handle)
    integer, intent(in) :: handle
    if (valid_handle(handle)) deallocate (slots(handle)%run)
  end subroutine free_slot

  logical function valid_handle(handle)
    integer, intent(in) :: handle
    valid_handle = .false.
    if (.not. allocated(slots)) return
    if (handle < 1 .or. handle > size(slots)) return
    valid_handle = allocated(slots(handle)%run)
  end function valid_handle

  !> Keeps `text` as the reply; returns its length in bytes.
  integer function set_reply(text) result(n)
    character(len=*), intent(in) :: text
    reply = text
    n = len(reply)
  end function set_reply

end module sph_registry
