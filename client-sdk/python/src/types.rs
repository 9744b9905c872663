//! The protocol's messages as Python classes (the proto files' fields, arrays as NumPy).

use crate::convert::{array, floats};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use surfzone_client::proto;

/// A bool as Python prints it.
fn py_bool(b: bool) -> &'static str {
    if b { "True" } else { "False" }
}

fn datum_name(d: i32) -> &'static str {
    match proto::VerticalDatum::try_from(d) {
        Ok(proto::VerticalDatum::Bed) => "bed",
        Ok(proto::VerticalDatum::Swl) => "swl",
        _ => "unspecified",
    }
}

fn datum_value(name: &str) -> PyResult<i32> {
    match name {
        "unspecified" => Ok(proto::VerticalDatum::Unspecified as i32),
        "bed" => Ok(proto::VerticalDatum::Bed as i32),
        "swl" => Ok(proto::VerticalDatum::Swl as i32),
        other => Err(PyValueError::new_err(format!(
            "datum must be 'bed', 'swl' or 'unspecified', got {other:?}"
        ))),
    }
}

/// The constants both peers must agree on (SI units); the handshake refuses a mismatch.
/// `x_offset` and `datum` map the wave model's frame to the scene's: x_sph = x_model + x_offset,
/// z measured from the bed (`"bed"`) or the still water level (`"swl"`).
#[pyclass(module = "surfzone", get_all, set_all, from_py_object)]
#[derive(Clone, Debug)]
pub struct Constants {
    pub g: f64,
    pub rho0: f64,
    pub depth: f64,
    pub swl: f64,
    pub x_offset: f64,
    pub datum: String,
}

#[pymethods]
impl Constants {
    #[new]
    #[pyo3(signature = (g, rho0, depth, swl, x_offset = 0.0, datum = "unspecified".to_string()))]
    fn new(g: f64, rho0: f64, depth: f64, swl: f64, x_offset: f64, datum: String) -> PyResult<Constants> {
        datum_value(&datum)?;
        Ok(Constants {
            g,
            rho0,
            depth,
            swl,
            x_offset,
            datum,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Constants(g={}, rho0={}, depth={}, swl={}, x_offset={}, datum={:?})",
            self.g, self.rho0, self.depth, self.swl, self.x_offset, self.datum
        )
    }
}

impl Constants {
    pub(crate) fn from_proto(c: &proto::Constants) -> Constants {
        let f = c.frame.unwrap_or_default();
        Constants {
            g: c.g,
            rho0: c.rho0,
            depth: c.depth,
            swl: c.swl,
            x_offset: f.x_offset,
            datum: datum_name(f.datum).into(),
        }
    }

