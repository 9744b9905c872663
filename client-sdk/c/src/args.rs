//! Reading the C caller's arguments: every raw pointer this crate touches is read here, each
//! checked for null and for a sane length first, so a bad argument is an error code, never a
//! crash the library could have caught.

use crate::{Fail, SZ_ERR_ARGUMENT};
use std::ffi::{CStr, c_char};

fn bad(what: &str, rule: &str) -> Fail {
    Fail {
        status: SZ_ERR_ARGUMENT,
        message: format!("{what}: {rule}"),
        code: String::new(),
    }
}

/// A NUL-terminated UTF-8 string.
///
/// # Safety
/// `p` is null or points at a NUL-terminated string that outlives the call.
pub(crate) unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, Fail> {
    if p.is_null() {
        return Err(bad(what, "a null pointer, a NUL-terminated string expected"));
    }
    // SAFETY: not null, and the caller promises a NUL-terminated string.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| bad(what, "not UTF-8"))
}

/// `n` doubles at `p` (`p` may be null when `n` is 0).
///
/// # Safety
/// `p` is null or points at `n` readable doubles that outlive the call.
pub(crate) unsafe fn doubles<'a>(p: *const f64, n: i64, what: &str) -> Result<&'a [f64], Fail> {
    if n < 0 {
        return Err(bad(what, &format!("a negative length ({n})")));
    }
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(bad(what, &format!("a null pointer with length {n}")));
    }
    // SAFETY: not null, and the caller promises n readable doubles.
    Ok(unsafe { std::slice::from_raw_parts(p, n as usize) })
}

/// Room for `n` doubles at `p`.
///
/// # Safety
/// `p` is null or points at `n` writable doubles that outlive the call.
pub(crate) unsafe fn doubles_out<'a>(p: *mut f64, n: i64, what: &str) -> Result<&'a mut [f64], Fail> {
    if n < 0 {
        return Err(bad(what, &format!("a negative length ({n})")));
    }
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(bad(what, &format!("a null pointer with length {n}")));
    }
    // SAFETY: not null, and the caller promises n writable doubles.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n as usize) })
}

/// `n` bytes at `p`.
///
/// # Safety
/// `p` is null or points at `n` readable bytes that outlive the call.
pub(crate) unsafe fn bytes<'a>(p: *const u8, n: i64, what: &str) -> Result<&'a [u8], Fail> {
    if n < 0 {
        return Err(bad(what, &format!("a negative length ({n})")));
    }
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(bad(what, &format!("a null pointer with length {n}")));
    }
    // SAFETY: not null, and the caller promises n readable bytes.
    Ok(unsafe { std::slice::from_raw_parts(p, n as usize) })
}

/// Where a result goes.
///
/// # Safety
/// `p` is null or points at a writable `T`.
pub(crate) unsafe fn out<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Fail> {
    // SAFETY: the caller promises p is null or valid.
    unsafe { p.as_mut() }.ok_or_else(|| bad(what, "a null pointer"))
}

/// A value the caller passes by pointer.
///
/// # Safety
/// `p` is null or points at a readable `T`.
pub(crate) unsafe fn read<'a, T>(p: *const T, what: &str) -> Result<&'a T, Fail> {
    // SAFETY: the caller promises p is null or valid.
    unsafe { p.as_ref() }.ok_or_else(|| bad(what, "a null pointer"))
}

/// The lengths of a caller's array against what the layout needs.
pub(crate) fn expect_len(what: &str, n: i64, want: usize) -> Result<(), Fail> {
    if n as usize != want || n < 0 {
        return Err(bad(what, &format!("length {n}, the zone has {want}")));
    }
    Ok(())
}
