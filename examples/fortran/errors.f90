! The Fortran module's errors, each within its call's timeout: a server that is not there, a
! NaN in a sample, a wrong array size, a server that vanishes mid-run. Run by the SDK tests
! (client-sdk/tests/test_native.py), which kill the server when this prints "READY".
!
!   errors --server URL --absent URL --scene FILE
program errors
   use, intrinsic :: iso_c_binding
   use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
   use surfzone
   implicit none

   real(c_double), parameter :: timeout = 5d0
   character(len=512) :: server, absent, scene, arg, val
   character(:), allocatable :: xml
   type(c_ptr) :: p
   type(sz_constants) :: c
   type(sz_zone) :: z
   integer(c_int32_t) :: rc
   integer(c_int64_t) :: nv
   integer :: n, failures, unit, size_bytes
   real(c_double) :: t0
   real(c_double), allocatable :: eta(:), u(:), w(:)
   character(len=16) :: line

   failures = 0
   do n = 1, command_argument_count() - 1, 2
      call get_command_argument(n, arg)
      call get_command_argument(n + 1, val)
      select case (trim(arg))
      case ("--server"); server = val
      case ("--absent"); absent = val
      case ("--scene"); scene = val
      end select
   end do
   open (newunit=unit, file=trim(scene), access='stream', form='unformatted', status='old')
   inquire (unit=unit, size=size_bytes)
   allocate (character(size_bytes) :: xml)
   read (unit) xml
   close (unit)

   p = sz_participant_new()
   t0 = now()
   call expect("absent server", sz_connect(p, trim(absent), timeout), SZ_ERR_CONNECT, "cannot connect")
   call expect("a CA with an http:// URL", sz_connect_secure(p, trim(server), timeout, "ca.pem", ""), &
      SZ_ERR_CONNECT, "must be https://")
   call sz_participant_free(p)

   p = sz_participant_new()
   if (sz_connect(p, trim(server), timeout) /= SZ_OK) call die("connect")
   if (sz_open_session(p, xml, "errors-fortran", 30d0) /= SZ_OK) call die("open")
   if (sz_server_constants(p, c) /= SZ_OK) call die("constants")
   if (sz_handshake(p, c, 0.01d0, 5_c_int64_t, 50_c_int64_t) /= SZ_OK) call die("handshake")
   if (sz_zone_info(p, 0_c_int64_t, z) /= SZ_OK) call die("zone")
   nv = z%n_velocity_xi*z%n_section*z%n_z
   allocate (eta(z%n_eta), u(nv), w(nv))
   eta = 0; u = 0; w = 0

   t0 = now()
   u(4) = ieee_value(u(4), ieee_quiet_nan)
   rc = two_samples(0_c_int64_t, 5_c_int64_t, u)
   if (rc == SZ_OK) rc = sz_advance(p)
   call expect("NaN in a sample", rc, SZ_ERR_REFUSED, "NaN is not a finite number")
   u = 0

   t0 = now()
   rc = two_samples(0_c_int64_t, 5_c_int64_t, u(1:nv - 1))
   if (rc == SZ_OK) rc = sz_advance(p)
   call expect("wrong array size", rc, SZ_ERR_REFUSED, "the layout has")

   rc = two_samples(0_c_int64_t, 5_c_int64_t, u)
   if (rc == SZ_OK) rc = sz_advance(p)
   if (rc /= SZ_OK) call die("a good window")
   write (*, '(a)') "READY"
   flush (6)
   read (*, '(a)') line
   t0 = now()
   rc = two_samples(5_c_int64_t, 10_c_int64_t, u)
   if (rc == SZ_OK) rc = sz_advance(p)
   call expect("vanished server", rc, -1, "")
   call sz_participant_free(p)
   write (*, '(i0,a)') failures, " failed"
   if (failures > 0) stop 1

contains

   real(c_double) function now()
      integer(8) :: count, rate
      call system_clock(count, rate)
      now = real(count, c_double)/real(rate, c_double)
   end function

   integer(c_int32_t) function two_samples(ta, tb, uu) result(r)
      integer(c_int64_t), intent(in) :: ta, tb
      real(c_double), intent(in) :: uu(:)
      r = sz_write_sample(p, z%zone, ta, eta, uu, w)
      if (r == SZ_OK) r = sz_write_sample(p, z%zone, tb, eta, uu, w)
   end function

   !> Whether a call failed with `want` (any error when want < 0) and a message holding `text`,
   !> within the timeout.
   subroutine expect(name, code, want, text)
      character(*), intent(in) :: name, text
      integer(c_int32_t), intent(in) :: code
      integer, intent(in) :: want
      character(:), allocatable :: msg
      real(c_double) :: dt
      logical :: ok
      dt = now() - t0
      msg = sz_last_error(p)
      ok = code /= SZ_OK .and. (want < 0 .or. code == want) .and. index(msg, text) > 0 .and. dt < timeout + 1
      if (ok) then
         write (*, '(a,i0,a,f5.2,a)') "ok "//name//": code ", code, " ("//sz_last_code(p)//") after ", dt, " s: "//msg
      else
         write (*, '(a,i0,a,f5.2,a)') "FAILED "//name//": code ", code, " ("//sz_last_code(p)//") after ", dt, " s: "//msg
         failures = failures + 1
      end if
   end subroutine

   subroutine die(what)
      character(*), intent(in) :: what
      write (0, '(a)') "errors: "//what//": "//sz_last_error(p)
      stop 1
   end subroutine

end program errors
