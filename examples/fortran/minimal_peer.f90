! The minimal surfzone peer (docs/coupling-guide.md): a ramped Airy wave into a coupled box.
!
!   minimal_peer URL SCENE.xml PERIODS
program minimal_peer
   use, intrinsic :: iso_c_binding
   use surfzone
   implicit none
   real(c_double), parameter :: H = 0.05d0, T = 1.3d0, tick = 0.01d0, pi = acos(-1d0)
   character(len=512) :: url, scene, arg
   character(:), allocatable :: xml
   type(c_ptr) :: p
   type(sz_constants) :: c
   type(sz_zone) :: z
   type(sz_output) :: o
   type(sz_session_state) :: st
   real(c_double), allocatable :: eta_xi(:), xi(:), zz(:), eta(:), u(:), w(:)
   real(c_double) :: periods, om, d, k, th, x0, nx, tt, a, ph, zr, fa, back, m1, lo, hi
   integer(c_int64_t) :: t0, t1, tk, i, nv
   integer :: unit, n, it

   call get_command_argument(1, url)
   call get_command_argument(2, scene)
   call get_command_argument(3, arg)
   read (arg, *) periods
   open (newunit=unit, file=trim(scene), access='stream', form='unformatted', status='old')
   inquire (unit=unit, size=n)
   allocate (character(n) :: xml)
   read (unit) xml
   close (unit)

   p = sz_participant_new()
   call check(sz_connect(p, trim(url), 60d0))
   call check(sz_open_session(p, xml, "minimal-fortran", 60d0))
   call check(sz_server_constants(p, c))        ! the scene's g, rho0, depth, swl
   call check(sz_handshake(p, c, tick, 5_c_int64_t, nint(periods*T/tick, c_int64_t)))
   call check(sz_zone_info(p, 0_c_int64_t, z))  ! the first coupled zone's plane and grid sizes
   om = 2*pi/T; d = c%depth; k = om*om/c%g
   do it = 1, 50                                 ! the dispersion relation, by Newton
      th = tanh(k*d)
      k = k - (c%g*k*th - om*om)/(c%g*th + c%g*k*d*(1 - th*th))
   end do
   nv = z%n_velocity_xi*z%n_section*z%n_z
   allocate (eta_xi(z%n_eta), xi(z%n_velocity_xi), zz(z%n_z), eta(z%n_eta), u(nv), w(nv))
   call check(sz_zone_grid(p, 0_c_int64_t, SZ_GRID_ETA_XI, eta_xi))
   call check(sz_zone_grid(p, 0_c_int64_t, SZ_GRID_VELOCITY_XI, xi))
   call check(sz_zone_grid(p, 0_c_int64_t, SZ_GRID_Z, zz))
   x0 = z%origin(1); nx = z%normal(1); lo = huge(1d0); hi = -huge(1d0)

   do while (sz_is_coupling_ongoing(p))
      call check(sz_window_span(p, t0, t1))
      do tk = t0, t1                             ! every tick of the window, both ends included
         tt = tk*tick
         a = H/2*min(1d0, tt/T)                  ! ramped in over one period
         eta = a*cos(k*(x0 + nx*eta_xi) - om*tt)
         do i = 0, nv - 1                        ! index (i_xi*n_section + i_section)*n_z + i_z
            ph = k*(x0 + nx*xi(i/(z%n_section*z%n_z) + 1)) - om*tt
            zr = min(zz(mod(i, z%n_z) + 1) - c%swl, a*cos(ph))   ! up to the surface
            fa = a*om/sinh(k*d)
            back = c%g*a*a*k/(2*om*d)            ! the return current under the wave
            u(i + 1) = nx*(fa*cosh(k*(zr + d))*cos(ph) - back)
            w(i + 1) = fa*sinh(k*(zr + d))*sin(ph)
         end do
         if (z%takes_w /= 0) then
            call check(sz_write_sample(p, z%zone, tk, eta, u, w))
         else
            call check(sz_write_sample(p, z%zone, tk, eta, u))
         end if
      end do
      call check(sz_advance(p))                  ! SPH runs the window; gauges and feedback back
      call check(sz_output_info(p, o))
      call check(sz_gauge_value(p, "m1", m1))
      if (o%end_tick*tick > periods*T - T) then
         lo = min(lo, m1); hi = max(hi, m1)
      end if
   end do
   call check(sz_finalize(p, st))
   call sz_participant_free(p)
   write (*, '(a,f6.4,a,f6.4,a)') "m1 height over the last period: ", hi - lo, " m (the wave's: ", H, " m)"

contains
   subroutine check(rc)
      integer(c_int32_t), intent(in) :: rc
      if (rc /= SZ_OK) then
         write (0, '(a)') "surfzone: "//sz_last_error(p)//" ("//sz_last_code(p)//")"
         stop 1
      end if
   end subroutine
end program minimal_peer
