! A linear-wave model coupled to a surfzone SPH box, in Fortran: the smallest real peer.
!
! Airy's regular wave (linear potential flow) on the server's depth, ramped in over the first
! period, with Wheeler stretching above the still level and the return current that carries the
! wave's mass flux back. Each coupling window it fills the coupled zone's grid (eta at eta_xi;
! u, w at every (velocity_xi, section, z)) at every tick, advances SPH and keeps SPH's gauges;
! at the end it prints, as JSON, the wave height each gauge saw over the last period.
!
!   make -C examples/fortran
!   surfzone serve --data srv &
!   examples/fortran/airy_peer --scene examples/scenes/coupled_box.xml --periods 4
program airy_peer
   use, intrinsic :: iso_c_binding
   use surfzone
   implicit none

   real(c_double), parameter :: pi = acos(-1d0)
   character(len=512) :: server, scene, zenoh, arg, val
   character(:), allocatable :: xml
   real(c_double) :: height, period, periods, window, timeout, tick, omega, k, a, time, zrel, x
   integer(c_int64_t) :: end_tick, t0, t1, t, i, j, s, m, nv, substeps
   integer :: n, g, ng, nargs
   type(c_ptr) :: p
   type(sz_constants) :: c
   type(sz_zone) :: z
   type(sz_output) :: o
   type(sz_session_state) :: st
   real(c_double), allocatable :: eta_xi(:), vel_xi(:), zz(:), eta(:), u(:), w(:)
   character(len=64) :: names(16)
   real(c_double) :: lo(16), hi(16), v, fb_eta(2), fb_u(2), fb_w(2)

   server = "http://127.0.0.1:50051"; scene = ""; zenoh = ""
   height = 0.05d0; period = 1.3d0; periods = 4d0; window = 0.05d0; timeout = 120d0; substeps = 5
   nargs = command_argument_count()
   n = 1
   do while (n < nargs)
      call get_command_argument(n, arg)
      call get_command_argument(n + 1, val)
      select case (trim(arg))
      case ("--server"); server = val
      case ("--scene"); scene = val
      case ("--zenoh"); zenoh = val
      case ("--height"); read (val, *) height
      case ("--period"); read (val, *) period
      case ("--periods"); read (val, *) periods
      case default
         write (0, '(a)') "airy_peer: unknown argument "//trim(arg)
         stop 2
      end select
      n = n + 2
   end do
   if (len_trim(scene) == 0) then
      write (0, '(a)') "usage: airy_peer --scene FILE [--server URL] [--zenoh ENDPOINT] [--periods N]"
      stop 2
   end if
   call read_text(trim(scene), xml)

   p = sz_participant_new()
   if (len_trim(zenoh) > 0) then
      call check(sz_connect_zenoh(p, trim(server), trim(zenoh), timeout), "connect")
   else
      call check(sz_connect(p, trim(server), timeout), "connect")
   end if
   call check(sz_open_session(p, xml, "airy-peer-fortran", timeout), "open session")
   call check(sz_server_constants(p, c), "constants")
   tick = window/substeps
   end_tick = nint(periods*period/tick, c_int64_t)
   ! SPH reports its surface back at 0.5 m and 1.0 m into the box (the zone's plane at 0).
   call check(sz_set_feedback(p, 0, [0.5d0, 1.0d0]), "feedback points")
   call check(sz_handshake(p, c, tick, substeps, end_tick), "handshake")

   omega = 2*pi/period
   k = wavenumber(omega, c%depth, c%g)
   call check(sz_zone_info(p, 0_c_int64_t, z), "zone")
   allocate (eta_xi(z%n_eta), vel_xi(z%n_velocity_xi), zz(z%n_z), eta(z%n_eta))
   nv = z%n_velocity_xi*z%n_section*z%n_z
   allocate (u(nv), w(nv))
   call check(sz_zone_grid(p, 0_c_int64_t, SZ_GRID_ETA_XI, eta_xi), "grid")
   call check(sz_zone_grid(p, 0_c_int64_t, SZ_GRID_VELOCITY_XI, vel_xi), "grid")
   call check(sz_zone_grid(p, 0_c_int64_t, SZ_GRID_Z, zz), "grid")

   lo = huge(1d0); hi = -huge(1d0); ng = 0
   do while (sz_is_coupling_ongoing(p))
      call check(sz_window_span(p, t0, t1), "window span")
      do t = t0, t1
         time = t*tick
         a = amplitude(time)
         do i = 1, z%n_eta
            eta(i) = a*cos(k*(z%origin(1) + z%normal(1)*eta_xi(i)) - omega*time)
         end do
         do j = 1, z%n_velocity_xi
            x = z%origin(1) + z%normal(1)*vel_xi(j)
            do s = 1, z%n_section
               do m = 1, z%n_z
                  i = ((j - 1)*z%n_section + (s - 1))*z%n_z + m
                  zrel = zz(m) - c%swl
                  call velocity(x, zrel, time, u(i), w(i))
                  u(i) = u(i)*z%normal(1)
               end do
            end do
         end do
         if (z%takes_w /= 0) then
            call check(sz_write_sample(p, z%zone, t, eta, u, w), "write sample")
         else
            call check(sz_write_sample(p, z%zone, t, eta, u), "write sample")
         end if
      end do
      call check(sz_advance(p), "advance")
      call check(sz_output_info(p, o), "output")
      ng = min(int(sz_gauge_count(p)), 16)
      do g = 1, ng
         names(g) = sz_gauge_name(p, int(g - 1, c_int64_t))
         call check(sz_gauge_value(p, trim(names(g)), v), "gauge")
         if (o%end_tick*tick > end_tick*tick - period + 1d-9) then
            lo(g) = min(lo(g), v); hi(g) = max(hi(g), v)
         end if
      end do
   end do
   call check(sz_feedback(p, z%zone, fb_eta, fb_u, fb_w), "feedback")   ! at the last window's end
   call check(sz_finalize(p, st), "finalize")
   call sz_participant_free(p)

   write (*, '(a)') "{"
   if (len_trim(zenoh) > 0) then
      write (*, '(a)') '  "transport": "zenoh",'
   else
      write (*, '(a)') '  "transport": "grpc",'
   end if
   write (*, '(a,i0,a)') '  "windows": ', st%windows_done, ','
   write (*, '(a,i0,a)') '  "sph_steps": ', st%sph_steps, ','
   write (*, '(a,es23.15e3,a)') '  "height_m": ', height, ','
   write (*, '(a,es23.15e3,a)') '  "depth_m": ', c%depth, ','
   write (*, '(a)', advance='no') '  "sph_height_last_period_m": {'
   do g = 1, ng
      if (g > 1) write (*, '(a)', advance='no') ', '
      write (*, '(a,a,a,es23.15e3)', advance='no') '"', trim(names(g)), '": ', hi(g) - lo(g)
   end do
   write (*, '(a)') "},"
   write (*, '(a,i0,a,2(es23.15e3,a),2(es23.15e3,a))') '  "sph_feedback_last": {"', z%zone, &
      '": {"xi_m": [0.5, 1.0], "eta_m": [', fb_eta(1), ',', fb_eta(2), '], "u_surface_m_s": [', fb_u(1), ',', fb_u(2), ']}}'
   write (*, '(a)') "}"

contains

   real(c_double) function wavenumber(om, d, gr) result(kk)
      real(c_double), intent(in) :: om, d, gr
      real(c_double) :: th, step
      integer :: it
      kk = om*om/gr
      do it = 1, 50
         th = tanh(kk*d)
         step = (gr*kk*th - om*om)/(gr*th + gr*kk*d*(1 - th*th))
         kk = kk - step
         if (abs(step) < 1d-14*kk) exit
      end do
   end function

   real(c_double) function amplitude(tt) result(aa)
      real(c_double), intent(in) :: tt
      if (tt >= period) then
         aa = height/2
      else
         aa = height/2*0.5d0*(1 - cos(pi*tt/period))
      end if
   end function

   !> u, w at x and height zr above the still level (Wheeler stretching), less the return
   !> current.
   subroutine velocity(xx, zr, tt, uu, ww)
      real(c_double), intent(in) :: xx, zr, tt
      real(c_double), intent(out) :: uu, ww
      real(c_double) :: aa, ph, e, zs, d
      d = c%depth
      aa = amplitude(tt)
      ph = k*xx - omega*tt
      e = aa*cos(ph)
      zs = max(-d, min(0d0, d*(min(zr, e) - e)/(d + e)))
      uu = aa*omega*cosh(k*(zs + d))/sinh(k*d)*cos(ph) - c%g*aa*aa*k/(2*omega*d)
      ww = aa*omega*sinh(k*(zs + d))/sinh(k*d)*sin(ph)
   end subroutine

   subroutine check(code, what)
      integer(c_int32_t), intent(in) :: code
      character(*), intent(in) :: what
      if (code /= SZ_OK) then
         write (0, '(a,i0,a)') "airy_peer: "//what//": error ", code, " ("//sz_last_code(p)//"): "//sz_last_error(p)
         call sz_participant_free(p)
         stop 1
      end if
   end subroutine

   subroutine read_text(path, text)
      character(*), intent(in) :: path
      character(:), allocatable, intent(out) :: text
      integer :: unit, size_bytes, ios
      open (newunit=unit, file=path, access='stream', form='unformatted', status='old', iostat=ios)
      if (ios /= 0) then
         write (0, '(a)') "airy_peer: cannot read "//path
         stop 1
      end if
      inquire (unit=unit, size=size_bytes)
      allocate (character(size_bytes) :: text)
      read (unit) text
      close (unit)
   end subroutine

end program airy_peer
