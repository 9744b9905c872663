//! surfzone's C ABI (`libsurfzone`, `include/surfzone.h`): the Rust SDK's participant for C,
//! C++ and Fortran (`client-sdk/fortran/surfzone.f90` binds it with `iso_c_binding`).
//!
//! A participant is an opaque handle (`sz_participant_new`, `sz_participant_free`). Every call
//! returns `SZ_OK` (0) or an error code (`SZ_ERR_CONNECT`, `SZ_ERR_TIMEOUT`, `SZ_ERR_REFUSED`,
//! `SZ_ERR_PROTOCOL`, `SZ_ERR_ARGUMENT`, `SZ_ERR_INTERNAL`) and leaves its message, the
//! server's words when refused, in `sz_last_error(p)` (and the gRPC status by name in
//! `sz_last_code(p)`), valid until the next call on `p`. Calls that wait on the server are
//! bounded by the timeout given to `sz_connect`. No panic crosses the boundary (a panic is
//! `SZ_ERR_INTERNAL`). Calls on one handle must not overlap; handles are independent.
//!
//! A window: `sz_window_span`, then `sz_write_sample` for each tick of each zone (at least the
//! window's two ends), then `sz_advance`; SPH's answer is then read with `sz_output_info`,
//! `sz_feedback`, `sz_gauge_value` until the next advance.

#![allow(non_camel_case_types)]

mod args;
mod window;

pub use window::*;

use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Duration;
use surfzone_client::{self as sdk, proto};

/// Success.
pub const SZ_OK: i32 = 0;
/// The server could not be reached.
pub const SZ_ERR_CONNECT: i32 = 1;
/// The server did not answer within the timeout.
pub const SZ_ERR_TIMEOUT: i32 = 2;
/// The server refused the request (the message names the field and the rule).
pub const SZ_ERR_REFUSED: i32 = 3;
/// The exchange broke, or a call came out of order.
pub const SZ_ERR_PROTOCOL: i32 = 4;
/// A bad argument (a null pointer, a wrong length, a handle not connected).
pub const SZ_ERR_ARGUMENT: i32 = 5;
/// A fault inside the library.
pub const SZ_ERR_INTERNAL: i32 = 6;

/// `sz_zone_grid`'s arrays: η positions, velocity positions along the normal, section points,
/// levels.
pub const SZ_GRID_ETA_XI: i32 = 0;
pub const SZ_GRID_VELOCITY_XI: i32 = 1;
pub const SZ_GRID_SECTION: i32 = 2;
pub const SZ_GRID_Z: i32 = 3;

/// `sz_constants.datum`: where the wave model's z is measured from.
pub const SZ_DATUM_UNSPECIFIED: i32 = 0;
pub const SZ_DATUM_BED: i32 = 1;
pub const SZ_DATUM_SWL: i32 = 2;

/// The constants both peers must agree on (SI units); `x_offset` and `datum` map the wave
/// model's frame to the scene's (x_sph = x_model + x_offset; `SZ_DATUM_*`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct Constants {
    pub g: f64,
    pub rho0: f64,
    pub depth: f64,
    pub swl: f64,
    pub x_offset: f64,
    pub datum: i32,
}

/// A coupled zone's plane and grid sizes: η at `n_eta` positions; u and w at
/// `n_velocity_xi * n_section * n_z` points, index `(i_xi * n_section + i_section) * n_z + i_z`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ZoneInfo {
    /// The zone's id (the number `sz_write_sample` and `sz_feedback` take).
    pub zone: i32,
    /// Whether the zone takes η, and w (else w is 0).
    pub takes_eta: i32,
    pub takes_w: i32,
    pub origin: [f64; 3],
    /// The inward unit normal (into the SPH fluid).
    pub normal: [f64; 3],
    pub n_eta: i64,
    pub n_velocity_xi: i64,
    pub n_section: i64,
    pub n_z: i64,
    /// The absorbing correction rate c/d (1/s), 0 without one.
    pub absorbing_rate: f64,
}

/// SPH's answer to the last window.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct OutputInfo {
    pub window: i64,
    pub start_tick: i64,
    pub end_tick: i64,
    pub is_final: i32,
    /// Whether the server answered from its record (a re-sent window).
    pub replayed: i32,
    pub sph_steps: i64,
    pub sph_seconds: f64,
}

/// A session's state: `status` 1 open, 2 ready, 3 running, 4 finished, 5 failed, 6 closed.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct State {
    pub status: i32,
    pub windows_done: i64,
    pub tick: i64,
    pub time_s: f64,
    pub sph_steps: i64,
}

