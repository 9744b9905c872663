//! Jobs that are not lost: a submitted scene and its files are written under
//! `<data>/jobs/<id>/input/` with the job's record `job.json` before the reply; worker threads
//! run queued jobs as `surfzone run` would, into `<data>/jobs/<id>/out/`, writing a checkpoint
//! every `--checkpoint-minutes` of wall time (`out/checkpoints/`, as `surfzone run
//! --checkpoint-wall`). A graceful stop (SIGTERM, Ctrl-C) has every running job write a
//! checkpoint at its next output event and stop there. A server started on the same folder
//! lists every job again: a job it finds running (killed with its server) or suspended by a
//! stop is run on from its newest valid checkpoint (from the start where it has none), counted
//! in `restarts`, with `resumed_from_s` the simulated time it went on from.

use super::auth::{Tenant, tenant};
use super::job_files::{folder_bytes, list_files, read_no_follow};
use super::limits::Limits;
use crate::checkpoint::{self, RestartFrom};
use crate::run::{CheckpointOptions, RunControl, RunOptions, apply_overrides, run_scene};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;
use surfzone_engine::Scene;
use surfzone_proto::v1 as pb;
use surfzone_proto::v1::jobs_server::Jobs;
use tokio_stream::Stream;
use tonic::{Request, Response, Status};

/// A job's record, as `job.json` holds it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct JobRecord {
    pub id: String,
    pub scene_name: String,
    /// queued, running, completed, failed or cancelled.
    pub state: String,
    pub time_s: f64,
    pub time_max_s: f64,
    pub steps: u64,
    pub error: String,
    pub submitted_at: f64,
    pub started_at: f64,
    pub finished_at: f64,
    pub restarts: u32,
    /// The simulated time the last resumption went on from (None: never resumed).
    #[serde(default)]
    pub resumed_from_s: Option<f64>,
    pub tmax: Option<f64>,
    pub tout: Option<f64>,
    /// The data files sent with the scene (under input/).
    pub files: Vec<String>,
    /// The tenant that submitted it ("" on a server without tokens).
    #[serde(default)]
    pub tenant: String,
}

impl JobRecord {
    pub fn to_proto(&self) -> pb::Job {
        let state = match self.state.as_str() {
            "queued" => pb::JobState::Queued,
            "running" => pb::JobState::Running,
            "completed" => pb::JobState::Completed,
            "failed" => pb::JobState::Failed,
            "cancelled" => pb::JobState::Cancelled,
            _ => pb::JobState::Unspecified,
        };
        pb::Job {
            id: self.id.clone(),
            scene_name: self.scene_name.clone(),
            state: state as i32,
            time_s: self.time_s,
            time_max_s: self.time_max_s,
            steps: self.steps,
            error: self.error.clone(),
            submitted_at: self.submitted_at,
            started_at: self.started_at,
            finished_at: self.finished_at,
            restarts: self.restarts,
            resumed_from_s: self.resumed_from_s,
        }
    }

    fn terminal(&self) -> bool {
        matches!(self.state.as_str(), "completed" | "failed" | "cancelled")
    }
}

fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// Writes a file so that a crash leaves the old or the new text, never half of one.
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = path.with_extension("tmp");
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    std::fs::rename(&tmp, path)
}

struct Entry {
    record: JobRecord,
    cancel: Arc<AtomicBool>,
    /// Set by a graceful stop: checkpoint at the next output event and stop.
    suspend: Arc<AtomicBool>,
}

/// The jobs and the queue, shared by the service and the workers.
pub struct Store {
    root: PathBuf,
    jobs: Mutex<Vec<Entry>>,
    queue: Mutex<VecDeque<String>>,
    wake: Condvar,
    counter: AtomicU64,
    threads: usize,
    /// Wall-clock minutes between a running job's checkpoints (None: none but a stop's).
    checkpoint_minutes: Option<f64>,
    limits: Limits,
}

