//! MCAP logs of closed-loop runs, readable by the `mcap` libraries (Rust,
//! Python) and by Foxglove.
//!
//! Layout of a file:
//!
//! | topic | fields (units) |
//! | --- | --- |
//! | `/reference` | `t` s, `r` rpm, `r_dot` rpm/s, `r_ddot` rpm/s^2 |
//! | `/controller` | `t`, `u`, `u_applied`, `u_eq`, `u_sw` V; `s`, `s_dot`, `e` krpm, `e_dot` krpm/s (controller units); `status` bits |
//! | `/plant` | `t`, `y` rpm, `y_dot` rpm/s, `states` object keyed by state name (plant units) |
//! | `/disturbance` | `t`, `d` (the plant's disturbance unit) |
//! | `/measurement` | `t`, `y` rpm, `y_dot` rpm/s (as given to the sensor's output) |
//!
//! The layout comes from the signal table [`SIGNALS`]: each signal's
//! [`LogField`](crate::sim::LogField) names its topic, its field and the
//! field's description in the topic's schema; a message holds the time,
//! then its topic's signals in the order of the table.
//!
//! Every message is a JSON object (`message_encoding = "json"`) described
//! by a JSON Schema (`schema encoding = "jsonschema"`). `log_time` and
//! `publish_time` are the simulated time in nanoseconds. Messages are
//! written in chunks compressed with zstd, with the summary section and
//! indexes, so readers can seek. Non-finite values are written as `null`.
//!
//! Files are written atomically: to a temporary file in the same folder,
//! renamed over the destination only once complete, so a reader never sees
//! a half-written log.
//!
//! **Crash safety.** [`McapFile`] ends a chunk every
//! [`STREAM_CHUNK_SAMPLES`] samples (or as set by
//! [`McapFile::create_with_chunk`]) and flushes it to the OS at once. A
//! process killed mid-run (even by SIGKILL, which runs no destructor)
//! leaves its temporary file holding every completed chunk intact; a
//! streaming reader recovers them all, up to the truncated last one
//! (`tests/mcap_crash.rs` checks this with the Python `mcap` reader).

use core::fmt;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::sim::{Run, SIGNALS, Sample, SignalKind, Value};

/// Topics, in channel order.
pub const TOPICS: [&str; 5] = [
    "/reference",
    "/controller",
    "/plant",
    "/disturbance",
    "/measurement",
];

/// The name of each topic's schema, in the order of [`TOPICS`].
const SCHEMA_NAMES: [&str; 5] = [
    "motor_plant.Reference",
    "motor_plant.Controller",
    "motor_plant.Plant",
    "motor_plant.Disturbance",
    "motor_plant.Measurement",
];

/// The indices in [`SIGNALS`] of the fields of the messages of `topic`:
/// the time, then the signals logged there, in the order of [`SIGNALS`].
fn fields_of(topic: &str) -> Vec<usize> {
    (0..SIGNALS.len())
        .filter(|&i| SIGNALS[i].log.topic.is_empty() || SIGNALS[i].log.topic == topic)
        .collect()
}

/// The JSON Schema of the messages with the given fields.
fn schema_of(title: &str, fields: &[usize]) -> String {
    let properties: Vec<String> = fields
        .iter()
        .map(|&i| {
            let s = &SIGNALS[i];
            let kind = match s.kind {
                SignalKind::F64 => r#""type":"number""#,
                SignalKind::U8 => r#""type":"integer""#,
                SignalKind::States => r#""type":"object""#,
            };
            let description = match s.log.description {
                "" => String::new(),
                d => format!(r#","description":"{d}""#),
            };
            let extra = match s.kind {
                SignalKind::States => r#","additionalProperties":{"type":"number"}"#,
                _ => "",
            };
            format!(r#""{}":{{{kind}{description}{extra}}}"#, s.log.field)
        })
        .collect();
    format!(
        r#"{{"title":"{title}","type":"object","properties":{{{}}}}}"#,
        properties.join(",")
    )
}

/// Why a log could not be written.
#[derive(Debug)]
#[non_exhaustive]
pub enum LogError {
    /// File system error.
    Io(std::io::Error),
    /// MCAP writer error.
    Mcap(mcap::McapError),
    /// JSON encoding error.
    Json(serde_json::Error),
    /// The named argument is unusable (for example a path without a file
    /// name, or a sample whose state count differs from the writer's).
    BadArgument(&'static str),
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LogError::Io(e) => write!(f, "i/o error: {e}"),
            LogError::Mcap(e) => write!(f, "mcap error: {e}"),
            LogError::Json(e) => write!(f, "json error: {e}"),
            LogError::BadArgument(p) => write!(f, "bad argument `{p}`"),
        }
    }
}

impl std::error::Error for LogError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LogError::Io(e) => Some(e),
            LogError::Mcap(e) => Some(e),
            LogError::Json(e) => Some(e),
            LogError::BadArgument(_) => None,
        }
    }
}