/// A participant handle.
pub struct Participant {
    inner: Option<sdk::Participant>,
    opened: Option<proto::OpenSessionReply>,
    files: Vec<proto::DataFile>,
    feedback: Vec<proto::FeedbackPoints>,
    pending: Vec<proto::ZoneInput>,
    output: Option<proto::WindowOutput>,
    error: CString,
    code: CString,
    session: CString,
    gauge_names: Vec<CString>,
}

/// A failed call: its code and message.
pub(crate) struct Fail {
    pub(crate) status: i32,
    pub(crate) message: String,
    pub(crate) code: String,
}

impl From<sdk::Error> for Fail {
    fn from(e: sdk::Error) -> Fail {
        let message = e.to_string();
        let (status, code) = match &e {
            sdk::Error::Connect { .. } => (SZ_ERR_CONNECT, String::new()),
            sdk::Error::Timeout { .. } => (SZ_ERR_TIMEOUT, String::new()),
            sdk::Error::Refused { code, .. } => (SZ_ERR_REFUSED, format!("{code:?}")),
            sdk::Error::Protocol(_) => (SZ_ERR_PROTOCOL, String::new()),
            sdk::Error::Runtime(_) => (SZ_ERR_INTERNAL, String::new()),
            sdk::Error::Config(_) => (SZ_ERR_CONNECT, String::new()),
        };
        Fail { status, message, code }
    }
}

fn fail(status: i32, message: impl Into<String>) -> Fail {
    Fail {
        status,
        message: message.into(),
        code: String::new(),
    }
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Participant {
    fn sdk(&mut self) -> Result<&mut sdk::Participant, Fail> {
        self.inner
            .as_mut()
            .ok_or_else(|| fail(SZ_ERR_ARGUMENT, "the participant is not connected (sz_connect first)"))
    }

    fn output(&self) -> Result<&proto::WindowOutput, Fail> {
        self.output
            .as_ref()
            .ok_or_else(|| fail(SZ_ERR_PROTOCOL, "no window answered yet (sz_advance first)"))
    }

    fn zone(&self, index: i64) -> Result<&proto::ZoneLayout, Fail> {
        let zones = self.inner.as_ref().map(|p| p.zones()).unwrap_or(&[]);
        usize::try_from(index).ok().and_then(|i| zones.get(i)).ok_or_else(|| {
            fail(
                SZ_ERR_ARGUMENT,
                format!("zone index {index}: the session has {} zones", zones.len()),
            )
        })
    }

    fn took(&mut self, out: proto::WindowOutput) {
        self.gauge_names = out.gauges.iter().map(|g| c_string(&g.name)).collect();
        self.output = Some(out);
    }
}

/// Runs `f` on the handle: clears the last error, sets it on failure, catches panics.
fn call(p: *mut Participant, f: impl FnOnce(&mut Participant) -> Result<(), Fail>) -> i32 {
    // SAFETY: a handle is null or one `sz_participant_new` returned and not yet freed.
    let Some(h) = (unsafe { p.as_mut() }) else {
        return SZ_ERR_ARGUMENT;
    };
    h.error = CString::default();
    h.code = CString::default();
    let r = match catch_unwind(AssertUnwindSafe(|| f(h))) {
        Ok(r) => r,
        Err(_) => Err(fail(SZ_ERR_INTERNAL, "internal error: the SDK panicked")),
    };
    match r {
        Ok(()) => SZ_OK,
        Err(e) => {
            h.error = c_string(&e.message);
            h.code = c_string(&e.code);
            e.status
        }
    }
}

fn timeout(v: f64, what: &str) -> Result<Duration, Fail> {
    if v.is_finite() && v > 0.0 && v < 1e9 {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(fail(
            SZ_ERR_ARGUMENT,
            format!("{what}: a positive number of seconds, got {v}"),
        ))
    }
}

/// A new participant handle, not yet connected; free it with `sz_participant_free`.
#[unsafe(no_mangle)]
pub extern "C" fn sz_participant_new() -> *mut Participant {
    Box::into_raw(Box::new(Participant {
        inner: None,
        opened: None,
        files: Vec::new(),
        feedback: Vec::new(),
        pending: Vec::new(),
        output: None,
        error: CString::default(),
        code: CString::default(),
        session: CString::default(),
        gauge_names: Vec::new(),
    }))
}

/// Frees a handle (null is allowed). An open session is left to the server's idle timeout:
/// `sz_finalize` closes it.
///
/// # Safety
/// `p` is null or a handle from `sz_participant_new` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_participant_free(p: *mut Participant) {
    if !p.is_null() {
        // SAFETY: the caller passes a handle from sz_participant_new, once.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(p) })));
    }
}