    pub(crate) fn to_proto(&self) -> PyResult<proto::Constants> {
        Ok(proto::Constants {
            g: self.g,
            rho0: self.rho0,
            depth: self.depth,
            swl: self.swl,
            frame: Some(proto::Frame {
                x_offset: self.x_offset,
                datum: datum_value(&self.datum)?,
            }),
        })
    }
}

/// The grid on which a zone takes its data (see the proto's `ZoneLayout`): η at each `eta_xi`;
/// u and w at each (`velocity_xi`, `section`, `z`), row-major, `velocity_shape` long.
#[pyclass(module = "surfzone", frozen)]
#[derive(Clone, Debug)]
pub struct ZoneLayout(pub proto::ZoneLayout);

#[pymethods]
impl ZoneLayout {
    #[getter]
    fn zone(&self) -> u32 {
        self.0.zone
    }
    #[getter]
    fn name(&self) -> &str {
        &self.0.name
    }
    /// A point on the zone's plane (SPH coordinates, m).
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        (self.0.origin_x, self.0.origin_y, self.0.origin_z)
    }
    /// The plane's inward unit normal (into the SPH fluid).
    #[getter]
    fn normal(&self) -> (f64, f64, f64) {
        (self.0.normal_x, self.0.normal_y, self.0.normal_z)
    }
    /// Positions along the zone's tangent (m from its origin); empty in 2D.
    #[getter]
    fn section<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.section)
    }
    /// The levels (SPH scene z, absolute).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.z)
    }
    /// Distances along the normal where η is wanted, increasing.
    #[getter]
    fn eta_xi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.eta_xi)
    }
    /// Distances along the normal where u and w are wanted (behind the plane: ≤ 0); the plane
    /// alone (`[0.0]`) when the proto's list is empty.
    #[getter]
    fn velocity_xi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        if self.0.velocity_xi.is_empty() {
            array(py, &[0.0])
        } else {
            array(py, &self.0.velocity_xi)
        }
    }
    /// (positions along the normal, section points, levels): the shape of a sample's u and w.
    #[getter]
    fn velocity_shape(&self) -> (usize, usize, usize) {
        (
            self.0.velocity_xi.len().max(1),
            self.0.section.len().max(1),
            self.0.z.len(),
        )
    }
    #[getter]
    fn takes_eta(&self) -> bool {
        self.0.takes_eta
    }
    #[getter]
    fn takes_w(&self) -> bool {
        self.0.takes_w
    }
    /// The zone's absorbing correction rate c/d (1/s); 0 without one.
    #[getter]
    fn absorbing_rate(&self) -> f64 {
        self.0.absorbing_rate
    }
    fn __repr__(&self) -> String {
        format!(
            "ZoneLayout(zone={}, name={:?}, eta_xi={}, velocity_shape={:?}, takes_eta={}, takes_w={})",
            self.0.zone,
            self.0.name,
            self.0.eta_xi.len(),
            self.velocity_shape(),
            py_bool(self.0.takes_eta),
            py_bool(self.0.takes_w)
        )
    }
}

/// One time sample of a zone: η at each `eta_xi`, u and w at each (velocity_xi, section, z)
/// (any array shape, read in C order; w may be omitted where the zone does not take it).
#[pyclass(module = "surfzone", frozen)]
#[derive(Clone, Debug)]
pub struct ZoneSample(pub proto::ZoneSample);

#[pymethods]
impl ZoneSample {
    #[new]
    #[pyo3(signature = (tick, eta, u, w = None))]
    fn new(
        tick: i64,
        eta: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
        w: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<ZoneSample> {
        Ok(ZoneSample(proto::ZoneSample {
            tick,
            eta: floats(eta, "ZoneSample.eta")?,
            u: floats(u, "ZoneSample.u")?,
            w: match w {
                Some(w) if !w.is_none() => floats(w, "ZoneSample.w")?,
                _ => Vec::new(),
            },
        }))
    }
    #[getter]
    fn tick(&self) -> i64 {
        self.0.tick
    }
    #[getter]
    fn eta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.eta)
    }
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.u)
    }
    #[getter]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.w)
    }
    fn __repr__(&self) -> String {
        format!(
            "ZoneSample(tick={}, eta=[{} values], u=[{} values], w=[{} values])",
            self.0.tick,
            self.0.eta.len(),
            self.0.u.len(),
            self.0.w.len()
        )
    }
}

fn layouts(zones: &[proto::ZoneLayout]) -> Vec<ZoneLayout> {
    zones.iter().cloned().map(ZoneLayout).collect()
}

/// What `open_session` returns: the session's id, the server's constants (from the scene) and
/// the coupled zones' layouts.
#[pyclass(module = "surfzone", frozen)]
pub struct OpenedSession(pub proto::OpenSessionReply);

#[pymethods]
impl OpenedSession {
    #[getter]
    fn session(&self) -> &str {
        &self.0.session
    }
    #[getter]
    fn constants(&self) -> Constants {
        Constants::from_proto(&self.0.constants.unwrap_or_default())
    }
    #[getter]
    fn zones(&self) -> Vec<ZoneLayout> {
        layouts(&self.0.zones)
    }
    fn __repr__(&self) -> String {
        format!(
            "OpenedSession(session={:?}, zones={})",
            self.0.session,
            self.0.zones.len()
        )
    }
}

/// The server's answer to the handshake: the run's windows and the zones' final layouts.
#[pyclass(module = "surfzone", frozen)]
pub struct HandshakeReply(pub proto::HandshakeReply);

