//! A window's calls: the zones' grids, the window's span, the samples written, the advance, and
//! SPH's answer read back (output, feedback, gauges).

use crate::{
    OutputInfo, Participant, SZ_ERR_ARGUMENT, SZ_GRID_ETA_XI, SZ_GRID_SECTION, SZ_GRID_VELOCITY_XI, SZ_GRID_Z,
    ZoneInfo, args, call, fail,
};
use std::ffi::c_char;
use surfzone_client::{self as sdk, proto};

/// How many coupled zones the session has (-1 on a bad handle).
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_zone_count(p: *const Participant) -> i64 {
    // SAFETY: the caller passes a live handle or null.
    match unsafe { p.as_ref() } {
        Some(h) => h.inner.as_ref().map_or(0, |s| s.zones().len() as i64),
        None => -1,
    }
}

/// The zone at `index` (0 .. sz_zone_count - 1): its id, plane and grid sizes.
///
/// # Safety
/// `p` a live handle, `out` a writable `sz_zone`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_zone_info(p: *mut Participant, index: i64, out: *mut ZoneInfo) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's struct.
        let out = unsafe { args::out(out, "out") }?;
        let z = h.zone(index)?;
        *out = ZoneInfo {
            zone: z.zone as i32,
            takes_eta: z.takes_eta as i32,
            takes_w: z.takes_w as i32,
            origin: [z.origin_x, z.origin_y, z.origin_z],
            normal: [z.normal_x, z.normal_y, z.normal_z],
            n_eta: z.eta_xi.len() as i64,
            n_velocity_xi: z.velocity_xi.len().max(1) as i64,
            n_section: z.section.len().max(1) as i64,
            n_z: z.z.len() as i64,
            absorbing_rate: z.absorbing_rate,
        };
        Ok(())
    })
}

/// One of the zone's grid arrays (`SZ_GRID_*`) into `out`, whose length `n` must be the
/// array's (`sz_zone_info`'s n_eta, n_velocity_xi, n_section or n_z).
///
/// # Safety
/// `p` a live handle, `out` `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_zone_grid(p: *mut Participant, index: i64, which: i32, out: *mut f64, n: i64) -> i32 {
    call(p, |h| {
        let z = h.zone(index)?;
        let plane = [0.0];
        let (name, v): (&str, &[f64]) = match which {
            SZ_GRID_ETA_XI => ("eta_xi", &z.eta_xi),
            SZ_GRID_VELOCITY_XI if z.velocity_xi.is_empty() => ("velocity_xi", &plane),
            SZ_GRID_VELOCITY_XI => ("velocity_xi", &z.velocity_xi),
            SZ_GRID_SECTION if z.section.is_empty() => ("section", &plane),
            SZ_GRID_SECTION => ("section", &z.section),
            SZ_GRID_Z => ("z", &z.z),
            other => return Err(fail(SZ_ERR_ARGUMENT, format!("which: {other} is none of SZ_GRID_*"))),
        };
        args::expect_len(name, n, v.len())?;
        // SAFETY: the caller's array of n doubles.
        unsafe { args::doubles_out(out, n, name) }?.copy_from_slice(v);
        Ok(())
    })
}

/// The next window's first and last ticks.
///
/// # Safety
/// `p` a live handle, `t0` and `t1` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_window_span(p: *mut Participant, t0: *mut i64, t1: *mut i64) -> i32 {
    call(p, |h| {
        let (a, b) = h.sdk()?.window_span();
        // SAFETY: the caller's integers.
        unsafe {
            *args::out(t0, "t0")? = a;
            *args::out(t1, "t1")? = b;
        }
        Ok(())
    })
}

/// 1 while windows remain, 0 after the last (and on a bad handle).
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_is_coupling_ongoing(p: *const Participant) -> i32 {
    // SAFETY: the caller passes a live handle or null.
    match unsafe { p.as_ref() }.and_then(|h| h.inner.as_ref()) {
        Some(s) => s.is_coupling_ongoing() as i32,
        None => 0,
    }
}

