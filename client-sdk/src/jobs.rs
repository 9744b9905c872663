//! A blocking client of the jobs service: submit a scene with its files, list, status, watch,
//! cancel, fetch the output folder.

use crate::connect::{ConnectOptions, Transport, channel};
use crate::{Error, call, proto, runtime};
use proto::jobs_client::JobsClient as Grpc;
use std::path::Path;
use std::time::Duration;
use tokio::runtime::Runtime;

pub struct JobsClient {
    rt: Runtime,
    client: Grpc<Transport>,
    timeout: Duration,
}

/// True for the states a job does not leave.
pub fn is_terminal(state: i32) -> bool {
    matches!(
        proto::JobState::try_from(state),
        Ok(proto::JobState::Completed | proto::JobState::Failed | proto::JobState::Cancelled)
    )
}

impl JobsClient {
    /// Connects to `url`; `timeout` bounds each call (a watch's wait for its next update too).
    /// TLS files and the token come from the environment ([`ConnectOptions::from_env`]).
    pub fn connect(url: &str, timeout: Duration) -> Result<JobsClient, Error> {
        JobsClient::connect_with(url, timeout, ConnectOptions::from_env()?)
    }

    /// As [`JobsClient::connect`], with these TLS files and token.
    pub fn connect_with(url: &str, timeout: Duration, opts: ConnectOptions) -> Result<JobsClient, Error> {
        let rt = runtime()?;
        let ch = channel(&rt, url, timeout, &opts)?;
        Ok(JobsClient {
            rt,
            client: Grpc::new(ch)
                .max_decoding_message_size(64 << 20)
                .accept_compressed(tonic::codec::CompressionEncoding::Gzip),
            timeout,
        })
    }

    pub fn submit(&self, req: proto::SubmitRequest) -> Result<String, Error> {
        let mut c = self.client.clone();
        Ok(call(&self.rt, "Submit", self.timeout, c.submit(req))?.id)
    }

    pub fn list(&self) -> Result<Vec<proto::Job>, Error> {
        let mut c = self.client.clone();
        Ok(call(&self.rt, "List", self.timeout, c.list(proto::ListRequest {}))?.jobs)
    }

    pub fn status(&self, id: &str) -> Result<proto::Job, Error> {
        let mut c = self.client.clone();
        call(
            &self.rt,
            "Status",
            self.timeout,
            c.status(proto::JobRef { id: id.into() }),
        )
    }

    pub fn cancel(&self, id: &str) -> Result<proto::Job, Error> {
        let mut c = self.client.clone();
        call(
            &self.rt,
            "Cancel",
            self.timeout,
            c.cancel(proto::JobRef { id: id.into() }),
        )
    }

    /// Calls `each` with every progress update until the job ends; returns the last. A gap of
    /// more than `timeout` between updates is an error (the server sends one at least every
    /// second while a job runs).
    pub fn watch(&self, id: &str, mut each: impl FnMut(&proto::Job)) -> Result<proto::Job, Error> {
        let mut c = self.client.clone();
        let mut stream = call(
            &self.rt,
            "Watch",
            self.timeout,
            c.watch(proto::JobRef { id: id.into() }),
        )?;
        let mut last = None;
        loop {
            let next = self
                .rt
                .block_on(async { tokio::time::timeout(self.timeout, stream.message()).await });
            match next {
                Err(_) => {
                    return Err(Error::Timeout {
                        what: format!("watch {id}"),
                        after: self.timeout,
                    });
                }
                Ok(Err(s)) => return Err(Error::status("Watch", s)),
                Ok(Ok(None)) => {
                    return last.ok_or_else(|| Error::Protocol(format!("watch {id}: no update")));
                }
                Ok(Ok(Some(job))) => {
                    each(&job);
                    last = Some(job);
                }
            }
        }
    }

    /// Writes the job's output folder under `out` (files as the server holds them); returns
    /// the files written and their bytes.
    pub fn fetch(&self, id: &str, out: &Path) -> Result<(usize, u64), Error> {
        self.fetch_chunked(id, out, 0).map(|(f, b, _)| (f, b))
    }

    /// As `fetch`, in chunks of `chunk_bytes` (0: the server's 1 MiB); also returns the number
    /// of chunks received.
    pub fn fetch_chunked(&self, id: &str, out: &Path, chunk_bytes: u32) -> Result<(usize, u64, usize), Error> {
        let mut c = self.client.clone();
        let req = proto::FetchRequest {
            id: id.into(),
            chunk_bytes,
        };
        let mut stream = call(&self.rt, "Fetch", self.timeout, c.fetch(req))?;
        let mut chunks = 0usize;
        let io = |p: &Path, e: std::io::Error| Error::Protocol(format!("{}: {e}", p.display()));
        let (mut files, mut bytes) = (0usize, 0u64);
        let mut open: Option<(String, std::fs::File)> = None;
        loop {
            let next = self
                .rt
                .block_on(async { tokio::time::timeout(self.timeout, stream.message()).await });
            let chunk = match next {
                Err(_) => {
                    return Err(Error::Timeout {
                        what: format!("fetch {id}"),
                        after: self.timeout,
                    });
                }
                Ok(Err(s)) => return Err(Error::status("Fetch", s)),
                Ok(Ok(None)) => break,
                Ok(Ok(Some(c))) => c,
            };
            chunks += 1;
            // Paths come from the server: refuse any that would leave `out`.
            let rel = Path::new(&chunk.path);
            if chunk.path.is_empty()
                || rel.is_absolute()
                || rel.components().any(|c| !matches!(c, std::path::Component::Normal(_)))
            {
                return Err(Error::Protocol(format!("fetch {id}: refused path {:?}", chunk.path)));
            }
            let path = out.join(rel);
            if open.as_ref().is_none_or(|(p, _)| *p != chunk.path) {
                if let Some(dir) = path.parent() {
                    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
                }
                let f = std::fs::File::create(&path).map_err(|e| io(&path, e))?;
                open = Some((chunk.path.clone(), f));
                files += 1;
            }
            if let Some((_, f)) = open.as_mut() {
                use std::io::{Seek, SeekFrom, Write};
                f.seek(SeekFrom::Start(chunk.offset)).map_err(|e| io(&path, e))?;
                f.write_all(&chunk.data).map_err(|e| io(&path, e))?;
                bytes += chunk.data.len() as u64;
            }
        }
        Ok((files, bytes, chunks))
    }
}