impl From<std::io::Error> for LogError {
    fn from(e: std::io::Error) -> Self {
        LogError::Io(e)
    }
}
impl From<mcap::McapError> for LogError {
    fn from(e: mcap::McapError) -> Self {
        LogError::Mcap(e)
    }
}
impl From<serde_json::Error> for LogError {
    fn from(e: serde_json::Error) -> Self {
        LogError::Json(e)
    }
}

/// The plant states, an object keyed by state name.
struct States<'a> {
    names: &'a [String],
    values: &'a [f64],
}

impl Serialize for States<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.names.len()))?;
        for (n, v) in self.names.iter().zip(self.values) {
            map.serialize_entry(n, v)?;
        }
        map.end()
    }
}

/// One message: the `fields` (indices in [`SIGNALS`]) of a sample's
/// `values`, an object keyed by their field names.
struct Message<'a> {
    fields: &'a [usize],
    values: &'a [Value<'a>],
    state_names: &'a [String],
}

impl Serialize for Message<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.fields.len()))?;
        for &i in self.fields {
            let key = SIGNALS[i].log.field;
            match self.values[i] {
                Value::F64(v) => map.serialize_entry(key, &v)?,
                Value::U8(v) => map.serialize_entry(key, &v)?,
                Value::States(values) => map.serialize_entry(
                    key,
                    &States {
                        names: self.state_names,
                        values,
                    },
                )?,
            }
        }
        map.end()
    }
}

/// Simulated time (s) to MCAP nanoseconds (negative times clamp to 0).
fn to_ns(t: f64) -> u64 {
    if t > 0.0 { (t * 1e9).round() as u64 } else { 0 }
}

/// Samples per chunk of an [`McapFile`]: 0.2 s at 10 kHz, 10,000
/// messages, about as large as the `mcap` crate's default chunk of 1 MiB
/// (uncompressed).
pub const STREAM_CHUNK_SAMPLES: u32 = 2000;

/// A streaming MCAP writer of closed-loop samples to any seekable sink.
pub struct McapWriter<W: Write + Seek> {
    writer: Writer<W>,
    channels: [u16; 5],
    /// The fields of each topic's messages, indices in [`SIGNALS`].
    fields: [Vec<usize>; 5],
    sequence: u32,
    state_names: Vec<String>,
    buf: Vec<u8>,
    chunk_samples: Option<u32>,
    in_chunk: u32,
}

impl<W: Write + Seek> McapWriter<W> {
    /// Starts a log on `sink` for a plant with the given state names,
    /// chunked by size (the `mcap` crate's default chunk size).
    pub fn new(sink: W, state_names: &[String]) -> Result<Self, LogError> {
        Self::with_chunk_samples(sink, state_names, None)
    }

