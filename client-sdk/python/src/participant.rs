//! `surfzone.Participant`: the wave model's side of a coupling session, the Rust SDK's
//! `Participant` call for call (preCICE's shape: connect, open or attach, handshake, write each
//! zone, advance, finalize).

use crate::convert::floats;
use crate::types::{
    Constants, HandshakeReply, OpenedSession, Recording, SessionState, WindowOutput, ZoneLayout, ZoneSample,
};
use crate::{ProtocolError, py_err, seconds};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyString};
use std::sync::Mutex;
use surfzone_client::proto;

type Inner = surfzone_client::Participant;

/// A coupling participant. Every call that waits on the server releases the GIL and gives up
/// after the `timeout` given to `connect` with `surfzone.TimeoutError`.
#[pyclass(module = "surfzone")]
pub struct Participant {
    inner: Mutex<Option<Inner>>,
}

impl Participant {
    fn new(p: Inner) -> Participant {
        Participant {
            inner: Mutex::new(Some(p)),
        }
    }

    /// Runs `f` on the SDK's participant without the GIL.
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Inner) -> Result<T, surfzone_client::Error> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut g = self.inner.lock().unwrap_or_else(|e| e.into_inner());
            match g.as_mut() {
                Some(p) => f(p).map_err(py_err),
                None => Err(ProtocolError::new_err("the participant was finalized")),
            }
        })
    }

    /// Reads the participant's state (no server call).
    fn peek<T>(&self, f: impl FnOnce(&Inner) -> T) -> PyResult<T> {
        let g = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        match g.as_ref() {
            Some(p) => Ok(f(p)),
            None => Err(ProtocolError::new_err("the participant was finalized")),
        }
    }
}