/// Adds one time sample of `zone` to the next window: η (`n_eta` values), u and w (each
/// `n_velocity_xi * n_section * n_z`; w may be null with `n_w` 0 where the zone does not take
/// it). The server checks the sizes and refuses NaN, naming the place.
///
/// # Safety
/// `p` a live handle; `eta`, `u`, `w` readable arrays of the lengths given.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)] // one sample's arrays with their lengths, as C passes them
pub unsafe extern "C" fn sz_write_sample(
    p: *mut Participant,
    zone: i32,
    tick: i64,
    eta: *const f64,
    n_eta: i64,
    u: *const f64,
    n_u: i64,
    w: *const f64,
    n_w: i64,
) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's arrays.
        let (eta, u, w) = unsafe {
            (
                args::doubles(eta, n_eta, "eta")?,
                args::doubles(u, n_u, "u")?,
                args::doubles(w, n_w, "w")?,
            )
        };
        let zone = u32::try_from(zone).map_err(|_| fail(SZ_ERR_ARGUMENT, format!("zone {zone}: negative")))?;
        let s = proto::ZoneSample {
            tick,
            eta: eta.to_vec(),
            u: u.to_vec(),
            w: w.to_vec(),
        };
        match h.pending.iter_mut().find(|z| z.zone == zone) {
            Some(z) => z.samples.push(s),
            None => h.pending.push(proto::ZoneInput { zone, samples: vec![s] }),
        }
        Ok(())
    })
}

/// Hands the samples written since the last send to the SDK and sends a window with `how`
/// (advance, advance checkpointed, iterate); keeps SPH's answer.
fn send(p: *mut Participant, how: fn(&mut sdk::Participant) -> Result<proto::WindowOutput, sdk::Error>) -> i32 {
    call(p, |h| {
        let pending = std::mem::take(&mut h.pending);
        let s = h.sdk()?;
        for z in pending {
            s.write_zone(z.zone, z.samples);
        }
        let out = how(s)?;
        h.took(out);
        Ok(())
    })
}

/// Sends the next window (the samples written since the last advance) and waits for SPH's
/// answer.
///
/// # Safety
/// `p` a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_advance(p: *mut Participant) -> i32 {
    send(p, sdk::Participant::advance)
}

/// As `sz_advance`, asking SPH to keep the run's state at the window's start, so that
/// `sz_iterate` can run the window again (implicit coupling; CPU sessions). The next advance
/// accepts the window's last iteration.
///
/// # Safety
/// `p` a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_advance_checkpointed(p: *mut Participant) -> i32 {
    send(p, sdk::Participant::advance_checkpointed)
}

/// Runs the window sent last again from the state SPH kept at its start (sent with
/// `sz_advance_checkpointed`), with the samples written since: the next iteration of an
/// implicit coupling. Its span is `sz_last_window_span`.
///
/// # Safety
/// `p` a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_iterate(p: *mut Participant) -> i32 {
    send(p, sdk::Participant::iterate)
}

/// The first and last ticks of the window sent last (the one `sz_iterate` runs again).
///
/// # Safety
/// `p` a live handle, `t0` and `t1` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_last_window_span(p: *mut Participant, t0: *mut i64, t1: *mut i64) -> i32 {
    call(p, |h| {
        let (a, b) = h
            .sdk()?
            .last_span()
            .ok_or_else(|| fail(crate::SZ_ERR_PROTOCOL, "no window sent yet"))?;
        // SAFETY: the caller's integers.
        unsafe {
            *args::out(t0, "t0")? = a;
            *args::out(t1, "t1")? = b;
        }
        Ok(())
    })
}

/// Re-sends the last window after a failure (the server answers it once).
///
/// # Safety
/// `p` a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_resend(p: *mut Participant) -> i32 {
    call(p, |h| {
        let out = h.sdk()?.resend()?;
        h.took(out);
        Ok(())
    })
}

/// Drops the connection and connects again (same session).
///
/// # Safety
/// `p` a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_reconnect(p: *mut Participant) -> i32 {
    call(p, |h| Ok(h.sdk()?.reconnect()?))
}