    /// Starts a log whose chunks hold `chunk_samples` samples each (five
    /// messages per sample): every completed chunk is written out and the
    /// sink flushed (see [`flush`](Self::flush)) before the next sample.
    /// `None`: chunked by size, as [`new`](Self::new). Errors:
    /// [`LogError::BadArgument`] naming `chunk_samples` for `Some(0)`.
    pub fn with_chunk_samples(
        sink: W,
        state_names: &[String],
        chunk_samples: Option<u32>,
    ) -> Result<Self, LogError> {
        if chunk_samples == Some(0) {
            return Err(LogError::BadArgument("chunk_samples"));
        }
        let mut options = WriteOptions::new();
        if chunk_samples.is_some() {
            // chunks end only where `flush` ends them
            options = options.chunk_size(None);
        }
        let options = options
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .profile("")
            .library(concat!("motor-plant ", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(sink)?;
        let fields = TOPICS.map(fields_of);
        let mut channels = [0u16; 5];
        let meta = BTreeMap::new();
        for (i, name) in SCHEMA_NAMES.iter().enumerate() {
            let schema = schema_of(name, &fields[i]);
            let sid = writer.add_schema(name, "jsonschema", schema.as_bytes())?;
            channels[i] = writer.add_channel(sid, TOPICS[i], "json", &meta)?;
        }
        Ok(Self {
            writer,
            channels,
            fields,
            sequence: 0,
            state_names: state_names.to_vec(),
            buf: Vec::with_capacity(512),
            chunk_samples,
            in_chunk: 0,
        })
    }

    /// Ends the current chunk, writes it to the sink and flushes the sink
    /// (for a `BufWriter<File>`, hands the bytes to the OS): a reader of
    /// the file as it is now finds every sample written so far. Called by
    /// [`write_sample`](Self::write_sample) at every chunk boundary when
    /// the writer was made [`with_chunk_samples`](Self::with_chunk_samples).
    pub fn flush(&mut self) -> Result<(), LogError> {
        self.writer.flush()?;
        self.in_chunk = 0;
        Ok(())
    }

    /// Writes one sample: one message on each of the five topics.
    pub fn write_sample(&mut self, s: &Sample<'_>) -> Result<(), LogError> {
        if s.states.len() != self.state_names.len() {
            return Err(LogError::BadArgument("sample.states"));
        }
        let values = s.values();
        let ns = to_ns(s.t);
        for (fields, &channel_id) in self.fields.iter().zip(&self.channels) {
            self.buf.clear();
            let msg = Message {
                fields,
                values: &values,
                state_names: &self.state_names,
            };
            serde_json::to_writer(&mut self.buf, &msg)?;
            let header = MessageHeader {
                channel_id,
                sequence: self.sequence,
                log_time: ns,
                publish_time: ns,
            };
            self.writer.write_to_known_channel(&header, &self.buf)?;
        }
        self.sequence = self.sequence.wrapping_add(1);
        self.in_chunk += 1;
        if self.chunk_samples.is_some_and(|n| self.in_chunk >= n) {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes a metadata record `name` with string `entries` (for
    /// example the controller and scenario JSON a run came from); it
    /// ends the current chunk. Readers list it in the summary's metadata
    /// index.
    pub fn write_metadata(
        &mut self,
        name: &str,
        entries: &BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        self.writer.write_metadata(&mcap::records::Metadata {
            name: name.to_owned(),
            metadata: entries.clone(),
        })?;
        self.in_chunk = 0;
        Ok(())
    }

    /// Finishes the file (summary, indexes, footer) and returns the sink.
    pub fn finish(mut self) -> Result<W, LogError> {
        self.writer.finish()?;
        Ok(self.writer.into_inner())
    }
}

/// Writes every sample of `run` to `sink` as MCAP.
pub fn write_run_to<W: Write + Seek>(sink: W, run: &Run) -> Result<W, LogError> {
    let mut w = McapWriter::new(sink, &run.state_names)?;
    for k in 0..run.len() {
        let s = run.sample(k).ok_or(LogError::BadArgument("run"))?;
        w.write_sample(&s)?;
    }
    w.finish()
}

/// A streaming MCAP log to a file, written atomically: samples go to a
/// temporary file beside `path` (named `.<file name>.tmp<pid>`), which
/// [`McapFile::finish`] renames to `path`. Dropped without `finish`, the
/// temporary file is removed; a killed process leaves it, holding every
/// completed chunk (see the module docs).
pub struct McapFile {
    writer: Option<McapWriter<BufWriter<File>>>,
    tmp: PathBuf,
    path: PathBuf,
}

impl McapFile {
    /// Starts a log that will end up at `path`, with chunks of
    /// [`STREAM_CHUNK_SAMPLES`] samples, each flushed to the OS when
    /// complete.
    pub fn create(path: impl AsRef<Path>, state_names: &[String]) -> Result<Self, LogError> {
        Self::create_with_chunk(path, state_names, STREAM_CHUNK_SAMPLES)
    }

    /// The same with chunks of `chunk_samples` samples (`> 0`, else
    /// [`LogError::BadArgument`]).
    pub fn create_with_chunk(
        path: impl AsRef<Path>,
        state_names: &[String],
        chunk_samples: u32,
    ) -> Result<Self, LogError> {
        if chunk_samples == 0 {
            return Err(LogError::BadArgument("chunk_samples"));
        }
        let path = path.as_ref().to_path_buf();
        let name = path.file_name().ok_or(LogError::BadArgument("path"))?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".tmp{}", std::process::id()));
        let tmp = path.with_file_name(tmp_name);
        let file = File::create(&tmp)?;
        let writer = match McapWriter::with_chunk_samples(
            BufWriter::new(file),
            state_names,
            Some(chunk_samples),
        ) {
            Ok(w) => w,
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(e);
            }
        };
        Ok(Self {
            writer: Some(writer),
            tmp,
            path,
        })
    }

    /// Writes one sample.
    pub fn write_sample(&mut self, s: &Sample<'_>) -> Result<(), LogError> {
        match &mut self.writer {
            Some(w) => w.write_sample(s),
            None => Err(LogError::BadArgument("finished writer")),
        }
    }

    /// Writes a metadata record (see [`McapWriter::write_metadata`]).
    pub fn write_metadata(
        &mut self,
        name: &str,
        entries: &BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        match &mut self.writer {
            Some(w) => w.write_metadata(name, entries),
            None => Err(LogError::BadArgument("finished writer")),
        }
    }

    /// The temporary file being written (the destination appears only at
    /// [`finish`](Self::finish)).
    pub fn temp_path(&self) -> &Path {
        &self.tmp
    }

    /// Completes the file and moves it to its destination.
    pub fn finish(mut self) -> Result<PathBuf, LogError> {
        let w = self
            .writer
            .take()
            .ok_or(LogError::BadArgument("finished writer"))?;
        let buf = w.finish()?;
        let file = buf.into_inner().map_err(|e| LogError::Io(e.into_error()))?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&self.tmp, &self.path)?;
        Ok(self.path.clone())
    }
}

impl Drop for McapFile {
    fn drop(&mut self) {
        if self.writer.is_some() {
            self.writer = None;
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `run` to the MCAP file `path` atomically.
pub fn write_run(path: impl AsRef<Path>, run: &Run) -> Result<PathBuf, LogError> {
    let mut f = McapFile::create(path, &run.state_names)?;
    for k in 0..run.len() {
        let s = run.sample(k).ok_or(LogError::BadArgument("run"))?;
        f.write_sample(&s)?;
    }
    f.finish()
}

/// Name of the metadata record that says which controller and scenario
/// produced a run ([`write_run_with_metadata`]).
pub const RUN_METADATA: &str = "smc.run";

/// Writes `run` to the MCAP file `path` atomically, preceded by a metadata
/// record [`RUN_METADATA`] holding `entries` (e.g. `controller` and
/// `scenario`, their JSON, and `library`).
pub fn write_run_with_metadata(
    path: impl AsRef<Path>,
    run: &Run,
    entries: &BTreeMap<String, String>,
) -> Result<PathBuf, LogError> {
    let mut f = McapFile::create(path, &run.state_names)?;
    f.write_metadata(RUN_METADATA, entries)?;
    for k in 0..run.len() {
        let s = run.sample(k).ok_or(LogError::BadArgument("run"))?;
        f.write_sample(&s)?;
    }
    f.finish()
}
