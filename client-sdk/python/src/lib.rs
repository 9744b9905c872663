//! surfzone's Python SDK, `import surfzone`: the Rust SDK (`surfzone-client`) for Python, so
//! both languages share one implementation of the protocol's rules, timeouts and errors.
//!
//! Every call that waits on the server releases the GIL and is bounded by the timeout given to
//! `connect`. Arrays come in as NumPy arrays (any float dtype, any shape, read in C order) or
//! sequences, and go out as NumPy `float64` arrays. The SDK's errors become Python exceptions
//! carrying the server's message: `ConnectError`, `TimeoutError`, `RefusedError` (with the gRPC
//! status `.code` by name, e.g. `"InvalidArgument"`) and `ProtocolError`, all `surfzone.Error`.

mod convert;
mod jobs;
mod participant;
mod types;

pub(crate) use participant::data_files as participant_files;

use pyo3::prelude::*;

pyo3::create_exception!(
    surfzone,
    Error,
    pyo3::exceptions::PyException,
    "Any error of the surfzone SDK; `.message` holds its text."
);
pyo3::create_exception!(surfzone, ConnectError, Error, "The server could not be reached.");
pyo3::create_exception!(
    surfzone,
    TimeoutError,
    Error,
    "The server did not answer within the call's timeout."
);
pyo3::create_exception!(
    surfzone,
    RefusedError,
    Error,
    "The server refused the request: `.code` is the gRPC status by name, `.message` the server's words (the field and the rule)."
);
pyo3::create_exception!(
    surfzone,
    ProtocolError,
    Error,
    "The exchange broke: a stream closed, a call out of order (e.g. advance after the last window)."
);

/// The Python exception for an SDK error, with `.message` (and `.code`, `.what` when refused).
pub(crate) fn py_err(e: surfzone_client::Error) -> PyErr {
    use surfzone_client::Error as E;
    let text = e.to_string();
    Python::attach(|py| {
        let (err, code, what) = match &e {
            E::Connect { .. } => (PyErr::new::<ConnectError, _>(text.clone()), None, None),
            E::Timeout { what, .. } => (PyErr::new::<TimeoutError, _>(text.clone()), None, Some(what.clone())),
            E::Refused { what, code, .. } => (
                PyErr::new::<RefusedError, _>(text.clone()),
                Some(format!("{code:?}")),
                Some(what.clone()),
            ),
            E::Protocol(_) => (PyErr::new::<ProtocolError, _>(text.clone()), None, None),
            E::Runtime(_) => (PyErr::new::<Error, _>(text.clone()), None, None),
            E::Config(_) => (PyErr::new::<ConnectError, _>(text.clone()), None, None),
        };
        let v = err.value(py);
        let message = match &e {
            E::Refused { message, .. } => message.clone(),
            _ => text,
        };
        // Attributes on a fresh exception instance cannot fail to set; ignore the impossible.
        let _ = v.setattr("message", message);
        if let Some(c) = code {
            let _ = v.setattr("code", c);
        }
        if let Some(w) = what {
            let _ = v.setattr("what", w);
        }
        err
    })
}

/// A timeout argument in seconds: positive and finite.
pub(crate) fn seconds(v: f64, what: &str) -> PyResult<std::time::Duration> {
    if v.is_finite() && v > 0.0 && v < 1e9 {
        Ok(std::time::Duration::from_secs_f64(v))
    } else {
        Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{what} must be a positive number of seconds, got {v}"
        )))
    }
}

/// The connection's options from `connect`'s keywords, the environment for the rest.
pub(crate) fn connect_options(
    ca: Option<std::path::PathBuf>,
    cert: Option<std::path::PathBuf>,
    key: Option<std::path::PathBuf>,
    token: Option<String>,
    token_file: Option<std::path::PathBuf>,
) -> PyResult<surfzone_client::ConnectOptions> {
    let token = match (token, token_file) {
        (Some(t), _) => Some(t),
        (None, Some(f)) => Some(surfzone_client::read_token_file(&f).map_err(py_err)?),
        (None, None) => None,
    };
    surfzone_client::ConnectOptions {
        ca,
        cert,
        key,
        token,
        domain: None,
    }
    .or_env()
    .map_err(py_err)
}

/// A server address as every command and SDK takes it (`http://host:port`, `host:port`, a
/// trailing slash).
#[pyfunction]
fn server_url(url: &str) -> String {
    surfzone_client::server_url(url)
}

#[pymodule]
fn _surfzone(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("ConnectError", py.get_type::<ConnectError>())?;
    m.add("TimeoutError", py.get_type::<TimeoutError>())?;
    m.add("RefusedError", py.get_type::<RefusedError>())?;
    m.add("ProtocolError", py.get_type::<ProtocolError>())?;
    m.add_class::<types::Constants>()?;
    m.add_class::<types::ZoneLayout>()?;
    m.add_class::<types::ZoneSample>()?;
    m.add_class::<types::OpenedSession>()?;
    m.add_class::<types::HandshakeReply>()?;
    m.add_class::<types::ZoneFeedback>()?;
    m.add_class::<types::ZoneDiagnostics>()?;
    m.add_class::<types::WindowOutput>()?;
    m.add_class::<types::SessionState>()?;
    m.add_class::<types::RecordedWindow>()?;
    m.add_class::<types::Recording>()?;
    m.add_class::<participant::Participant>()?;
    m.add_class::<jobs::Job>()?;
    m.add_class::<jobs::Jobs>()?;
    m.add_function(wrap_pyfunction!(server_url, m)?)?;
    m.add_function(wrap_pyfunction!(participant::replay, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
