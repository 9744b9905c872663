//! What one caller may ask of the server: every limit a `serve` flag (its name the flag's), each
//! refusal `RESOURCE_EXHAUSTED` naming the flag, the value asked for and the limit.

use surfzone_engine::Scene;
use surfzone_proto::v1 as pb;
use tonic::Status;

/// The server's limits (`surfzone serve --max-…`).
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// `--max-scene-bytes`: a scene's XML.
    pub scene_bytes: usize,
    /// `--max-data-files`: data files sent with one scene.
    pub data_files: usize,
    /// `--max-data-file-bytes`: one data file.
    pub data_file_bytes: usize,
    /// `--max-data-bytes`: all the data files of one scene.
    pub data_bytes: usize,
    /// `--max-message-bytes`: one gRPC message, decoded.
    pub message_bytes: usize,
    /// `--max-particles`: particles of a job's or session's scene (fluid and boundary); the
    /// reader refuses a clip box of more than 32 times as many lattice nodes (2 bytes each)
    /// before it allocates them.
    pub particles: usize,
    /// `--max-sim-time`: simulated seconds of a job (TimeMax or `--tmax`) or session.
    pub sim_time_s: f64,
    /// `--max-job-disk-bytes`: a job's output folder, checked at every output event.
    pub job_disk_bytes: u64,
    /// `--max-queued-per-tenant`: one tenant's jobs queued or running.
    pub queued_per_tenant: usize,
    /// `--max-sessions-per-tenant`: one tenant's open coupling sessions.
    pub sessions_per_tenant: usize,
    /// `--max-sessions`: open coupling sessions in all.
    pub sessions: usize,
    /// `--max-windows-per-second`: window exchanges one session may ask for per second
    /// (a burst of as many is allowed).
    pub windows_per_second: f64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            scene_bytes: 8 << 20,
            data_files: 64,
            data_file_bytes: 64 << 20,
            data_bytes: 128 << 20,
            message_bytes: 160 << 20,
            particles: 4_000_000,
            sim_time_s: 3600.0,
            job_disk_bytes: 20 << 30,
            queued_per_tenant: 64,
            sessions_per_tenant: 8,
            sessions: 32,
            windows_per_second: 200.0,
        }
    }
}

fn exhausted(flag: &str, what: String) -> Status {
    Status::resource_exhausted(format!("{flag}: {what}"))
}

/// A data file's name as a job folder may hold it: one plain component, no `..`, no
/// separator (`/` or `\`), no NUL or control character, no leading dot-only name.
pub fn check_file_name(name: &str) -> Result<(), String> {
    let bad = name.is_empty()
        || name == "."
        || name == ".."
        || name.len() > 255
        || name.chars().any(|c| c == '/' || c == '\\' || c.is_control())
        || name.contains(':');
    if bad {
        Err(format!(
            "{name:?} must be a plain file name: no folder, no '..', no '/', '\\\\' or ':', no control character"
        ))
    } else {
        Ok(())
    }
}

impl Limits {
    /// The sizes and names of a scene and its files, before anything is parsed.
    pub fn check_inputs(&self, scene_xml: &str, files: &[pb::DataFile]) -> Result<(), Status> {
        if scene_xml.len() > self.scene_bytes {
            return Err(exhausted(
                "--max-scene-bytes",
                format!(
                    "the scene has {} bytes, the limit is {}",
                    scene_xml.len(),
                    self.scene_bytes
                ),
            ));
        }
        if files.len() > self.data_files {
            return Err(exhausted(
                "--max-data-files",
                format!("{} data files sent, the limit is {}", files.len(), self.data_files),
            ));
        }
        let mut total = 0usize;
        for (i, f) in files.iter().enumerate() {
            check_file_name(&f.name).map_err(|e| Status::invalid_argument(format!("files[{i}].name: {e}")))?;
            if files[..i].iter().any(|g| g.name == f.name) {
                return Err(Status::invalid_argument(format!(
                    "files[{i}].name: {:?} sent twice",
                    f.name
                )));
            }
            if f.content.len() > self.data_file_bytes {
                return Err(exhausted(
                    "--max-data-file-bytes",
                    format!(
                        "files[{i}] ({}) has {} bytes, the limit is {}",
                        f.name,
                        f.content.len(),
                        self.data_file_bytes
                    ),
                ));
            }
            total += f.content.len();
        }
        if total > self.data_bytes {
            return Err(exhausted(
                "--max-data-bytes",
                format!(
                    "the data files have {total} bytes together, the limit is {}",
                    self.data_bytes
                ),
            ));
        }
        Ok(())
    }

    /// The lattice nodes the scene reader may allocate for one scene.
    pub fn lattice_nodes(&self) -> usize {
        self.particles.saturating_mul(32).max(1)
    }

    /// A scene reader's error, as the server answers it: a lattice over [`Self::lattice_nodes`]
    /// is `--max-particles`' refusal, anything else the scene's own error.
    pub fn read_error(&self, e: impl std::fmt::Display) -> Status {
        let text = e.to_string();
        if text.contains(surfzone_engine::scene::LATTICE_TOO_LARGE) {
            exhausted(
                "--max-particles",
                format!(
                    "{text} (the reader allows 32 lattice nodes per particle of the limit, {})",
                    self.particles
                ),
            )
        } else {
            Status::invalid_argument(format!("scene_xml: {text}"))
        }
    }

