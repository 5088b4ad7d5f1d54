!> The files of a run, written through the one writer of each format
!> (sph_output, sph_vtk, sph_checkpoint): the folder made and cleared of
!> what an earlier run left, the record a restart continues, each
!> snapshot's rows and VTK file, the rows of the force history, checkpoints,
!> the summary, and the files of a blow-up. Every file goes through sph_files (temporary name, checked
!> writes, rename).
module sph_run_files
  use sph_kinds, only: dp
  use sph_case, only: case_text
  use sph_output, only: profile_header_of, force_header, force_row, write_profile_rows, &
    write_state_file, write_text_file, summary_json, diagnosis_json, run_summary_t
  use sph_vtk, only: write_vtu, write_pvd, vtu_name
  use sph_checkpoint, only: checkpoint_t, write_checkpoint
  use sph_files, only: output_file_t, open_output, write_line, close_output, &
    discard_output, make_folders, remove_file, file_exists, copy_lines, folder_of, same_path
  use sph_run_state, only: run_t, add_warning, output_particles, clock, seconds_since
  use sph_provenance, only: provenance_json
  use sph_build_info, only: build_version
  use sph_text, only: number_text
  use sph_refusals, only: refused_output
  use sph_reduction, only: output_count
  implicit none
  private
  public :: prepare_folder, continue_record, write_snapshot_files, write_series_file, &
    save_checkpoint, write_files, write_blow_up_files, write_force_rows, steps_per_second

  !> The figures the Python front end draws (python/sphchannel/plots.py),
  !> as <name>.png: a run removes those of an earlier run of its folder.
  character(len=*), parameter :: figure_names(5) = [character(len=9) :: 'profiles', &
    'errors', 'history', 'particles', 'forces']

