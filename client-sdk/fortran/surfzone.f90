! surfzone's Fortran 2008 module: `use surfzone` in a Fortran wave model to couple it to a
! surfzone SPH server. It binds the C ABI (client-sdk/c/include/surfzone.h, libsurfzone) with
! iso_c_binding; the wrappers take Fortran strings and arrays.
!
! Every call returns SZ_OK (0) or an error code (SZ_ERR_*) and leaves its message, the server's
! words when refused, in sz_last_error(p), and the gRPC status by name in sz_last_code(p).
! Calls that wait on the server are bounded by the timeout given to sz_connect.
!
!   p = sz_participant_new()
!   rc = sz_connect(p, "http://127.0.0.1:50051", 30d0)
!   rc = sz_open_session(p, scene_xml, "my-model", 60d0)
!   rc = sz_server_constants(p, c)
!   rc = sz_handshake(p, c, 0.01d0, 5_c_int64_t, 700_c_int64_t)
!   rc = sz_zone_info(p, 0_c_int64_t, z)
!   do while (sz_is_coupling_ongoing(p))
!      rc = sz_window_span(p, t0, t1)
!      do t = t0, t1
!         rc = sz_write_sample(p, z%zone, t, eta, u, w)
!      end do
!      rc = sz_advance(p)
!      rc = sz_gauge_value(p, "m1", value)
!   end do
!   rc = sz_finalize(p, state)
!   call sz_participant_free(p)
module surfzone
   use, intrinsic :: iso_c_binding
   implicit none
   private

   integer(c_int32_t), parameter, public :: SZ_OK = 0, SZ_ERR_CONNECT = 1, SZ_ERR_TIMEOUT = 2, &
      SZ_ERR_REFUSED = 3, SZ_ERR_PROTOCOL = 4, SZ_ERR_ARGUMENT = 5, SZ_ERR_INTERNAL = 6
   integer(c_int32_t), parameter, public :: SZ_GRID_ETA_XI = 0, SZ_GRID_VELOCITY_XI = 1, &
      SZ_GRID_SECTION = 2, SZ_GRID_Z = 3
   integer(c_int32_t), parameter, public :: SZ_DATUM_UNSPECIFIED = 0, SZ_DATUM_BED = 1, SZ_DATUM_SWL = 2

   !> The constants both peers must agree on (SI units).
   type, bind(c), public :: sz_constants
      real(c_double) :: g, rho0, depth, swl, x_offset
      integer(c_int32_t) :: datum
   end type

   !> A coupled zone: its id, plane and grid sizes; u and w have n_velocity_xi*n_section*n_z
   !> values, index (i_xi*n_section + i_section)*n_z + i_z (0-based).
   type, bind(c), public :: sz_zone
      integer(c_int32_t) :: zone, takes_eta, takes_w
      real(c_double) :: origin(3), normal(3)
      integer(c_int64_t) :: n_eta, n_velocity_xi, n_section, n_z
      real(c_double) :: absorbing_rate
   end type

   !> SPH's answer to the last window.
   type, bind(c), public :: sz_output
      integer(c_int64_t) :: window, start_tick, end_tick
      integer(c_int32_t) :: is_final, replayed
      integer(c_int64_t) :: sph_steps
      real(c_double) :: sph_seconds
   end type

   !> A session's state: status 1 open, 2 ready, 3 running, 4 finished, 5 failed, 6 closed.
   type, bind(c), public :: sz_session_state
      integer(c_int32_t) :: status
      integer(c_int64_t) :: windows_done, tick
      real(c_double) :: time_s
      integer(c_int64_t) :: sph_steps
   end type

   interface
      function sz_participant_new() bind(c, name="sz_participant_new") result(p)
         import :: c_ptr
         type(c_ptr) :: p
      end function
      subroutine sz_participant_free(p) bind(c, name="sz_participant_free")
         import :: c_ptr
         type(c_ptr), value :: p
      end subroutine
      function c_last_error(p) bind(c, name="sz_last_error") result(s)
         import :: c_ptr
         type(c_ptr), value :: p
         type(c_ptr) :: s
      end function
      function c_last_code(p) bind(c, name="sz_last_code") result(s)
         import :: c_ptr
         type(c_ptr), value :: p
         type(c_ptr) :: s
      end function
      function c_connect(p, url, t) bind(c, name="sz_connect") result(rc)
         import :: c_ptr, c_char, c_double, c_int32_t
         type(c_ptr), value :: p
         character(kind=c_char), intent(in) :: url(*)
         real(c_double), value :: t
         integer(c_int32_t) :: rc
      end function
      function c_connect_zenoh(p, url, endpoint, t) bind(c, name="sz_connect_zenoh") result(rc)
         import :: c_ptr, c_char, c_double, c_int32_t
         type(c_ptr), value :: p
         character(kind=c_char), intent(in) :: url(*), endpoint(*)
         real(c_double), value :: t
         integer(c_int32_t) :: rc
      end function
      function c_connect_secure(p, url, t, ca, token_file) bind(c, name="sz_connect_secure") result(rc)
         import :: c_ptr, c_char, c_double, c_int32_t
         type(c_ptr), value :: p
         character(kind=c_char), intent(in) :: url(*), ca(*), token_file(*)
         real(c_double), value :: t
         integer(c_int32_t) :: rc
      end function
      function c_open_session(p, xml, name, t) bind(c, name="sz_open_session") result(rc)
         import :: c_ptr, c_char, c_double, c_int32_t
         type(c_ptr), value :: p
         character(kind=c_char), intent(in) :: xml(*), name(*)
         real(c_double), value :: t
         integer(c_int32_t) :: rc
      end function
      function sz_server_constants(p, c) bind(c, name="sz_server_constants") result(rc)
         import :: c_ptr, c_int32_t, sz_constants
         type(c_ptr), value :: p
         type(sz_constants), intent(out) :: c
         integer(c_int32_t) :: rc
      end function
      function c_set_feedback(p, zone, xi, n) bind(c, name="sz_set_feedback") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t, c_double
         type(c_ptr), value :: p
         integer(c_int32_t), value :: zone
         real(c_double), intent(in) :: xi(*)
         integer(c_int64_t), value :: n
         integer(c_int32_t) :: rc
      end function
      function sz_handshake(p, c, tick_s, window_ticks, end_tick) bind(c, name="sz_handshake") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t, c_double, sz_constants
         type(c_ptr), value :: p
         type(sz_constants), intent(in) :: c
         real(c_double), value :: tick_s
         integer(c_int64_t), value :: window_ticks, end_tick
         integer(c_int32_t) :: rc
      end function
      function sz_zone_count(p) bind(c, name="sz_zone_count") result(n)
         import :: c_ptr, c_int64_t
         type(c_ptr), value :: p
         integer(c_int64_t) :: n
      end function
      function sz_zone_info(p, index, z) bind(c, name="sz_zone_info") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t, sz_zone
         type(c_ptr), value :: p
         integer(c_int64_t), value :: index
         type(sz_zone), intent(out) :: z
         integer(c_int32_t) :: rc
      end function
      function c_zone_grid(p, index, which, out, n) bind(c, name="sz_zone_grid") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t, c_double
         type(c_ptr), value :: p
         integer(c_int64_t), value :: index
         integer(c_int32_t), value :: which
         real(c_double), intent(out) :: out(*)
         integer(c_int64_t), value :: n
         integer(c_int32_t) :: rc
      end function
      function sz_window_span(p, t0, t1) bind(c, name="sz_window_span") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t
         type(c_ptr), value :: p
         integer(c_int64_t), intent(out) :: t0, t1
         integer(c_int32_t) :: rc
      end function
      function c_is_coupling_ongoing(p) bind(c, name="sz_is_coupling_ongoing") result(r)
         import :: c_ptr, c_int32_t
         type(c_ptr), value :: p
         integer(c_int32_t) :: r
      end function
      function c_write_sample(p, zone, tick, eta, n_eta, u, n_u, w, n_w) bind(c, name="sz_write_sample") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t, c_double
         type(c_ptr), value :: p
         integer(c_int32_t), value :: zone
         integer(c_int64_t), value :: tick, n_eta, n_u, n_w
         real(c_double), intent(in) :: eta(*), u(*), w(*)
         integer(c_int32_t) :: rc
      end function
      function sz_advance(p) bind(c, name="sz_advance") result(rc)
         import :: c_ptr, c_int32_t
         type(c_ptr), value :: p
         integer(c_int32_t) :: rc
      end function
      function sz_advance_checkpointed(p) bind(c, name="sz_advance_checkpointed") result(rc)
         import :: c_ptr, c_int32_t
         type(c_ptr), value :: p
         integer(c_int32_t) :: rc
      end function
      function sz_iterate(p) bind(c, name="sz_iterate") result(rc)
         import :: c_ptr, c_int32_t
         type(c_ptr), value :: p
         integer(c_int32_t) :: rc
      end function
      function sz_last_window_span(p, t0, t1) bind(c, name="sz_last_window_span") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t
         type(c_ptr), value :: p
         integer(c_int64_t), intent(out) :: t0, t1
         integer(c_int32_t) :: rc
      end function
      function sz_resend(p) bind(c, name="sz_resend") result(rc)
         import :: c_ptr, c_int32_t
         type(c_ptr), value :: p
         integer(c_int32_t) :: rc
      end function
      function sz_reconnect(p) bind(c, name="sz_reconnect") result(rc)
         import :: c_ptr, c_int32_t
         type(c_ptr), value :: p
         integer(c_int32_t) :: rc
      end function
      function sz_output_info(p, o) bind(c, name="sz_output_info") result(rc)
         import :: c_ptr, c_int32_t, sz_output
         type(c_ptr), value :: p
         type(sz_output), intent(out) :: o
         integer(c_int32_t) :: rc
      end function
      function sz_feedback_count(p, zone) bind(c, name="sz_feedback_count") result(n)
         import :: c_ptr, c_int32_t, c_int64_t
         type(c_ptr), value :: p
         integer(c_int32_t), value :: zone
         integer(c_int64_t) :: n
      end function
      function c_feedback(p, zone, eta, u, w, n) bind(c, name="sz_feedback") result(rc)
         import :: c_ptr, c_int32_t, c_int64_t, c_double
         type(c_ptr), value :: p
         integer(c_int32_t), value :: zone
         real(c_double), intent(out) :: eta(*), u(*), w(*)
         integer(c_int64_t), value :: n
         integer(c_int32_t) :: rc
      end function
      function sz_gauge_count(p) bind(c, name="sz_gauge_count") result(n)
         import :: c_ptr, c_int64_t
         type(c_ptr), value :: p
         integer(c_int64_t) :: n
      end function
      function c_gauge_name(p, i) bind(c, name="sz_gauge_name") result(s)
         import :: c_ptr, c_int64_t
         type(c_ptr), value :: p
         integer(c_int64_t), value :: i
         type(c_ptr) :: s
      end function
      function c_gauge_value(p, name, v) bind(c, name="sz_gauge_value") result(rc)
         import :: c_ptr, c_char, c_double, c_int32_t
         type(c_ptr), value :: p
         character(kind=c_char), intent(in) :: name(*)
         real(c_double), intent(out) :: v
         integer(c_int32_t) :: rc
      end function
      function sz_state(p, s) bind(c, name="sz_state") result(rc)
         import :: c_ptr, c_int32_t, sz_session_state
         type(c_ptr), value :: p
         type(sz_session_state), intent(out) :: s
         integer(c_int32_t) :: rc
      end function
      function sz_finalize(p, s) bind(c, name="sz_finalize") result(rc)
         import :: c_ptr, c_int32_t, sz_session_state
         type(c_ptr), value :: p
         type(sz_session_state), intent(out) :: s
         integer(c_int32_t) :: rc
      end function
      function c_strlen(s) bind(c, name="strlen") result(n)
         import :: c_ptr, c_size_t
         type(c_ptr), value :: s
         integer(c_size_t) :: n
      end function
   end interface

   public :: sz_participant_new, sz_participant_free, sz_last_error, sz_last_code, sz_connect, &
      sz_connect_zenoh, sz_connect_secure, sz_open_session, sz_server_constants, sz_set_feedback, sz_handshake, &
      sz_zone_count, sz_zone_info, sz_zone_grid, sz_window_span, sz_is_coupling_ongoing, &
      sz_write_sample, sz_advance, sz_advance_checkpointed, sz_iterate, sz_last_window_span, &
      sz_resend, sz_reconnect, sz_output_info, sz_feedback_count, &
      sz_feedback, sz_gauge_count, sz_gauge_name, sz_gauge_value, sz_state, sz_finalize