/// The last answer's window, ticks and SPH's work.
///
/// # Safety
/// `p` a live handle, `out` a writable `sz_output`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_output_info(p: *mut Participant, out: *mut OutputInfo) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's struct.
        let out = unsafe { args::out(out, "out") }?;
        let o = h.output()?;
        *out = OutputInfo {
            window: o.window as i64,
            start_tick: o.start_tick,
            end_tick: o.end_tick,
            is_final: o.r#final as i32,
            replayed: o.replayed as i32,
            sph_steps: o.sph_steps as i64,
            sph_seconds: o.sph_seconds,
        };
        Ok(())
    })
}

/// The number of feedback points on `zone` in the last answer (-1 on a bad handle or zone).
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_feedback_count(p: *const Participant, zone: i32) -> i64 {
    // SAFETY: the caller passes a live handle or null.
    let Some(o) = unsafe { p.as_ref() }.and_then(|h| h.output.as_ref()) else {
        return -1;
    };
    o.feedback
        .iter()
        .find(|f| f.zone as i64 == zone as i64)
        .map_or(-1, |f| f.xi.len() as i64)
}

/// SPH's feedback on `zone` at the window's end: η and the surface's u and w at the handshake's
/// points; each array `n` long (`sz_feedback_count`); any may be null.
///
/// # Safety
/// `p` a live handle; `eta`, `u_surface`, `w_surface` null or `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_feedback(
    p: *mut Participant,
    zone: i32,
    eta: *mut f64,
    u_surface: *mut f64,
    w_surface: *mut f64,
    n: i64,
) -> i32 {
    call(p, |h| {
        let o = h.output()?;
        let f = o
            .feedback
            .iter()
            .find(|f| f.zone as i64 == zone as i64)
            .ok_or_else(|| fail(SZ_ERR_ARGUMENT, format!("zone {zone}: no feedback in the last answer")))?;
        for (ptr, v, name) in [
            (eta, &f.eta, "eta"),
            (u_surface, &f.u_surface, "u_surface"),
            (w_surface, &f.w_surface, "w_surface"),
        ] {
            if ptr.is_null() {
                continue;
            }
            args::expect_len(name, n, v.len())?;
            // SAFETY: the caller's array of n doubles.
            unsafe { args::doubles_out(ptr, n, name) }?.copy_from_slice(v);
        }
        Ok(())
    })
}

/// The number of gauges in the last answer (-1 before one).
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_gauge_count(p: *const Participant) -> i64 {
    // SAFETY: the caller passes a live handle or null.
    match unsafe { p.as_ref() }.and_then(|h| h.output.as_ref()) {
        Some(o) => o.gauges.len() as i64,
        None => -1,
    }
}

/// The name of gauge `index` of the last answer (null when out of range); valid until the
/// next advance.
///
/// # Safety
/// `p` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_gauge_name(p: *const Participant, index: i64) -> *const c_char {
    // SAFETY: the caller passes a live handle or null.
    let names = match unsafe { p.as_ref() } {
        Some(h) => &h.gauge_names,
        None => return std::ptr::null(),
    };
    usize::try_from(index)
        .ok()
        .and_then(|i| names.get(i))
        .map_or(std::ptr::null(), |n| n.as_ptr())
}

/// The value of the gauge named `name` at the last window's end (m for SWL gauges).
///
/// # Safety
/// `p` a live handle, `name` a NUL-terminated string, `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sz_gauge_value(p: *mut Participant, name: *const c_char, value: *mut f64) -> i32 {
    call(p, |h| {
        // SAFETY: the caller's string and double.
        let (name, value) = unsafe { (args::text(name, "name")?, args::out(value, "value")?) };
        let g = h
            .output()?
            .gauges
            .iter()
            .find(|g| g.name == name)
            .ok_or_else(|| fail(SZ_ERR_ARGUMENT, format!("no gauge named {name:?} in the last answer")))?;
        *value = g.value;
        Ok(())
    })
}