    /// A read scene's particle count.
    pub fn check_particles(&self, scene: &Scene) -> Result<(), Status> {
        let n = scene.particles.len();
        if n > self.particles {
            return Err(exhausted(
                "--max-particles",
                format!("the scene has {n} particles, the limit is {}", self.particles),
            ));
        }
        Ok(())
    }

    /// The simulated seconds a job (TimeMax or its `--tmax`) or a session (its handshake's
    /// end) asks for.
    pub fn check_time(&self, t: f64) -> Result<(), Status> {
        if t.is_nan() || t > self.sim_time_s {
            return Err(exhausted(
                "--max-sim-time",
                format!("{t} s of simulated time asked for, the limit is {} s", self.sim_time_s),
            ));
        }
        Ok(())
    }

    /// A job's queue share for its tenant (`queued`: its jobs queued or running now).
    pub fn check_queue(&self, tenant: &str, queued: usize) -> Result<(), Status> {
        if queued >= self.queued_per_tenant {
            return Err(exhausted(
                "--max-queued-per-tenant",
                format!(
                    "tenant {tenant:?} has {queued} jobs queued or running, the limit is {}",
                    self.queued_per_tenant
                ),
            ));
        }
        Ok(())
    }

    /// A new session (`of_tenant`: the tenant's open sessions; `all`: every tenant's).
    pub fn check_sessions(&self, tenant: &str, of_tenant: usize, all: usize) -> Result<(), Status> {
        if of_tenant >= self.sessions_per_tenant {
            return Err(exhausted(
                "--max-sessions-per-tenant",
                format!(
                    "tenant {tenant:?} has {of_tenant} sessions open, the limit is {}",
                    self.sessions_per_tenant
                ),
            ));
        }
        if all >= self.sessions {
            return Err(exhausted(
                "--max-sessions",
                format!("{all} sessions are open, the limit is {}", self.sessions),
            ));
        }
        Ok(())
    }

    /// The message a [`Self::check_disk`] failure gives.
    pub fn disk_error(&self, used: u64) -> String {
        format!(
            "--max-job-disk-bytes: the output folder holds {used} bytes, the limit is {}: the job stopped, its output kept",
            self.job_disk_bytes
        )
    }
}

/// tonic's refusal of a message over `max_decoding_message_size` (`OUT_OF_RANGE`, "decoded
/// message length too large") answered as the other limits are: `RESOURCE_EXHAUSTED` naming
/// `--max-message-bytes`. A layer over the server's responses; a refusal is trailers-only, so
/// its status is in the response's headers.
pub fn name_message_limit(
    mut resp: tonic::codegen::http::Response<tonic::body::Body>,
) -> tonic::codegen::http::Response<tonic::body::Body> {
    let h = resp.headers_mut();
    let too_large = h.get("grpc-status").is_some_and(|v| v == "11")
        && h.get("grpc-message").and_then(|v| v.to_str().ok()).is_some_and(|m| {
            m.contains("decoded%20message%20length%20too%20large") || m.contains("decoded message length too large")
        });
    if too_large {
        let msg = h
            .get("grpc-message")
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
            .replace("Error,%20decoded", "decoded")
            .replace("Error, decoded", "decoded");
        if let Ok(v) = format!("--max-message-bytes:%20{msg}").parse() {
            h.insert("grpc-message", v);
            h.insert("grpc-status", tonic::codegen::http::HeaderValue::from_static("8"));
        }
    }
    resp
}

/// A token bucket: `rate` a second, bursts of up to `rate` (at least 1).
#[derive(Debug)]
pub struct Bucket {
    rate: f64,
    level: f64,
    at: std::time::Instant,
}

impl Bucket {
    pub fn new(rate: f64) -> Bucket {
        Bucket {
            rate,
            level: rate.max(1.0),
            at: std::time::Instant::now(),
        }
    }

    /// Takes one; false when the bucket is empty.
    pub fn take(&mut self) -> bool {
        let now = std::time::Instant::now();
        let dt = now.duration_since(self.at).as_secs_f64();
        self.at = now;
        self.level = (self.level + dt * self.rate).min(self.rate.max(1.0));
        if self.level >= 1.0 {
            self.level -= 1.0;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_that_leave_the_folder_are_refused() {
        for bad in [
            "",
            ".",
            "..",
            "../x.csv",
            "/etc/passwd",
            "a/b.csv",
            "a\\b.csv",
            "c:x",
            "x\u{0}y",
            "a\nb",
        ] {
            assert!(check_file_name(bad).is_err(), "{bad:?}");
        }
        for good in ["series.csv", "..hidden", "a.b.c", "wave data.csv"] {
            assert!(check_file_name(good).is_ok(), "{good:?}");
        }
    }

    #[test]
    fn a_bucket_allows_its_burst_then_its_rate() {
        let mut b = Bucket::new(5.0);
        let n = (0..20).filter(|_| b.take()).count();
        assert_eq!(n, 5);
    }
}