contains

   !> A Fortran string as C's: trailing blanks trimmed, NUL-terminated.
   pure function c_str(s) result(r)
      character(*), intent(in) :: s
      character(kind=c_char, len=len_trim(s) + 1) :: r
      r = trim(s)//c_null_char
   end function

   !> A C string (NUL-terminated) as a Fortran one; "" for a null pointer.
   function f_str(ptr) result(r)
      type(c_ptr), intent(in) :: ptr
      character(:), allocatable :: r
      character(kind=c_char), pointer :: chars(:)
      integer :: i, n
      if (.not. c_associated(ptr)) then
         r = ""
         return
      end if
      n = int(c_strlen(ptr))
      call c_f_pointer(ptr, chars, [n])
      allocate (character(n) :: r)
      do i = 1, n
         r(i:i) = chars(i)
      end do
   end function

   !> The last call's error message ("" after a success).
   function sz_last_error(p) result(r)
      type(c_ptr), intent(in) :: p
      character(:), allocatable :: r
      r = f_str(c_last_error(p))
   end function

   !> The gRPC status of the last refusal by name ("InvalidArgument", ...), "" otherwise.
   function sz_last_code(p) result(r)
      type(c_ptr), intent(in) :: p
      character(:), allocatable :: r
      r = f_str(c_last_code(p))
   end function

   integer(c_int32_t) function sz_connect(p, url, timeout) result(rc)
      type(c_ptr), intent(in) :: p
      character(*), intent(in) :: url
      real(c_double), intent(in) :: timeout
      rc = c_connect(p, c_str(url), timeout)
   end function

   integer(c_int32_t) function sz_connect_zenoh(p, url, endpoint, timeout) result(rc)
      type(c_ptr), intent(in) :: p
      character(*), intent(in) :: url, endpoint
      real(c_double), intent(in) :: timeout
      rc = c_connect_zenoh(p, c_str(url), c_str(endpoint), timeout)
   end function

   !> Connects over TLS with a tenant's token: ca (a PEM CA file) and token_file ("" for the
   !> environment's SURFZONE_CA, SURFZONE_TOKEN or SURFZONE_TOKEN_FILE); url https://host:port.
   integer(c_int32_t) function sz_connect_secure(p, url, timeout, ca, token_file) result(rc)
      type(c_ptr), intent(in) :: p
      character(*), intent(in) :: url, ca, token_file
      real(c_double), intent(in) :: timeout
      rc = c_connect_secure(p, c_str(url), timeout, c_str(ca), c_str(token_file))
   end function

   !> Opens a session from a scene (its XML text) with coupled zones.
   integer(c_int32_t) function sz_open_session(p, scene_xml, name, session_timeout) result(rc)
      type(c_ptr), intent(in) :: p
      character(*), intent(in) :: scene_xml, name
      real(c_double), intent(in) :: session_timeout
      rc = c_open_session(p, scene_xml//c_null_char, c_str(name), session_timeout)
   end function

   !> Asks SPH for feedback on `zone` at the distances `xi` (m from its plane); before the
   !> handshake.
   integer(c_int32_t) function sz_set_feedback(p, zone, xi) result(rc)
      type(c_ptr), intent(in) :: p
      integer(c_int32_t), intent(in) :: zone
      real(c_double), intent(in) :: xi(:)
      rc = c_set_feedback(p, zone, xi, size(xi, kind=c_int64_t))
   end function

   !> One of the zone's grid arrays (SZ_GRID_*), whose size `out` must have.
   integer(c_int32_t) function sz_zone_grid(p, index, which, out) result(rc)
      type(c_ptr), intent(in) :: p
      integer(c_int64_t), intent(in) :: index
      integer(c_int32_t), intent(in) :: which
      real(c_double), intent(out) :: out(:)
      rc = c_zone_grid(p, index, which, out, size(out, kind=c_int64_t))
   end function

   logical function sz_is_coupling_ongoing(p) result(r)
      type(c_ptr), intent(in) :: p
      r = c_is_coupling_ongoing(p) /= 0
   end function

   !> Adds one time sample of `zone` to the next window: eta at the zone's eta_xi; u and w at
   !> its (velocity_xi, section, z) points; w may be left out where the zone does not take it.
   integer(c_int32_t) function sz_write_sample(p, zone, tick, eta, u, w) result(rc)
      type(c_ptr), intent(in) :: p
      integer(c_int32_t), intent(in) :: zone
      integer(c_int64_t), intent(in) :: tick
      real(c_double), intent(in) :: eta(:), u(:)
      real(c_double), intent(in), optional :: w(:)
      real(c_double) :: none(1)
      if (present(w)) then
         rc = c_write_sample(p, zone, tick, eta, size(eta, kind=c_int64_t), u, size(u, kind=c_int64_t), &
            w, size(w, kind=c_int64_t))
      else
         none = 0
         rc = c_write_sample(p, zone, tick, eta, size(eta, kind=c_int64_t), u, size(u, kind=c_int64_t), &
            none, 0_c_int64_t)
      end if
   end function

   !> SPH's feedback on `zone`: eta, u and w at the surface at the handshake's points (each
   !> array sz_feedback_count(p, zone) long).
   integer(c_int32_t) function sz_feedback(p, zone, eta, u_surface, w_surface) result(rc)
      type(c_ptr), intent(in) :: p
      integer(c_int32_t), intent(in) :: zone
      real(c_double), intent(out) :: eta(:), u_surface(:), w_surface(:)
      rc = c_feedback(p, zone, eta, u_surface, w_surface, size(eta, kind=c_int64_t))
   end function

   !> The name of gauge `index` (0-based) of the last answer.
   function sz_gauge_name(p, index) result(r)
      type(c_ptr), intent(in) :: p
      integer(c_int64_t), intent(in) :: index
      character(:), allocatable :: r
      r = f_str(c_gauge_name(p, index))
   end function

   !> The value of gauge `name` at the last window's end.
   integer(c_int32_t) function sz_gauge_value(p, name, value) result(rc)
      type(c_ptr), intent(in) :: p
      character(*), intent(in) :: name
      real(c_double), intent(out) :: value
      rc = c_gauge_value(p, c_str(name), value)
   end function

end module surfzone