#[pymethods]
impl HandshakeReply {
    #[getter]
    fn zones(&self) -> Vec<ZoneLayout> {
        layouts(&self.0.zones)
    }
    #[getter]
    fn window_ticks(&self) -> i64 {
        self.0.window_ticks
    }
    #[getter]
    fn end_tick(&self) -> i64 {
        self.0.end_tick
    }
    /// How many windows the run has.
    #[getter]
    fn windows(&self) -> u64 {
        self.0.windows
    }
    #[getter]
    fn leader(&self) -> &str {
        &self.0.leader
    }
    fn __repr__(&self) -> String {
        format!(
            "HandshakeReply(windows={}, window_ticks={}, end_tick={}, leader={:?})",
            self.0.windows, self.0.window_ticks, self.0.end_tick, self.0.leader
        )
    }
}

/// SPH's feedback on a zone at a window's end: η, and u, w at the surface, at the distances
/// `xi` from the zone's plane asked for in the handshake.
#[pyclass(module = "surfzone", frozen)]
pub struct ZoneFeedback(pub proto::ZoneFeedback);

#[pymethods]
impl ZoneFeedback {
    #[getter]
    fn zone(&self) -> u32 {
        self.0.zone
    }
    #[getter]
    fn tick(&self) -> i64 {
        self.0.tick
    }
    #[getter]
    fn xi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.xi)
    }
    #[getter]
    fn eta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.eta)
    }
    #[getter]
    fn u_surface<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.u_surface)
    }
    #[getter]
    fn w_surface<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.w_surface)
    }
    fn __repr__(&self) -> String {
        format!(
            "ZoneFeedback(zone={}, tick={}, points={})",
            self.0.zone,
            self.0.tick,
            self.0.xi.len()
        )
    }
}

/// A zone's particle and mass counts over a window.
#[pyclass(module = "surfzone", frozen)]
pub struct ZoneDiagnostics(pub proto::ZoneDiagnostics);

#[pymethods]
impl ZoneDiagnostics {
    #[getter]
    fn zone(&self) -> u32 {
        self.0.zone
    }
    #[getter]
    fn to_fluid(&self) -> u64 {
        self.0.to_fluid
    }
    #[getter]
    #[allow(clippy::wrong_self_convention)] // the proto's field name
    fn from_fluid(&self) -> u64 {
        self.0.from_fluid
    }
    #[getter]
    fn created(&self) -> u64 {
        self.0.created
    }
    #[getter]
    fn removed(&self) -> u64 {
        self.0.removed
    }
    #[getter]
    fn mass_in_kg(&self) -> f64 {
        self.0.mass_in_kg
    }
    #[getter]
    fn mass_out_kg(&self) -> f64 {
        self.0.mass_out_kg
    }
    #[getter]
    fn eta_mismatch(&self) -> f64 {
        self.0.eta_mismatch
    }
}

/// SPH's answer to a window: feedback per zone, diagnostics per zone, gauges by name.
#[pyclass(module = "surfzone", frozen)]
pub struct WindowOutput(pub proto::WindowOutput);

#[pymethods]
impl WindowOutput {
    #[getter]
    fn session(&self) -> &str {
        &self.0.session
    }
    #[getter]
    fn window(&self) -> u64 {
        self.0.window
    }
    #[getter]
    fn attempt(&self) -> u32 {
        self.0.attempt
    }
    #[getter]
    fn start_tick(&self) -> i64 {
        self.0.start_tick
    }
    #[getter]
    fn end_tick(&self) -> i64 {
        self.0.end_tick
    }
    /// Whether this was the run's last window.
    #[getter(r#final)]
    fn is_final(&self) -> bool {
        self.0.r#final
    }
    #[getter]
    fn iteration(&self) -> u32 {
        self.0.iteration
    }
    /// zone → `ZoneFeedback`.
    #[getter]
    fn feedback<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in &self.0.feedback {
            d.set_item(f.zone, ZoneFeedback(f.clone()))?;
        }
        Ok(d)
    }
    /// zone → `ZoneDiagnostics`.
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in &self.0.diagnostics {
            d.set_item(f.zone, ZoneDiagnostics(*f))?;
        }
        Ok(d)
    }
    /// gauge name → value at the window's end (m for SWL gauges).
    #[getter]
    fn gauges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for g in &self.0.gauges {
            d.set_item(&g.name, g.value)?;
        }
        Ok(d)
    }
    #[getter]
    fn sph_steps(&self) -> u64 {
        self.0.sph_steps
    }
    #[getter]
    fn sph_seconds(&self) -> f64 {
        self.0.sph_seconds
    }
    /// Whether the server answered from its record (a re-sent window it had already run).
    #[getter]
    fn replayed(&self) -> bool {
        self.0.replayed
    }
    fn __repr__(&self) -> String {
        format!(
            "WindowOutput(window={}, ticks=[{}, {}], final={}, sph_steps={})",
            self.0.window,
            self.0.start_tick,
            self.0.end_tick,
            py_bool(self.0.r#final),
            self.0.sph_steps
        )
    }
}