/// The data files a scene refers to: a dict name → bytes (or str), or a list of (name, bytes).
pub(crate) fn data_files(files: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<proto::DataFile>> {
    let Some(files) = files.filter(|f| !f.is_none()) else {
        return Ok(Vec::new());
    };
    let pairs: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = if let Ok(d) = files.cast::<PyDict>() {
        d.iter().collect()
    } else {
        files
            .try_iter()?
            .map(|item| item?.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>())
            .collect::<PyResult<_>>()
            .map_err(|_| PyTypeError::new_err("files: a dict name -> bytes, or a list of (name, bytes)"))?
    };
    pairs
        .into_iter()
        .map(|(name, content)| {
            let name: String = name
                .extract()
                .map_err(|_| PyTypeError::new_err("files: each name must be a str"))?;
            let content = if let Ok(b) = content.cast::<PyBytes>() {
                b.as_bytes().to_vec()
            } else if let Ok(s) = content.cast::<PyString>() {
                s.to_str()?.as_bytes().to_vec()
            } else {
                return Err(PyTypeError::new_err(format!("files[{name:?}]: bytes or str")));
            };
            Ok(proto::DataFile { name, content })
        })
        .collect()
}

/// A `write_zone` argument: a list of `ZoneSample`s.
fn samples(v: &Bound<'_, PyAny>) -> PyResult<Vec<proto::ZoneSample>> {
    v.try_iter()
        .map_err(|_| PyTypeError::new_err("write_zone: samples must be a list of surfzone.ZoneSample"))?
        .map(|item| {
            let item = item?;
            item.cast::<ZoneSample>()
                .map(|s| s.get().0.clone())
                .map_err(|_| PyTypeError::new_err("write_zone: each sample must be a surfzone.ZoneSample"))
        })
        .collect()
}

#[pymethods]
impl Participant {
    /// Connects to a server (`http://host:port`, `https://host:port`, or `host:port`);
    /// `timeout` (s) bounds every later call's wait. `ca`, `cert`/`key` (mutual TLS), `token`
    /// or `token_file` default to the environment's `SURFZONE_CA`, `SURFZONE_TLS_CERT`/`_KEY`,
    /// `SURFZONE_TOKEN` or `SURFZONE_TOKEN_FILE`.
    #[staticmethod]
    #[pyo3(signature = (url, timeout, *, ca=None, cert=None, key=None, token=None, token_file=None))]
    #[allow(clippy::too_many_arguments)]
    fn connect(
        py: Python<'_>,
        url: &str,
        timeout: f64,
        ca: Option<std::path::PathBuf>,
        cert: Option<std::path::PathBuf>,
        key: Option<std::path::PathBuf>,
        token: Option<String>,
        token_file: Option<std::path::PathBuf>,
    ) -> PyResult<Participant> {
        let t = seconds(timeout, "timeout")?;
        let opts = crate::connect_options(ca, cert, key, token, token_file)?;
        let url = url.to_string();
        py.detach(move || Inner::connect_with(&url, t, opts))
            .map(Participant::new)
            .map_err(py_err)
    }

    /// Connects with the windows on zenoh: control over gRPC at `url`, the window exchange as
    /// zenoh puts to and from the server's `endpoint` (e.g. `tcp/127.0.0.1:7447`).
    /// The same keyword arguments as `connect` (the token goes on every zenoh message too).
    #[staticmethod]
    #[pyo3(signature = (url, endpoint, timeout, *, ca=None, cert=None, key=None, token=None, token_file=None))]
    #[allow(clippy::too_many_arguments)]
    fn connect_zenoh(
        py: Python<'_>,
        url: &str,
        endpoint: &str,
        timeout: f64,
        ca: Option<std::path::PathBuf>,
        cert: Option<std::path::PathBuf>,
        key: Option<std::path::PathBuf>,
        token: Option<String>,
        token_file: Option<std::path::PathBuf>,
    ) -> PyResult<Participant> {
        let t = seconds(timeout, "timeout")?;
        let opts = crate::connect_options(ca, cert, key, token, token_file)?;
        let (url, endpoint) = (url.to_string(), endpoint.to_string());
        py.detach(move || Inner::connect_zenoh_with(&url, &endpoint, t, opts))
            .map(Participant::new)
            .map_err(py_err)
    }

    /// Records the handshake and every window the server accepts from now on to `path` (call
    /// before the handshake); `surfzone.replay` plays it back.
    fn record_to(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        self.with(py, |p| p.record_to(&path))
    }

    /// Opens a session from a scene whose zones take coupled data; `files` are the data files
    /// it refers to (dict name -> bytes). Without a message for `session_timeout` seconds the
    /// server fails the session and frees it.
    #[pyo3(signature = (scene_xml, files = None, name = "python", session_timeout = 60.0))]
    fn open_session(
        &self,
        py: Python<'_>,
        scene_xml: &str,
        files: Option<&Bound<'_, PyAny>>,
        name: &str,
        session_timeout: f64,
    ) -> PyResult<OpenedSession> {
        let files = data_files(files)?;
        let t = seconds(session_timeout, "session_timeout")?;
        self.with(py, |p| p.open_session(scene_xml, files, name, t))
            .map(OpenedSession)
    }

    /// Addresses a session opened elsewhere (this process restarted, a monitor).
    fn attach(&self, session: &str) -> PyResult<()> {
        let mut g = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        match g.as_mut() {
            Some(p) => {
                p.attach(session);
                Ok(())
            }
            None => Err(ProtocolError::new_err("the participant was finalized")),
        }
    }

    /// The peer's constants, clock and feedback points: `tick_seconds` the clock's tick (s),
    /// `window_ticks` ticks a window, `end_tick` the run's end; `feedback` maps a zone to the
    /// distances (m from its plane, into the fluid) where SPH reports back.
    #[pyo3(signature = (constants, tick_seconds, window_ticks, end_tick, feedback = None, participant = ""))]
    #[allow(clippy::too_many_arguments)] // the protocol's fields, as Python keyword arguments
    fn handshake(
        &self,
        py: Python<'_>,
        constants: Constants,
        tick_seconds: f64,
        window_ticks: i64,
        end_tick: i64,
        feedback: Option<&Bound<'_, PyDict>>,
        participant: &str,
    ) -> PyResult<HandshakeReply> {
        let mut points = Vec::new();
        if let Some(fb) = feedback {
            for (k, v) in fb.iter() {
                let zone: u32 = k
                    .extract()
                    .map_err(|_| PyTypeError::new_err("feedback: keys are zone numbers (int)"))?;
                points.push(proto::FeedbackPoints {
                    zone,
                    xi: floats(&v, &format!("feedback[{zone}]"))?,
                });
            }
        }
        let req = proto::HandshakeRequest {
            session: String::new(),
            constants: Some(constants.to_proto()?),
            tick_seconds,
            window_ticks,
            end_tick,
            feedback: points,
            participant: participant.into(),
        };
        self.with(py, |p| p.handshake(req)).map(HandshakeReply)
    }

    /// The session's coupled zones (their layouts as the handshake left them).
    fn zones(&self) -> PyResult<Vec<ZoneLayout>> {
        self.peek(|p| p.zones().iter().cloned().map(ZoneLayout).collect())
    }

    /// The next window's (start, end) ticks.
    fn window_span(&self) -> PyResult<(i64, i64)> {
        self.peek(|p| p.window_span())
    }

    /// Whether windows remain.
    fn is_coupling_ongoing(&self) -> PyResult<bool> {
        self.peek(|p| p.is_coupling_ongoing())
    }

    /// Sets a zone's samples for the next window: a list of `ZoneSample`, at least the
    /// window's two ends.
    fn write_zone(&self, zone: u32, samples: &Bound<'_, PyAny>) -> PyResult<()> {
        let s = self::samples(samples)?;
        let mut g = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        match g.as_mut() {
            Some(p) => {
                p.write_zone(zone, s);
                Ok(())
            }
            None => Err(ProtocolError::new_err("the participant was finalized")),
        }
    }

    /// Sends the next window (the zones written since the last advance) and returns SPH's
    /// answer. With `checkpoint=True` SPH keeps the run's state at the window's start, so that
    /// `iterate()` can run the window again (implicit coupling; CPU sessions).
    #[pyo3(signature = (checkpoint = false))]
    fn advance(&self, py: Python<'_>, checkpoint: bool) -> PyResult<WindowOutput> {
        self.with(py, |p| {
            if checkpoint {
                p.advance_checkpointed()
            } else {
                p.advance()
            }
        })
        .map(WindowOutput)
    }

    /// Runs the window sent last again from the state SPH kept at its start (it was sent with
    /// `advance(checkpoint=True)`), with the zones written since: the next iteration of an
    /// implicit coupling. Its span is `last_span()`; the next `advance` accepts it.
    fn iterate(&self, py: Python<'_>) -> PyResult<WindowOutput> {
        self.with(py, |p| p.iterate()).map(WindowOutput)
    }

    /// The (start, end) ticks of the window sent last (the one `iterate` runs again), or None.
    fn last_span(&self) -> PyResult<Option<(i64, i64)>> {
        self.peek(|p| p.last_span())
    }

    /// Re-sends the last window after a failure; the server answers it once, from its record
    /// if it already ran it.
    fn resend(&self, py: Python<'_>) -> PyResult<WindowOutput> {
        self.with(py, |p| p.resend()).map(WindowOutput)
    }

    /// Drops the connection and connects again (same session).
    fn reconnect(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |p| p.reconnect())
    }

    /// The session's state on the server.
    fn state(&self, py: Python<'_>) -> PyResult<SessionState> {
        self.with(py, |p| p.state()).map(SessionState)
    }

    /// Closes the session (the server writes its records and frees it); the participant is
    /// done after it.
    fn finalize(&self, py: Python<'_>) -> PyResult<SessionState> {
        py.detach(|| {
            let taken = self.inner.lock().unwrap_or_else(|e| e.into_inner()).take();
            match taken {
                Some(p) => p.finalize().map(SessionState).map_err(py_err),
                None => Err(ProtocolError::new_err("the participant was finalized")),
            }
        })
    }

    /// The session this participant talks to.
    #[getter]
    fn session(&self) -> PyResult<String> {
        self.peek(|p| p.session().to_string())
    }
    /// The index of the window `advance` sends next.
    #[getter]
    fn window(&self) -> PyResult<u64> {
        self.peek(|p| p.window())
    }
    #[getter]
    fn window_ticks(&self) -> PyResult<i64> {
        self.peek(|p| p.window_ticks())
    }
    #[getter]
    fn tick_seconds(&self) -> PyResult<f64> {
        self.peek(|p| p.tick_seconds())
    }
}

/// Plays a recording (from `Participant.record_to`) against a server through the Rust SDK:
/// opens a session from `scene_xml`, repeats the handshake and every window; returns SPH's
/// answers.
#[pyfunction]
#[pyo3(signature = (url, scene_xml, recording, timeout = 60.0))]
pub fn replay(
    py: Python<'_>,
    url: &str,
    scene_xml: &str,
    recording: &Recording,
    timeout: f64,
) -> PyResult<Vec<WindowOutput>> {
    let t = seconds(timeout, "timeout")?;
    let rec = recording.0.clone();
    py.detach(|| surfzone_client::replay::replay(url, scene_xml, &rec, t))
        .map(|v| v.into_iter().map(WindowOutput).collect())
        .map_err(py_err)
}