impl Store {
    /// Opens `<data>/jobs`, lists the jobs there and queues the unfinished ones again.
    pub fn open(
        data: &Path,
        threads: usize,
        checkpoint_minutes: Option<f64>,
        limits: Limits,
    ) -> Result<Arc<Store>, String> {
        let root = data.join("jobs");
        std::fs::create_dir_all(&root).map_err(|e| format!("{}: {e}", root.display()))?;
        let mut records = Vec::new();
        let dirs = std::fs::read_dir(&root).map_err(|e| format!("{}: {e}", root.display()))?;
        for d in dirs.flatten() {
            let path = d.path().join("job.json");
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            match serde_json::from_str::<JobRecord>(&text) {
                Ok(r) => records.push(r),
                Err(e) => tracing::warn!("{}: unreadable job record: {e}", path.display()),
            }
        }
        records.sort_by(|a, b| a.submitted_at.total_cmp(&b.submitted_at).then(a.id.cmp(&b.id)));
        let store = Arc::new(Store {
            root,
            jobs: Mutex::new(Vec::new()),
            queue: Mutex::new(VecDeque::new()),
            wake: Condvar::new(),
            counter: AtomicU64::new(0),
            threads,
            checkpoint_minutes,
            limits,
        });
        for mut r in records {
            if r.state == "running" {
                r.state = "queued".into();
                r.restarts += 1;
                r.error = format!(
                    "the server stopped during the run; queued again to run on from its newest checkpoint (restart {})",
                    r.restarts
                );
                tracing::info!(job = %r.id, "interrupted job queued again");
            }
            if r.state == "queued" {
                store
                    .queue
                    .lock()
                    .map_err(|_| "queue poisoned")?
                    .push_back(r.id.clone());
            }
            store.save(&r)?;
            store.jobs.lock().map_err(|_| "jobs poisoned")?.push(Entry {
                record: r,
                cancel: Arc::new(AtomicBool::new(false)),
                suspend: Arc::new(AtomicBool::new(false)),
            });
        }
        Ok(store)
    }

    fn dir(&self, id: &str) -> PathBuf {
        self.root.join(id)
    }