contains

  !> Makes the folder and removes what an earlier run left that this one
  !> would not replace (it would mislead): its stale temporary files, its
  !> figures (the Python front end draws them again from the whole record),
  !> its blow-up files and, but for a restart into its own folder, its
  !> checkpoint and series. Opens profiles.csv, or probes that the folder
  !> can be written.
  subroutine prepare_folder(run, restart, kept_series, status, message)
    type(run_t), intent(inout) :: run
    logical, intent(in) :: restart
    integer, intent(in) :: kept_series   !< the VTK files the checkpoint's run wrote
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=*), parameter :: run_files(7) = [character(len=19) :: 'profiles.csv', &
      'summary.json', 'checkpoint.sphc', 'particles.pvd', 'diagnosis.json', &
      'last_good_state.csv', 'forces.csv']
    type(output_file_t) :: probe
    integer :: k, n_kept
    logical :: ok, own_folder

    call make_folders(run%out_dir, status, message)
    if (status /= 0) return
    do k = 1, size(run_files)
      call remove_file(run%out_dir // '/' // trim(run_files(k)) // '.part')
    end do
    do k = 1, size(figure_names)
      call remove_file(run%out_dir // '/' // trim(figure_names(k)) // '.png')
      call remove_file(run%out_dir // '/' // trim(figure_names(k)) // '.part.png')
    end do
    call remove_file(run%out_dir // '/diagnosis.json')
    call remove_file(run%out_dir // '/last_good_state.csv')
    own_folder = restart .and. same_path(folder_of(run%restarted_from), run%out_dir)
    ! A restart into the checkpoint's folder keeps profiles.csv until its
    ! own replaces it (continue_record copies from it).
    if (.not. (own_folder .and. run%case%write_profiles)) &
      call remove_file(run%out_dir // '/profiles.csv')
    if (.not. own_folder) call remove_file(run%out_dir // '/forces.csv')
    n_kept = 0
    if (own_folder) then
      n_kept = kept_series
    else
      call remove_file(run%out_dir // '/checkpoint.sphc')
      call remove_file(run%out_dir // '/particles.pvd')
    end if
    ! Series files of an earlier run beyond those a restart continues.
    k = n_kept
    do while (file_exists(run%out_dir // '/' // vtu_name(k)) &
        .or. file_exists(run%out_dir // '/' // vtu_name(k) // '.part'))
      call remove_file(run%out_dir // '/' // vtu_name(k))
      call remove_file(run%out_dir // '/' // vtu_name(k) // '.part')
      k = k + 1
    end do
    if (run%case%write_profiles) then
      call open_output(run%profiles, run%out_dir // '/profiles.csv', .false.)
      ok = run%profiles%ok
      message = run%profiles%message
    else
      call open_output(probe, run%out_dir // '/summary.json', .false.)
      ok = probe%ok
      message = probe%message
      call discard_output(probe)
    end if
    if (ok) then
      call open_output(run%forces, run%out_dir // '/forces.csv', .false.)
      ok = run%forces%ok
      message = run%forces%message
    end if
    status = merge(0, refused_output, ok)
    if (ok) message = ''
  end subroutine prepare_folder

  !> A restart's files begin with the record of the run before it, from
  !> the checkpoint's folder: the first rows of its profiles.csv (one a
  !> fluid particle for each snapshot the checkpoint holds) and, into
  !> another folder, its VTK files. What is missing there is said in a
  !> warning (the summary keeps it), and the record starts at the restart.
  subroutine continue_record(run, earlier, status, message)
    type(run_t), intent(inout) :: run
    character(len=*), intent(in) :: earlier   !< the checkpoint's folder
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(output_file_t) :: copy
    integer(8) :: wanted, copied
    integer :: k
    logical :: same_folder, missing, ok

    status = 0
    message = ''
    same_folder = same_path(earlier, run%out_dir)
    missing = .false.
    if (run%case%write_profiles) then
      ! The header, and each snapshot's rows: its fluid particles.
      wanted = 1 + sum(int(run%records(:run%n_done)%fluid_particles, 8))
      call copy_lines(earlier // '/profiles.csv', run%profiles, wanted, copied)
      if (copied /= wanted) then
        missing = run%n_done > 0
        call discard_output(run%profiles)
        call open_output(run%profiles, run%out_dir // '/profiles.csv', .false.)
        call write_line(run%profiles, profile_header_of(run%case%exact_known))
      end if
      if (.not. run%profiles%ok) then
        status = refused_output
        message = run%profiles%message
        return
      end if
    end if
    ! The header and the rows of forces.csv up to the checkpoint.
    wanted = 1 + run%force_rows
    call copy_lines(earlier // '/forces.csv', run%forces, wanted, copied)
    if (copied /= wanted) then
      missing = .true.
      call discard_output(run%forces)
      call open_output(run%forces, run%out_dir // '/forces.csv', .false.)
      call write_line(run%forces, force_header(run%state%solids))
      run%force_rows = 0
    end if
    if (.not. run%forces%ok) then
      status = refused_output
      message = run%forces%message
      return
    end if
    do k = 1, size(run%series_times)
      if (.not. same_folder .and. file_exists(earlier // '/' // vtu_name(k - 1))) then
        call open_output(copy, run%out_dir // '/' // vtu_name(k - 1), .true.)
        call copy_lines(earlier // '/' // vtu_name(k - 1), copy, -1_8, copied)
        call close_output(copy, ok, message)
        if (.not. ok) then
          status = refused_output
          return
        end if
      end if
      missing = missing .or. (run%case%write_vtk .and. &
        .not. file_exists(run%out_dir // '/' // vtu_name(k - 1)))
    end do
    run%series_listed = [(file_exists(run%out_dir // '/' // vtu_name(k - 1)), &
      k = 1, size(run%series_times))]
    if (missing) call add_warning(run, 'warning: the files of the run before t = ' &
      // number_text(run%state%step * run%case%dt_used) // ' s are not all in ' // earlier &
      // ' (profiles.csv, forces.csv, particles_NNNN.vtu): this record starts at the restart')
    if (size(run%series_times) > 0 .and. run%case%write_vtk) &
      call write_series_list(run, status, message)
  end subroutine continue_record

  !> The next particles_NNNN.vtu of the series (every particle as it is
  !> now) and particles.pvd listing the series.
  subroutine write_series_file(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable :: kind(:)
    integer :: n
    real(dp) :: t
    logical :: ok

    t = run%state%step * run%case%dt_used
    call output_particles(run, .false., x, y, u, v, rho, p, kind, u_exact)
    n = size(run%series_times)
    call write_vtu(run%out_dir // '/' // vtu_name(n), t, x, y, u, v, rho, p, u_exact, kind, &
      ok, message)
    status = merge(0, refused_output, ok)
    if (.not. ok) return
    run%series_times = [run%series_times, t]
    run%series_listed = [run%series_listed, .true.]
    call write_series_list(run, status, message)
  end subroutine write_series_file

  !> A snapshot's files: its rows of profiles.csv and its VTK file.
  subroutine write_snapshot_files(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable :: kind(:)
    integer(8) :: t0

    status = 0
    message = ''
    t0 = clock()
    associate (c => run%case)
      if (c%write_profiles) then
        call output_particles(run, .true., x, y, u, v, rho, p, kind, u_exact)
        call write_profile_rows(run%profiles, run%state%step * c%dt_used, x, y, u, v, rho, &
          p, u_exact)
        if (.not. run%profiles%ok) then
          status = refused_output
          message = run%profiles%message
        end if
      end if
      if (status == 0 .and. c%write_vtk) call write_series_file(run, status, message)
    end associate
    run%write_seconds = run%write_seconds + seconds_since(t0)
  end subroutine write_snapshot_files

  !> After a blow-up (the state is the last good one): last_good_state.csv,
  !> diagnosis.json, the snapshots taken so far and the summary.
  subroutine write_blow_up_files(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    real(dp), allocatable :: x(:), y(:), u(:), v(:), rho(:), p(:), u_exact(:)
    integer, allocatable :: kind(:)
    logical :: ok
    integer(8) :: t0

    t0 = clock()
    call output_particles(run, .true., x, y, u, v, rho, p, kind, u_exact)
    call write_state_file(run%out_dir // '/last_good_state.csv', &
      run%state%step * run%case%dt_used, x, y, u, v, rho, p, ok, message)
    if (ok) call write_text_file(run%out_dir // '/diagnosis.json', &
      diagnosis_json(run%diagnosis), ok, message)
    run%write_seconds = run%write_seconds + seconds_since(t0)
    status = merge(0, refused_output, ok)
    if (ok) call write_files(run, status, message)
  end subroutine write_blow_up_files

  !> particles.pvd: the files of the series that are in the folder.
  subroutine write_series_list(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    character(len=32), allocatable :: names(:)
    integer :: k
    logical :: ok
    names = [character(len=32) :: (vtu_name(k - 1), k = 1, size(run%series_times))]
    names = pack(names, run%series_listed)
    call write_pvd(run%out_dir // '/particles.pvd', pack(run%series_times, &
      run%series_listed), names, ok, message)
    status = merge(0, refused_output, ok)
  end subroutine write_series_list

  subroutine save_checkpoint(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(checkpoint_t) :: checkpoint
    integer(8) :: t0
    logical :: ok

    t0 = clock()
    run%checkpoint = run%out_dir // '/checkpoint.sphc'
    checkpoint%text = case_text(run%case)
    checkpoint%source = run%case%source
    checkpoint%state = run%state
    checkpoint%u_last = run%u_last
    checkpoint%v_last = run%v_last
    checkpoint%series_times = run%series_times
    checkpoint%records = run%records(:run%n_done)
    checkpoint%warnings = run%warnings
    checkpoint%watch = run%work%watch
    checkpoint%mach_warned = run%work%mach_warned
    call write_force_rows(run, status, message)
    if (status /= 0) return
    checkpoint%forces = run%work%forces
    checkpoint%torques = run%work%torques
    checkpoint%force_rows = run%force_rows
    call write_checkpoint(run%checkpoint, build_version, checkpoint, ok, message)
    run%write_seconds = run%write_seconds + seconds_since(t0)
    status = merge(0, refused_output, ok)
  end subroutine save_checkpoint

  !> profiles.csv (kept if any snapshot was taken) and summary.json.
  subroutine write_files(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    type(run_summary_t) :: summary
    integer(8) :: t0
    logical :: ok

    call write_force_rows(run, status, message)
    t0 = clock()
    ok = status == 0
    if (ok) message = ''
    if (run%case%write_profiles) then
      if (run%n_done > 0 .and. ok) then
        call close_output(run%profiles, ok, message)
      else
        call discard_output(run%profiles)
      end if
    end if
    if (ok) call close_output(run%forces, ok, message)
    ! Member by member: gfortran garbles deferred-length texts in a
    ! structure constructor.
    summary%front_end = run%front_end
    summary%outcome = run%outcome
    summary%signal = run%signal
    summary%steps = run%state%step
    summary%packing = run%state%packing
    summary%particles = output_count(run%case, run%state, .false.)
    summary%stepped_particles = size(run%state%x)
    summary%start_step = run%start_step
    summary%threads = run%threads
    summary%neighbour_builds = run%work%list%builds
    summary%wall_seconds = run%wall_seconds
    summary%write_seconds = run%write_seconds
    summary%particle_steps_per_second = steps_per_second(run)
    summary%restarted_from = run%restarted_from
    summary%checkpoint = run%checkpoint
    summary%warnings = run%warnings
    summary%watch = run%work%watch
    if (ok) call write_text_file(run%out_dir // '/summary.json', summary_json(run%case, &
      summary, run%records(:run%n_done), provenance_json()), ok, message)
    run%write_seconds = run%write_seconds + seconds_since(t0)
    status = merge(0, refused_output, ok)
  end subroutine write_files

  !> The rows of the force history the stepping recorded since the last
  !> call, into forces.csv.
  subroutine write_force_rows(run, status, message)
    type(run_t), intent(inout) :: run
    integer, intent(out) :: status
    character(len=:), allocatable, intent(out) :: message
    integer :: k
    integer(8) :: t0
    status = 0
    message = ''
    if (.not. run%files) then
      run%work%n_force_rows = 0
      return
    end if
    t0 = clock()
    do k = 1, run%work%n_force_rows
      call write_line(run%forces, force_row(run%state%solids, run%case%dt_used, &
        run%work%force_rows(:, k)))
    end do
    run%force_rows = run%force_rows + run%work%n_force_rows
    run%work%n_force_rows = 0
    if (.not. run%forces%ok) then
      status = refused_output
      message = run%forces%message
    end if
    run%write_seconds = run%write_seconds + seconds_since(t0)
  end subroutine write_force_rows

  !> Particle-steps per second of this run (0 before its first step).
  real(dp) function steps_per_second(run) result(rate)
    type(run_t), intent(in) :: run
    rate = 0
    if (run%state%step > run%start_step) rate = real(run%state%step - run%start_step, dp) &
      * size(run%state%x) / max(run%wall_seconds, 1.0e-9_dp)
  end function steps_per_second

end module sph_run_files
