//! `surfzone.Jobs`: the jobs service (submit a scene with its files, list, status, watch,
//! cancel, fetch the output folder), the Rust SDK's `JobsClient` call for call.

use crate::participant_files as data_files;
use crate::{py_err, seconds};
use pyo3::prelude::*;
use std::sync::Mutex;
use surfzone_client::proto;

/// A job as the server reports it; `state` is one of "queued", "running", "completed",
/// "failed", "cancelled".
#[pyclass(module = "surfzone", frozen)]
pub struct Job(pub proto::Job);

#[pymethods]
impl Job {
    #[getter]
    fn id(&self) -> &str {
        &self.0.id
    }
    #[getter]
    fn scene_name(&self) -> &str {
        &self.0.scene_name
    }
    #[getter]
    fn state(&self) -> &'static str {
        use proto::JobState as S;
        match S::try_from(self.0.state) {
            Ok(S::Queued) => "queued",
            Ok(S::Running) => "running",
            Ok(S::Completed) => "completed",
            Ok(S::Failed) => "failed",
            Ok(S::Cancelled) => "cancelled",
            _ => "unspecified",
        }
    }
    /// Whether the job has ended (completed, failed or cancelled).
    #[getter]
    fn is_terminal(&self) -> bool {
        surfzone_client::is_terminal(self.0.state)
    }
    /// Simulated time reached (s).
    #[getter]
    fn time_s(&self) -> f64 {
        self.0.time_s
    }
    /// The scene's TimeMax (s).
    #[getter]
    fn time_max_s(&self) -> f64 {
        self.0.time_max_s
    }
    #[getter]
    fn steps(&self) -> u64 {
        self.0.steps
    }
    #[getter]
    fn error(&self) -> &str {
        &self.0.error
    }
    /// Unix seconds.
    #[getter]
    fn submitted_at(&self) -> f64 {
        self.0.submitted_at
    }
    #[getter]
    fn started_at(&self) -> f64 {
        self.0.started_at
    }
    #[getter]
    fn finished_at(&self) -> f64 {
        self.0.finished_at
    }
    /// How many times the job was interrupted (a server stopped or killed) and run on.
    #[getter]
    fn restarts(&self) -> u32 {
        self.0.restarts
    }
    /// The simulated time its last resumption started from (None: it never resumed).
    #[getter]
    fn resumed_from_s(&self) -> Option<f64> {
        self.0.resumed_from_s
    }
    fn __repr__(&self) -> String {
        format!(
            "Job(id={:?}, scene_name={:?}, state={:?}, time_s={}, steps={})",
            self.0.id,
            self.0.scene_name,
            self.state(),
            self.0.time_s,
            self.0.steps
        )
    }
}

/// A client of a server's jobs service. Each call waits at most the `timeout` given to
/// `connect` (a watch: between two updates).
#[pyclass(module = "surfzone")]
pub struct Jobs {
    inner: Mutex<surfzone_client::JobsClient>,
}

impl Jobs {
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&surfzone_client::JobsClient) -> Result<T, surfzone_client::Error> + Send,
    ) -> PyResult<T> {
        py.detach(|| f(&self.inner.lock().unwrap_or_else(|e| e.into_inner())).map_err(py_err))
    }
}

#[pymethods]
impl Jobs {
    /// The same keyword arguments as `Participant.connect`.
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
    ) -> PyResult<Jobs> {
        let t = seconds(timeout, "timeout")?;
        let opts = crate::connect_options(ca, cert, key, token, token_file)?;
        let url = url.to_string();
        py.detach(move || surfzone_client::JobsClient::connect_with(&url, t, opts))
            .map(|c| Jobs { inner: Mutex::new(c) })
            .map_err(py_err)
    }

    /// Submits a scene (its text, the file name whose stem names the job, the data files it
    /// refers to as a dict name -> bytes); `tmax`/`tout` override the scene's (0: keep).
    /// Returns the job's id.
    #[pyo3(signature = (scene_xml, scene_name = "scene.xml", files = None, tmax = 0.0, tout = 0.0))]
    fn submit(
        &self,
        py: Python<'_>,
        scene_xml: &str,
        scene_name: &str,
        files: Option<&Bound<'_, PyAny>>,
        tmax: f64,
        tout: f64,
    ) -> PyResult<String> {
        let req = proto::SubmitRequest {
            scene_name: scene_name.into(),
            scene_xml: scene_xml.into(),
            files: data_files(files)?,
            tmax,
            tout,
        };
        self.with(py, |c| c.submit(req))
    }

    fn status(&self, py: Python<'_>, id: &str) -> PyResult<Job> {
        self.with(py, |c| c.status(id)).map(Job)
    }

    fn list(&self, py: Python<'_>) -> PyResult<Vec<Job>> {
        self.with(py, |c| c.list()).map(|v| v.into_iter().map(Job).collect())
    }

    fn cancel(&self, py: Python<'_>, id: &str) -> PyResult<Job> {
        self.with(py, |c| c.cancel(id)).map(Job)
    }

    /// Follows a job until it ends, calling `callback(job)` with each update if given;
    /// returns the last. An exception in the callback stops nothing on the server and is
    /// raised once the watch ends.
    #[pyo3(signature = (id, callback = None))]
    fn watch(&self, py: Python<'_>, id: &str, callback: Option<Py<PyAny>>) -> PyResult<Job> {
        let mut failed: Option<PyErr> = None;
        let last = self.with(py, |c| {
            c.watch(id, |job| {
                if let (Some(cb), None) = (callback.as_ref(), failed.as_ref()) {
                    Python::attach(|py| {
                        if let Err(e) = cb.call1(py, (Job(job.clone()),)) {
                            failed = Some(e);
                        }
                    });
                }
            })
        })?;
        match failed {
            Some(e) => Err(e),
            None => Ok(Job(last)),
        }
    }

    /// Writes the job's output folder under `out`; returns (files, bytes) written.
    fn fetch(&self, py: Python<'_>, id: &str, out: std::path::PathBuf) -> PyResult<(usize, u64)> {
        self.with(py, |c| c.fetch(id, &out))
    }
}