/// The last call's error message ("" after a success); valid until the next call on `p`.
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_last_error(p: *const Participant) -> *const c_char {
    // SAFETY: the caller passes a live handle or null.
    match unsafe { p.as_ref() } {
        Some(h) => h.error.as_ptr(),
        None => c"a null sz_participant".as_ptr(),
    }
}

/// The gRPC status of the last refusal by name ("InvalidArgument", "FailedPrecondition", ...),
/// "" otherwise; valid until the next call on `p`.
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_last_code(p: *const Participant) -> *const c_char {
    // SAFETY: the caller passes a live handle or null.
    match unsafe { p.as_ref() } {
        Some(h) => h.code.as_ptr(),
        None => c"".as_ptr(),
    }
}

/// Connects to a server (`http://host:port` or `host:port`); `timeout_s` bounds every later
/// call's wait.
///
/// # Safety
/// `p` a live handle, `url` a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_connect(p: *mut Participant, url: *const c_char, timeout_s: f64) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's string.
        let url = unsafe { args::text(url, "url") }?;
        h.inner = Some(sdk::Participant::connect(url, timeout(timeout_s, "timeout_s")?)?);
        Ok(())
    })
}

/// Connects with the windows on zenoh: control over gRPC at `url`, the window exchange to and
/// from the server's zenoh `endpoint` (e.g. "tcp/127.0.0.1:7447").
///
/// # Safety
/// `p` a live handle, `url` and `endpoint` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_connect_zenoh(
    p: *mut Participant,
    url: *const c_char,
    endpoint: *const c_char,
    timeout_s: f64,
) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's strings.
        let (url, endpoint) = unsafe { (args::text(url, "url")?, args::text(endpoint, "endpoint")?) };
        h.inner = Some(sdk::Participant::connect_zenoh(
            url,
            endpoint,
            timeout(timeout_s, "timeout_s")?,
        )?);
        Ok(())
    })
}

/// Connects over TLS with a tenant's token: `ca` a PEM CA file to trust and `token_file` a file
/// whose first line is the token, each "" or null for the environment's (`SURFZONE_CA`,
/// `SURFZONE_TOKEN` or `SURFZONE_TOKEN_FILE`); `url` is `https://host:port` for TLS.
///
/// # Safety
/// `p` a live handle, `url` a NUL-terminated string, `ca` and `token_file` null or
/// NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_connect_secure(
    p: *mut Participant,
    url: *const c_char,
    timeout_s: f64,
    ca: *const c_char,
    token_file: *const c_char,
) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's strings (null allowed for the last two).
        let url = unsafe { args::text(url, "url") }?;
        let opt = |q: *const c_char, what: &str| -> Result<Option<String>, Fail> {
            if q.is_null() {
                return Ok(None);
            }
            // SAFETY: not null, and the caller promises a NUL-terminated string.
            let t = unsafe { args::text(q, what) }?;
            Ok((!t.is_empty()).then(|| t.to_string()))
        };
        let token = opt(token_file, "token_file")?
            .map(|f| sdk::read_token_file(std::path::Path::new(&f)))
            .transpose()?;
        let opts = sdk::ConnectOptions {
            ca: opt(ca, "ca")?.map(std::path::PathBuf::from),
            token,
            ..Default::default()
        }
        .or_env()?;
        h.inner = Some(sdk::Participant::connect_with(
            url,
            timeout(timeout_s, "timeout_s")?,
            opts,
        )?);
        Ok(())
    })
}

/// Records the handshake and every accepted window to `path` (before the handshake).
///
/// # Safety
/// `p` a live handle, `path` a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_record_to(p: *mut Participant, path: *const c_char) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's string.
        let path = unsafe { args::text(path, "path") }?;
        h.sdk()?.record_to(std::path::Path::new(path))?;
        Ok(())
    })
}

/// Adds a data file the scene refers to (sent with the next `sz_open_session`).
///
/// # Safety
/// `p` a live handle, `name` a NUL-terminated string, `data` `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_add_data_file(p: *mut Participant, name: *const c_char, data: *const u8, len: i64) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's string and bytes.
        let (name, content) = unsafe { (args::text(name, "name")?, args::bytes(data, len, "data")?) };
        h.files.push(proto::DataFile {
            name: name.into(),
            content: content.to_vec(),
        });
        Ok(())
    })
}

/// Opens a session from a scene with coupled zones; without a message for
/// `session_timeout_s` the server fails the session and frees it.
///
/// # Safety
/// `p` a live handle, `scene_xml` and `name` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_open_session(
    p: *mut Participant,
    scene_xml: *const c_char,
    name: *const c_char,
    session_timeout_s: f64,
) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's strings.
        let (xml, name) = unsafe { (args::text(scene_xml, "scene_xml")?, args::text(name, "name")?) };
        let t = timeout(session_timeout_s, "session_timeout_s")?;
        let files = std::mem::take(&mut h.files);
        let reply = h.sdk()?.open_session(xml, files, name, t)?;
        h.session = c_string(&reply.session);
        h.opened = Some(reply);
        Ok(())
    })
}

