//! The command-line client of a running server: `surfzone submit|status|watch|fetch|cancel|health
//! --server URL` (with `--ca`, `--token-file`, a client certificate: [`Target`]).

use crate::error::{CliError, io_err};
use std::cell::RefCell;
use std::path::Path;
use std::time::Duration;
use surfzone_client::{JobsClient, proto};

/// How long the client waits for any one answer.
const TIMEOUT: Duration = Duration::from_secs(30);

/// A server and how to reach it.
#[derive(Debug, Clone)]
pub struct Target {
    pub url: String,
    pub opts: surfzone_client::ConnectOptions,
}

fn client(server: &Target) -> Result<JobsClient, CliError> {
    JobsClient::connect_with(&server.url, TIMEOUT, server.opts.clone()).map_err(|e| CliError::Other(e.to_string()))
}

/// `health`: the server's health service; exit 0 while it is SERVING (a container's probe).
pub fn health(server: &Target, json: bool) -> Result<(), CliError> {
    let status =
        surfzone_client::health(&server.url, TIMEOUT, &server.opts).map_err(|e| CliError::Other(e.to_string()))?;
    if json {
        crate::outln!("{}", serde_json::json!({ "status": status }));
    } else {
        crate::outln!("{status}");
    }
    if status == "SERVING" {
        Ok(())
    } else {
        Err(CliError::Other(format!("{}: {status}", server.url)))
    }
}

fn remote(e: surfzone_client::Error) -> CliError {
    match &e {
        surfzone_client::Error::Refused {
            code: tonic::Code::InvalidArgument | tonic::Code::NotFound | tonic::Code::FailedPrecondition,
            ..
        } => CliError::BadInput(e.to_string()),
        _ => CliError::Other(e.to_string()),
    }
}

pub fn state_name(state: i32) -> &'static str {
    match proto::JobState::try_from(state) {
        Ok(proto::JobState::Queued) => "queued",
        Ok(proto::JobState::Running) => "running",
        Ok(proto::JobState::Completed) => "completed",
        Ok(proto::JobState::Failed) => "failed",
        Ok(proto::JobState::Cancelled) => "cancelled",
        _ => "unknown",
    }
}

/// A job as `status --json` prints it.
pub fn job_json(j: &proto::Job) -> serde_json::Value {
    serde_json::json!({
        "id": j.id,
        "scene": j.scene_name,
        "state": state_name(j.state),
        "time_s": j.time_s,
        "time_max_s": j.time_max_s,
        "steps": j.steps,
        "error": j.error,
        "restarts": j.restarts,
        "resumed_from_s": j.resumed_from_s,
        "submitted_at": j.submitted_at,
        "started_at": j.started_at,
        "finished_at": j.finished_at,
    })
}

fn line(j: &proto::Job) -> String {
    let mut s = format!(
        "{}  {:<9}  {}  t = {:.3} / {:.3} s, {} steps",
        j.id,
        state_name(j.state),
        j.scene_name,
        j.time_s,
        j.time_max_s,
        j.steps
    );
    if j.restarts > 0 {
        s.push_str(&format!(", restarted {}×", j.restarts));
    }
    if let Some(t) = j.resumed_from_s {
        s.push_str(&format!(", resumed from t = {t:.3} s"));
    }
    if !j.error.is_empty() {
        s.push_str(&format!(" — {}", j.error));
    }
    s
}

/// `submit SCENE`: sends the scene and every data file it names (read beside it).
pub fn submit(server: &Target, scene: &Path, tmax: Option<f64>, tout: Option<f64>, json: bool) -> Result<(), CliError> {
    let text = std::fs::read_to_string(scene).map_err(|e| io_err(scene, e))?;
    let dir = scene.parent().map(Path::to_path_buf).unwrap_or_default();
    let files: RefCell<Vec<proto::DataFile>> = RefCell::new(Vec::new());
    let resolve = |name: &str| -> Result<Vec<u8>, String> {
        let p = dir.join(name);
        let bytes = std::fs::read(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        let mut f = files.borrow_mut();
        if !f.iter().any(|x| x.name == name) {
            f.push(proto::DataFile {
                name: name.into(),
                content: bytes.clone(),
            });
        }
        Ok(bytes)
    };
    // Parse here first: a scene the server would refuse fails before it is sent, and the
    // parse names the files it needs.
    surfzone_engine::Scene::from_xml_with_files(&text, &scene.display().to_string(), &resolve)?;
    let name = scene
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene.xml".into());
    let id = client(server)?
        .submit(proto::SubmitRequest {
            scene_name: name,
            scene_xml: text,
            files: files.into_inner(),
            tmax: tmax.unwrap_or(0.0),
            tout: tout.unwrap_or(0.0),
        })
        .map_err(remote)?;
    if json {
        outln!("{}", serde_json::json!({ "id": id }));
    } else {
        outln!("{id}");
    }
    Ok(())
}

pub fn status(server: &Target, job: Option<&str>, json: bool) -> Result<(), CliError> {
    let c = client(server)?;
    match job {
        Some(id) => {
            let j = c.status(id).map_err(remote)?;
            if json {
                outln!("{}", job_json(&j));
            } else {
                outln!("{}", line(&j));
            }
        }
        None => {
            let jobs = c.list().map_err(remote)?;
            if json {
                outln!("{}", serde_json::Value::Array(jobs.iter().map(job_json).collect()));
            } else {
                for j in &jobs {
                    outln!("{}", line(j));
                }
            }
        }
    }
    Ok(())
}

/// `watch JOB`: progress lines until the job ends; exits non-zero unless it completed.
pub fn watch(server: &Target, job: &str, json: bool) -> Result<(), CliError> {
    let c = client(server)?;
    let last = c
        .watch(job, |j| {
            if json {
                outln!("{}", job_json(j));
            } else {
                outln!("{}", line(j));
            }
        })
        .map_err(remote)?;
    match state_name(last.state) {
        "completed" => Ok(()),
        s => Err(CliError::Other(format!("job {job} ended {s}: {}", last.error))),
    }
}

pub fn fetch(server: &Target, job: &str, out: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let (files, bytes) = client(server)?.fetch(job, out).map_err(remote)?;
    outln!("{files} files, {bytes} bytes written to {}", out.display());
    Ok(())
}

pub fn cancel(server: &Target, job: &str, json: bool) -> Result<(), CliError> {
    let j = client(server)?.cancel(job).map_err(remote)?;
    if json {
        outln!("{}", job_json(&j));
    } else {
        outln!("{}", line(&j));
    }
    Ok(())
}