    fn save(&self, r: &JobRecord) -> Result<(), String> {
        let path = self.dir(&r.id).join("job.json");
        let text = serde_json::to_string_pretty(r).map_err(|e| e.to_string())?;
        write_atomic(&path, text.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
    }

    fn get(&self, id: &str) -> Option<JobRecord> {
        let jobs = self.jobs.lock().ok()?;
        jobs.iter().find(|e| e.record.id == id).map(|e| e.record.clone())
    }

    /// Job `id` if `who` may see it; another tenant's job is `NOT_FOUND`, as a job that does
    /// not exist (ids are not disclosed).
    fn get_for(&self, id: &str, who: &Tenant) -> Result<JobRecord, Status> {
        self.get(id)
            .filter(|r| who.sees(&r.tenant))
            .ok_or_else(|| Status::not_found(format!("id: no job {id:?}")))
    }

    fn update(&self, id: &str, persist: bool, f: impl FnOnce(&mut JobRecord)) -> Option<JobRecord> {
        let mut jobs = self.jobs.lock().ok()?;
        let e = jobs.iter_mut().find(|e| e.record.id == id)?;
        f(&mut e.record);
        let r = e.record.clone();
        drop(jobs);
        if persist && let Err(e) = self.save(&r) {
            tracing::error!("{e}");
        }
        Some(r)
    }

    /// Stores a submitted scene and its files, then queues it. Nothing is acknowledged before
    /// it is on disk.
    pub fn submit(&self, req: pb::SubmitRequest, who: &Tenant) -> Result<JobRecord, Status> {
        let name = Path::new(&req.scene_name)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .filter(|n| !n.is_empty() && super::limits::check_file_name(n).is_ok())
            .unwrap_or_else(|| "scene.xml".into());
        self.limits.check_inputs(&req.scene_xml, &req.files)?;
        if let Some(i) = req.files.iter().position(|f| f.name == name) {
            return Err(Status::invalid_argument(format!(
                "files[{i}].name: {name:?} is the scene's own name"
            )));
        }
        let scene = parse_bounded(&name, &req.scene_xml, &req.files, self.limits.lattice_nodes())
            .map_err(|e| self.limits.read_error(e))?;
        if let Some(why) = crate::coupled_zones::refusal(&scene, "a job") {
            return Err(Status::invalid_argument(format!("scene_xml: {why}")));
        }
        let over = |v: f64, what: &str| -> Result<Option<f64>, Status> {
            match v {
                0.0 => Ok(None),
                v if v > 0.0 && v.is_finite() => Ok(Some(v)),
                v => Err(Status::invalid_argument(format!(
                    "{what}: must be > 0 (or 0 for the scene's), got {v}"
                ))),
            }
        };
        let (tmax, tout) = (over(req.tmax, "tmax")?, over(req.tout, "tout")?);
        self.limits.check_particles(&scene)?;
        self.limits.check_time(tmax.unwrap_or(scene.params.time_max))?;
        {
            let jobs = self.jobs.lock().map_err(|_| Status::internal("jobs poisoned"))?;
            let queued = jobs
                .iter()
                .filter(|e| e.record.tenant == who.name && matches!(e.record.state.as_str(), "queued" | "running"))
                .count();
            self.limits.check_queue(&who.name, queued)?;
        }
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let id = format!("j{}-{n}", super::unix_ms());
        let input = self.dir(&id).join("input");
        let io = |e: std::io::Error| Status::internal(format!("{}: {e}", input.display()));
        std::fs::create_dir_all(&input).map_err(io)?;
        write_atomic(&input.join(&name), req.scene_xml.as_bytes()).map_err(io)?;
        for f in &req.files {
            write_atomic(&input.join(&f.name), &f.content).map_err(io)?;
        }
        let r = JobRecord {
            id: id.clone(),
            scene_name: name,
            state: "queued".into(),
            time_s: 0.0,
            time_max_s: tmax.unwrap_or(scene.params.time_max),
            steps: 0,
            error: String::new(),
            submitted_at: now(),
            started_at: 0.0,
            finished_at: 0.0,
            restarts: 0,
            resumed_from_s: None,
            tmax,
            tout,
            files: req.files.iter().map(|f| f.name.clone()).collect(),
            tenant: who.name.clone(),
        };
        self.save(&r).map_err(Status::internal)?;
        self.jobs
            .lock()
            .map_err(|_| Status::internal("jobs poisoned"))?
            .push(Entry {
                record: r.clone(),
                cancel: Arc::new(AtomicBool::new(false)),
                suspend: Arc::new(AtomicBool::new(false)),
            });
        self.queue
            .lock()
            .map_err(|_| Status::internal("queue poisoned"))?
            .push_back(id);
        self.wake.notify_one();
        tracing::info!(job = %r.id, scene = %r.scene_name, tenant = %r.tenant, "job submitted");
        Ok(r)
    }

    pub fn cancel(&self, id: &str, who: &Tenant) -> Result<JobRecord, Status> {
        let flag = {
            let jobs = self.jobs.lock().map_err(|_| Status::internal("jobs poisoned"))?;
            let e = jobs
                .iter()
                .find(|e| e.record.id == id && who.sees(&e.record.tenant))
                .ok_or_else(|| Status::not_found(format!("id: no job {id:?}")))?;
            e.cancel.clone()
        };
        flag.store(true, Ordering::Relaxed);
        let r = self
            .update(id, true, |r| {
                if r.state == "queued" {
                    r.state = "cancelled".into();
                    r.finished_at = now();
                }
            })
            .ok_or_else(|| Status::not_found(format!("id: no job {id:?}")))?;
        Ok(r)
    }

    /// Starts the worker threads.
    pub fn start_workers(self: &Arc<Self>, n: usize) {
        for k in 0..n.max(1) {
            let s = self.clone();
            let _ = std::thread::Builder::new()
                .name(format!("job-worker-{k}"))
                .spawn(move || s.worker());
        }
    }

    fn next(&self) -> Option<String> {
        let mut q = self.queue.lock().ok()?;
        loop {
            if let Some(id) = q.pop_front() {
                return Some(id);
            }
            q = self.wake.wait_timeout(q, Duration::from_millis(500)).ok()?.0;
        }
    }

    fn worker(self: Arc<Self>) {
        while let Some(id) = self.next() {
            let Some(r) = self.get(&id) else { continue };
            if r.state != "queued" {
                continue;
            }
            self.run_job(r);
        }
    }

    /// A graceful stop: every running job writes a checkpoint at its next output event and
    /// stops ("queued" again, to run on at the next start); waits up to `wait` for them.
    pub fn suspend_running(&self, wait: Duration) {
        let running = |jobs: &Vec<Entry>| jobs.iter().filter(|e| e.record.state == "running").count();
        {
            let Ok(jobs) = self.jobs.lock() else { return };
            for e in jobs.iter().filter(|e| e.record.state == "running") {
                e.suspend.store(true, Ordering::Relaxed);
            }
            if running(&jobs) == 0 {
                return;
            }
            tracing::info!(jobs = running(&jobs), "stopping: running jobs write a checkpoint");
        }
        // No new job starts once the stop is on.
        if let Ok(mut q) = self.queue.lock() {
            q.clear();
        }
        let until = std::time::Instant::now() + wait;
        while std::time::Instant::now() < until {
            match self.jobs.lock() {
                Ok(jobs) if running(&jobs) > 0 => {}
                _ => return,
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        tracing::warn!(
            wait_s = wait.as_secs_f64(),
            "jobs still running after the stop's wait: they run on from their last checkpoint"
        );
    }

    /// The newest checkpoint of a job's output that restarts its scene, if any (damaged ones
    /// are passed over, with a warning).
    fn resumable(id: &str, out: &Path, scene: &Path) -> Option<(PathBuf, f64)> {
        for (_, path) in checkpoint::list(&out.join(checkpoint::DIR)).into_iter().rev() {
            match checkpoint::find(&RestartFrom::File(path.clone()), out, scene, "cpu") {
                Ok(c) => return Some((path, c.header.time)),
                Err(e) => tracing::warn!(job = %id, "{e}: passed over"),
            }
        }
        None
    }

    fn run_job(self: &Arc<Self>, r: JobRecord) {
        let id = r.id.clone();
        let (cancel, suspend) = {
            let Ok(jobs) = self.jobs.lock() else { return };
            match jobs.iter().find(|e| e.record.id == id) {
                Some(e) => (e.cancel.clone(), e.suspend.clone()),
                None => return,
            }
        };
        if suspend.load(Ordering::Relaxed) {
            return;
        }
        let dir = self.dir(&id);
        let out = dir.join("out");
        let input = dir.join("input");
        // An interrupted job runs on from its newest checkpoint; a first run, or one without a
        // checkpoint, starts from an empty output folder.
        let resume = (r.restarts > 0)
            .then(|| Self::resumable(&id, &out, &input.join(&r.scene_name)))
            .flatten();
        if resume.is_none() {
            let _ = std::fs::remove_dir_all(&out);
        }
        self.update(&id, true, |j| {
            j.state = "running".into();
            if j.started_at == 0.0 {
                j.started_at = now();
            }
            j.time_s = resume.as_ref().map_or(0.0, |(_, t)| *t);
            if j.restarts > 0 {
                j.resumed_from_s = Some(j.time_s);
            }
            if resume.is_none() {
                j.steps = 0;
            }
        });
        if let Some((path, t)) = &resume {
            tracing::info!(job = %id, checkpoint = %path.display(), time = t, "job runs on from its checkpoint");
        }
        // Set (to the bytes found) when the output folder outgrows `--max-job-disk-bytes`.
        let disk_over = Arc::new(AtomicU64::new(0));
        let result = (|| -> Result<String, String> {
            let text = String::from_utf8(read_no_follow(&input.join(&r.scene_name)).map_err(|e| e.to_string())?)
                .map_err(|_| format!("{}: not UTF-8", r.scene_name))?;
            let files: Vec<pb::DataFile> = r
                .files
                .iter()
                .map(|n| {
                    Ok(pb::DataFile {
                        name: n.clone(),
                        content: read_no_follow(&input.join(n)).map_err(|e| format!("{n}: {e}"))?,
                    })
                })
                .collect::<Result<_, String>>()?;
            let mut scene = parse(&r.scene_name, &text, &files)?;
            apply_overrides(&mut scene, r.tmax, r.tout).map_err(|e| e.to_string())?;
            let last_save = Mutex::new(std::time::Instant::now());
            let store = self.clone();
            let pid = id.clone();
            let (disk_flag, disk_cancel, disk_out) = (disk_over.clone(), cancel.clone(), out.clone());
            let disk_limit = self.limits.job_disk_bytes;
            // Progress goes to the record in memory; to job.json at most every 2 s, when the
            // output folder's size is checked too.
            let progress = move |t: f64, steps: u64| {
                let save = last_save
                    .lock()
                    .map(|mut l| {
                        let due = l.elapsed() > Duration::from_secs(2);
                        if due {
                            *l = std::time::Instant::now();
                        }
                        due
                    })
                    .unwrap_or(false);
                store.update(&pid, save, |r| {
                    r.time_s = t;
                    r.steps = steps;
                });
                if save {
                    let used = folder_bytes(&disk_out);
                    if used > disk_limit {
                        disk_flag.store(used, Ordering::Relaxed);
                        disk_cancel.store(true, Ordering::Relaxed);
                    }
                }
            };
            let opts = RunOptions {
                scene: input.join(&r.scene_name),
                out: Some(out.clone()),
                threads: Some(self.threads),
                quiet: true,
                control: Some(RunControl {
                    cancel: cancel.clone(),
                    progress: Arc::new(progress),
                    suspend: suspend.clone(),
                }),
                checkpoints: CheckpointOptions {
                    wall_min: self.checkpoint_minutes,
                    restart: resume.as_ref().map(|(p, _)| RestartFrom::File(p.clone())),
                    // A backend without checkpoints runs the job without them.
                    optional: true,
                    ..Default::default()
                },
                ..Default::default()
            };
            let s = run_scene(&scene, &out, &opts).map_err(|e| e.to_string())?;
            Ok(s.status)
        })();
        let disk = disk_over.load(Ordering::Relaxed);
        let result = if disk > 0 {
            Err(self.limits.disk_error(disk))
        } else {
            result
        };
        let state = match &result {
            _ if disk > 0 => "failed",
            Ok(s) if s == "cancelled" => "cancelled",
            Ok(s) if s == "suspended" => "queued",
            Ok(_) => "completed",
            Err(_) if cancel.load(Ordering::Relaxed) => "cancelled",
            Err(_) => "failed",
        };
        self.update(&id, true, |r| {
            r.state = state.into();
            if state == "queued" {
                r.restarts += 1;
                r.error = format!(
                    "the server stopped during the run; suspended at t = {:.3} s with a checkpoint, to run on at its next start (restart {})",
                    r.time_s, r.restarts
                );
            } else {
                r.finished_at = now();
                r.error = result.as_ref().err().cloned().unwrap_or_default();
            }
        });
        // A job that ended will not run on: its checkpoints go (a failed one's stay, to look
        // into).
        if matches!(state, "completed" | "cancelled") {
            let _ = std::fs::remove_dir_all(out.join(checkpoint::DIR));
        }
        tracing::info!(job = %id, state, "job ended");
    }
}

fn parse(name: &str, text: &str, files: &[pb::DataFile]) -> Result<Scene, String> {
    Scene::from_xml_with_files(text, name, &super::coupling::file_resolver(files)).map_err(|e| e.to_string())
}

fn parse_bounded(name: &str, text: &str, files: &[pb::DataFile], nodes: usize) -> Result<Scene, String> {
    Scene::from_xml_bounded(text, name, &super::coupling::file_resolver(files), nodes).map_err(|e| e.to_string())
}

pub struct JobsService {
    pub store: Arc<Store>,
    /// Set while the server stops: no new job.
    pub draining: Arc<AtomicBool>,
}

type JobStream = Pin<Box<dyn Stream<Item = Result<pb::Job, Status>> + Send>>;
type ChunkStream = Pin<Box<dyn Stream<Item = Result<pb::FileChunk, Status>> + Send>>;

/// Chunks of 1 MiB by default: well under gRPC's default 4 MiB message limit.
const CHUNK: usize = 1 << 20;

#[tonic::async_trait]
impl Jobs for JobsService {
    async fn submit(&self, req: Request<pb::SubmitRequest>) -> Result<Response<pb::JobRef>, Status> {
        let store = self.store.clone();
        let who = tenant(&req)?;
        if self.draining.load(Ordering::SeqCst) {
            return Err(Status::unavailable(
                "the server is stopping: submit the job again when it is back",
            ));
        }
        let req = req.into_inner();
        let r = tokio::task::spawn_blocking(move || store.submit(req, &who))
            .await
            .map_err(|e| Status::internal(e.to_string()))??;
        Ok(Response::new(pb::JobRef { id: r.id }))
    }

    async fn list(&self, req: Request<pb::ListRequest>) -> Result<Response<pb::JobList>, Status> {
        let who = tenant(&req)?;
        let jobs = self.store.jobs.lock().map_err(|_| Status::internal("jobs poisoned"))?;
        Ok(Response::new(pb::JobList {
            jobs: jobs
                .iter()
                .filter(|e| who.sees(&e.record.tenant))
                .map(|e| e.record.to_proto())
                .collect(),
        }))
    }

    async fn status(&self, req: Request<pb::JobRef>) -> Result<Response<pb::Job>, Status> {
        let who = tenant(&req)?;
        let id = req.into_inner().id;
        Ok(Response::new(self.store.get_for(&id, &who)?.to_proto()))
    }

    type WatchStream = JobStream;

    async fn watch(&self, req: Request<pb::JobRef>) -> Result<Response<JobStream>, Status> {
        let who = tenant(&req)?;
        let id = req.into_inner().id;
        let first = self.store.get_for(&id, &who)?;
        let store = self.store.clone();
        let (tx, rx) = tokio::sync::mpsc::channel(8);
        tokio::spawn(async move {
            let mut last = first;
            if tx.send(Ok(last.to_proto())).await.is_err() {
                return;
            }
            let mut quiet = 0;
            while !last.terminal() {
                tokio::time::sleep(Duration::from_millis(200)).await;
                let Some(now) = store.get(&id) else { break };
                quiet += 1;
                // A change, or a heartbeat every second.
                if now != last || quiet >= 5 {
                    quiet = 0;
                    if tx.send(Ok(now.to_proto())).await.is_err() {
                        return;
                    }
                }
                last = now;
            }
        });
        Ok(Response::new(Box::pin(tokio_stream::wrappers::ReceiverStream::new(rx))))
    }

    async fn cancel(&self, req: Request<pb::JobRef>) -> Result<Response<pb::Job>, Status> {
        let who = tenant(&req)?;
        let id = req.into_inner().id;
        Ok(Response::new(self.store.cancel(&id, &who)?.to_proto()))
    }

    type FetchStream = ChunkStream;

    async fn fetch(&self, req: Request<pb::FetchRequest>) -> Result<Response<ChunkStream>, Status> {
        let who = tenant(&req)?;
        let req = req.into_inner();
        let id = req.id;
        let chunk = match req.chunk_bytes as usize {
            0 => CHUNK,
            n if n <= 4 * CHUNK => n,
            n => return Err(Status::invalid_argument(format!("chunk_bytes: {n} is over 4 MiB"))),
        };
        let r = self.store.get_for(&id, &who)?;
        if !r.terminal() {
            return Err(Status::failed_precondition(format!(
                "job {id} is {}: fetch it when it has ended",
                r.state
            )));
        }
        let out = self.store.dir(&id).join("out");
        let mut files = Vec::new();
        if out.is_dir() {
            list_files(&out, &out, &mut files).map_err(|e| Status::internal(format!("{}: {e}", out.display())))?;
        }
        let (tx, rx) = tokio::sync::mpsc::channel(4);
        tokio::task::spawn_blocking(move || {
            for rel in files {
                let path = out.join(&rel);
                let data = match read_no_follow(&path) {
                    Ok(d) => d,
                    Err(e) => {
                        let _ = tx.blocking_send(Err(Status::internal(format!("{}: {e}", path.display()))));
                        return;
                    }
                };
                let name = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy())
                    .collect::<Vec<_>>()
                    .join("/");
                let size = data.len() as u64;
                let mut offset = 0usize;
                loop {
                    let end = (offset + chunk).min(data.len());
                    let chunk = pb::FileChunk {
                        path: name.clone(),
                        offset: offset as u64,
                        size,
                        data: data[offset..end].to_vec(),
                    };
                    if tx.blocking_send(Ok(chunk)).is_err() {
                        return;
                    }
                    offset = end;
                    if offset >= data.len() {
                        break;
                    }
                }
            }
        });
        Ok(Response::new(Box::pin(tokio_stream::wrappers::ReceiverStream::new(rx))))
    }
}