/// Addresses a session opened elsewhere.
///
/// # Safety
/// `p` a live handle, `session` a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_attach(p: *mut Participant, session: *const c_char) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's string.
        let s = unsafe { args::text(session, "session") }?;
        h.sdk()?.attach(s);
        h.session = c_string(s);
        Ok(())
    })
}

/// The session's id ("" before one is opened); valid until the next call on `p`.
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_session(p: *const Participant) -> *const c_char {
    // SAFETY: the caller passes a live handle or null.
    match unsafe { p.as_ref() } {
        Some(h) => h.session.as_ptr(),
        None => c"".as_ptr(),
    }
}

/// The server's constants (from the scene), after `sz_open_session`.
///
/// # Safety
/// `p` a live handle, `out` a writable `sz_constants`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_server_constants(p: *mut Participant, out: *mut Constants) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's struct.
        let out = unsafe { args::out(out, "out") }?;
        let c = h
            .opened
            .as_ref()
            .and_then(|o| o.constants)
            .ok_or_else(|| fail(SZ_ERR_PROTOCOL, "no session opened (sz_open_session first)"))?;
        let f = c.frame.unwrap_or_default();
        *out = Constants {
            g: c.g,
            rho0: c.rho0,
            depth: c.depth,
            swl: c.swl,
            x_offset: f.x_offset,
            datum: f.datum,
        };
        Ok(())
    })
}

/// Asks SPH for feedback on `zone` at the distances `xi` (m from its plane into the fluid);
/// sent with the next `sz_handshake`.
///
/// # Safety
/// `p` a live handle, `xi` `n` readable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_set_feedback(p: *mut Participant, zone: i32, xi: *const f64, n: i64) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's array.
        let xi = unsafe { args::doubles(xi, n, "xi") }?.to_vec();
        let zone = u32::try_from(zone).map_err(|_| fail(SZ_ERR_ARGUMENT, format!("zone {zone}: negative")))?;
        h.feedback.retain(|f| f.zone != zone);
        h.feedback.push(proto::FeedbackPoints { zone, xi });
        Ok(())
    })
}

/// The handshake: the peer's constants, its clock (`tick_s` seconds a tick, `window_ticks` a
/// window, the run's `end_tick`) and the feedback points set; the server refuses a mismatch.
///
/// # Safety
/// `p` a live handle, `constants` a readable `sz_constants`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_handshake(
    p: *mut Participant,
    constants: *const Constants,
    tick_s: f64,
    window_ticks: i64,
    end_tick: i64,
) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's struct.
        let c = *unsafe { args::read(constants, "constants") }?;
        let req = proto::HandshakeRequest {
            session: String::new(),
            constants: Some(proto::Constants {
                g: c.g,
                rho0: c.rho0,
                depth: c.depth,
                swl: c.swl,
                frame: Some(proto::Frame {
                    x_offset: c.x_offset,
                    datum: c.datum,
                }),
            }),
            tick_seconds: tick_s,
            window_ticks,
            end_tick,
            feedback: h.feedback.clone(),
            participant: "c".into(),
        };
        h.sdk()?.handshake(req)?;
        Ok(())
    })
}

fn state_of(s: &proto::SessionState) -> State {
    State {
        status: s.status,
        windows_done: s.windows_done as i64,
        tick: s.tick,
        time_s: s.time_s,
        sph_steps: s.sph_steps as i64,
    }
}

/// The session's state on the server.
///
/// # Safety
/// `p` a live handle, `out` a writable `sz_session_state`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_state(p: *mut Participant, out: *mut State) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's struct.
        let out = unsafe { args::out(out, "out") }?;
        *out = state_of(&h.sdk()?.state()?);
        Ok(())
    })
}

/// Closes the session (the server writes its records and frees it); `out` (may be null) gets
/// its last state. The handle is then unconnected; free it with `sz_participant_free`.
///
/// # Safety
/// `p` a live handle, `out` null or a writable `sz_session_state`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_finalize(p: *mut Participant, out: *mut State) -> i32 {
    call(p, |h| {
        let s = h
            .inner
            .take()
            .ok_or_else(|| fail(SZ_ERR_ARGUMENT, "the participant is not connected"))?;
        let st = s.finalize()?;
        // SAFETY: the caller's struct or null.
        if let Some(o) = unsafe { out.as_mut() } {
            *o = state_of(&st);
        }
        Ok(())
    })
}
