//! A recorded wave-side stream and its replay participant (docs/coupling.md, lesson 11): a
//! participant can record the handshake and every window it sends to a file; `replay` plays
//! such a file against a server, so a coupled run is reproduced without the wave model.
//!
//! The file is a sequence of length-delimited protobuf messages: one `HandshakeRequest`, then
//! the `WindowInput`s in the order they were sent.

use crate::{Error, Participant, proto};
use prost::Message;
use std::io::{Read, Write};
use std::path::Path;
use std::time::Duration;

/// Appends length-delimited messages to a recording.
pub(crate) struct Recorder {
    file: std::fs::File,
    path: std::path::PathBuf,
}

impl Recorder {
    pub(crate) fn create(path: &Path) -> Result<Recorder, Error> {
        let file = std::fs::File::create(path).map_err(|e| Error::Protocol(format!("{}: {e}", path.display())))?;
        Ok(Recorder {
            file,
            path: path.to_path_buf(),
        })
    }

    pub(crate) fn write(&mut self, m: &impl Message) -> Result<(), Error> {
        self.file
            .write_all(&m.encode_length_delimited_to_vec())
            .map_err(|e| Error::Protocol(format!("{}: {e}", self.path.display())))
    }
}

/// A recording read back: the handshake and the windows.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub handshake: proto::HandshakeRequest,
    pub windows: Vec<proto::WindowInput>,
}

impl Recording {
    pub fn read(path: &Path) -> Result<Recording, Error> {
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|mut f| f.read_to_end(&mut bytes))
            .map_err(|e| Error::Protocol(format!("{}: {e}", path.display())))?;
        let mut buf = bytes.as_slice();
        let bad = |what: &str, e: prost::DecodeError| Error::Protocol(format!("{}: {what}: {e}", path.display()));
        let handshake =
            proto::HandshakeRequest::decode_length_delimited(&mut buf).map_err(|e| bad("the handshake", e))?;
        let mut windows = Vec::new();
        while !buf.is_empty() {
            let w = proto::WindowInput::decode_length_delimited(&mut buf)
                .map_err(|e| bad(&format!("window record {}", windows.len()), e))?;
            windows.push(w);
        }
        Ok(Recording { handshake, windows })
    }
}

/// Plays a recording against a server: opens a session from `scene_xml`, repeats the recorded
/// handshake and sends every recorded window (its samples as recorded; an implicit coupling's
/// iterations as iterations); returns SPH's answers.
pub fn replay(
    url: &str,
    scene_xml: &str,
    recording: &Recording,
    timeout: Duration,
) -> Result<Vec<proto::WindowOutput>, Error> {
    let mut p = Participant::connect(url, timeout)?;
    p.open_session(scene_xml, vec![], "replay", timeout)?;
    p.handshake(recording.handshake.clone())?;
    let mut out = Vec::with_capacity(recording.windows.len());
    for w in &recording.windows {
        // A further iteration of the window before (implicit coupling): run it again.
        if w.iteration > 0 {
            for z in &w.zones {
                p.write_zone(z.zone, z.samples.clone());
            }
            out.push(p.iterate()?);
            continue;
        }
        if !p.is_coupling_ongoing() {
            return Err(Error::Protocol(format!(
                "the recording has more windows than its handshake's run ({})",
                recording.windows.len()
            )));
        }
        let (start, end) = p.window_span();
        if (w.start_tick, w.end_tick) != (start, end) {
            return Err(Error::Protocol(format!(
                "recorded window {} covers [{}, {}], the run expects [{start}, {end}]",
                w.window, w.start_tick, w.end_tick
            )));
        }
        for z in &w.zones {
            p.write_zone(z.zone, z.samples.clone());
        }
        out.push(if w.checkpoint {
            p.advance_checkpointed()?
        } else {
            p.advance()?
        });
    }
    p.finalize()?;
    Ok(out)
}