/// A session's state on the server; `status` is one of "open", "ready", "running",
/// "finished", "failed", "closed".
#[pyclass(module = "surfzone", frozen)]
pub struct SessionState(pub proto::SessionState);

#[pymethods]
impl SessionState {
    #[getter]
    fn session(&self) -> &str {
        &self.0.session
    }
    #[getter]
    fn status(&self) -> &'static str {
        use proto::SessionStatus as S;
        match S::try_from(self.0.status) {
            Ok(S::Open) => "open",
            Ok(S::Ready) => "ready",
            Ok(S::Running) => "running",
            Ok(S::Finished) => "finished",
            Ok(S::Failed) => "failed",
            Ok(S::Closed) => "closed",
            _ => "unspecified",
        }
    }
    #[getter]
    fn windows_done(&self) -> u64 {
        self.0.windows_done
    }
    #[getter]
    fn tick(&self) -> i64 {
        self.0.tick
    }
    #[getter]
    fn time_s(&self) -> f64 {
        self.0.time_s
    }
    #[getter]
    fn error(&self) -> &str {
        &self.0.error
    }
    #[getter]
    fn sph_steps(&self) -> u64 {
        self.0.sph_steps
    }
    fn __repr__(&self) -> String {
        format!(
            "SessionState(session={:?}, status={:?}, windows_done={}, time_s={})",
            self.0.session,
            self.status(),
            self.0.windows_done,
            self.0.time_s
        )
    }
}

/// A window as a recording holds it (what the server accepted).
#[pyclass(module = "surfzone", frozen)]
pub struct RecordedWindow(pub proto::WindowInput);

#[pymethods]
impl RecordedWindow {
    #[getter]
    fn window(&self) -> u64 {
        self.0.window
    }
    #[getter]
    fn start_tick(&self) -> i64 {
        self.0.start_tick
    }
    #[getter]
    fn end_tick(&self) -> i64 {
        self.0.end_tick
    }
    /// zone → the samples sent for it.
    #[getter]
    fn zones<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for z in &self.0.zones {
            let s: Vec<ZoneSample> = z.samples.iter().cloned().map(ZoneSample).collect();
            d.set_item(z.zone, s)?;
        }
        Ok(d)
    }
}

/// A recording written by `Participant.record_to`: the handshake and every accepted window.
#[pyclass(module = "surfzone", frozen)]
pub struct Recording(pub surfzone_client::replay::Recording);

#[pymethods]
impl Recording {
    /// Reads a recording file.
    #[staticmethod]
    fn read(path: std::path::PathBuf) -> PyResult<Recording> {
        surfzone_client::replay::Recording::read(&path)
            .map(Recording)
            .map_err(crate::py_err)
    }
    #[getter]
    fn windows(&self) -> Vec<RecordedWindow> {
        self.0.windows.iter().cloned().map(RecordedWindow).collect()
    }
    #[getter]
    fn tick_seconds(&self) -> f64 {
        self.0.handshake.tick_seconds
    }
    #[getter]
    fn window_ticks(&self) -> i64 {
        self.0.handshake.window_ticks
    }
    #[getter]
    fn end_tick(&self) -> i64 {
        self.0.handshake.end_tick
    }
}
