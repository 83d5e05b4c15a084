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
//! Every message is a JSON object (`message_encoding = "json"`) described
//! by a JSON Schema (`schema encoding = "jsonschema"`). `log_time` and
//! `publish_time` are the simulated time in nanoseconds. Messages are
//! written in chunks compressed with zstd, with the summary section and
//! indexes, so readers can seek. Non-finite values are written as `null`.
//!
//! Files are written atomically: to a temporary file in the same folder,
//! renamed over the destination only once complete, so a reader never sees
//! a half-written log.

use core::fmt;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::sim::{Run, Sample};

/// Topics, in channel order.
pub const TOPICS: [&str; 5] = [
    "/reference",
    "/controller",
    "/plant",
    "/disturbance",
    "/measurement",
];

const SCHEMA_REFERENCE: &str = r#"{"title":"motor_plant.Reference","type":"object","properties":{"t":{"type":"number","description":"time, s"},"r":{"type":"number","description":"set point, rpm"},"r_dot":{"type":"number","description":"rpm/s"},"r_ddot":{"type":"number","description":"rpm/s^2"}}}"#;
const SCHEMA_CONTROLLER: &str = r#"{"title":"motor_plant.Controller","type":"object","properties":{"t":{"type":"number","description":"time, s"},"u":{"type":"number","description":"command, V"},"u_applied":{"type":"number","description":"applied voltage, V"},"u_eq":{"type":"number","description":"equivalent control, V"},"u_sw":{"type":"number","description":"switching control, V"},"s":{"type":"number","description":"sliding variable, controller units"},"s_dot":{"type":"number"},"e":{"type":"number","description":"error, krpm"},"e_dot":{"type":"number","description":"krpm/s"},"status":{"type":"integer","description":"smc_core::Status bits"}}}"#;
const SCHEMA_PLANT: &str = r#"{"title":"motor_plant.Plant","type":"object","properties":{"t":{"type":"number","description":"time, s"},"y":{"type":"number","description":"true speed, rpm"},"y_dot":{"type":"number","description":"rpm/s"},"states":{"type":"object","description":"plant states by name, plant units","additionalProperties":{"type":"number"}}}}"#;
const SCHEMA_DISTURBANCE: &str = r#"{"title":"motor_plant.Disturbance","type":"object","properties":{"t":{"type":"number","description":"time, s"},"d":{"type":"number","description":"disturbance, plant unit"}}}"#;
const SCHEMA_MEASUREMENT: &str = r#"{"title":"motor_plant.Measurement","type":"object","properties":{"t":{"type":"number","description":"time, s"},"y":{"type":"number","description":"measured speed, rpm"},"y_dot":{"type":"number","description":"measured derivative, rpm/s"}}}"#;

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

#[derive(Serialize)]
struct ReferenceMsg {
    t: f64,
    r: f64,
    r_dot: f64,
    r_ddot: f64,
}

#[derive(Serialize)]
struct ControllerMsg {
    t: f64,
    u: f64,
    u_applied: f64,
    u_eq: f64,
    u_sw: f64,
    s: f64,
    s_dot: f64,
    e: f64,
    e_dot: f64,
    status: u8,
}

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

#[derive(Serialize)]
struct PlantMsg<'a> {
    t: f64,
    y: f64,
    y_dot: f64,
    states: States<'a>,
}

#[derive(Serialize)]
struct DisturbanceMsg {
    t: f64,
    d: f64,
}

#[derive(Serialize)]
struct MeasurementMsg {
    t: f64,
    y: f64,
    y_dot: f64,
}

/// Simulated time (s) to MCAP nanoseconds (negative times clamp to 0).
fn to_ns(t: f64) -> u64 {
    if t > 0.0 { (t * 1e9).round() as u64 } else { 0 }
}

/// A streaming MCAP writer of closed-loop samples to any seekable sink.
pub struct McapWriter<W: Write + Seek> {
    writer: Writer<W>,
    channels: [u16; 5],
    sequence: u32,
    state_names: Vec<String>,
    buf: Vec<u8>,
}

impl<W: Write + Seek> McapWriter<W> {
    /// Starts a log on `sink` for a plant with the given state names.
    pub fn new(sink: W, state_names: &[String]) -> Result<Self, LogError> {
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .profile("")
            .library(concat!("motor-plant ", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(sink)?;
        let schemas = [
            ("motor_plant.Reference", SCHEMA_REFERENCE),
            ("motor_plant.Controller", SCHEMA_CONTROLLER),
            ("motor_plant.Plant", SCHEMA_PLANT),
            ("motor_plant.Disturbance", SCHEMA_DISTURBANCE),
            ("motor_plant.Measurement", SCHEMA_MEASUREMENT),
        ];
        let mut channels = [0u16; 5];
        let meta = BTreeMap::new();
        for (i, (name, schema)) in schemas.iter().enumerate() {
            let sid = writer.add_schema(name, "jsonschema", schema.as_bytes())?;
            channels[i] = writer.add_channel(sid, TOPICS[i], "json", &meta)?;
        }
        Ok(Self {
            writer,
            channels,
            sequence: 0,
            state_names: state_names.to_vec(),
            buf: Vec::with_capacity(512),
        })
    }

    fn put<M: Serialize>(&mut self, ch: usize, t: f64, msg: &M) -> Result<(), LogError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg)?;
        let ns = to_ns(t);
        let header = MessageHeader {
            channel_id: self.channels[ch],
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer.write_to_known_channel(&header, &self.buf)?;
        Ok(())
    }

    /// Writes one sample: one message on each of the five topics.
    pub fn write_sample(&mut self, s: &Sample<'_>) -> Result<(), LogError> {
        if s.states.len() != self.state_names.len() {
            return Err(LogError::BadArgument("sample.states"));
        }
        let t = s.t;
        self.put(
            0,
            t,
            &ReferenceMsg {
                t,
                r: s.r,
                r_dot: s.r_dot,
                r_ddot: s.r_ddot,
            },
        )?;
        self.put(
            1,
            t,
            &ControllerMsg {
                t,
                u: s.u,
                u_applied: s.u_applied,
                u_eq: s.u_eq,
                u_sw: s.u_sw,
                s: s.s,
                s_dot: s.s_dot,
                e: s.e,
                e_dot: s.e_dot,
                status: s.status,
            },
        )?;
        let names = core::mem::take(&mut self.state_names);
        let res = self.put(
            2,
            t,
            &PlantMsg {
                t,
                y: s.y_true,
                y_dot: s.y_dot_true,
                states: States {
                    names: &names,
                    values: s.states,
                },
            },
        );
        self.state_names = names;
        res?;
        self.put(3, t, &DisturbanceMsg { t, d: s.d })?;
        self.put(
            4,
            t,
            &MeasurementMsg {
                t,
                y: s.y_meas,
                y_dot: s.y_dot_meas,
            },
        )?;
        self.sequence = self.sequence.wrapping_add(1);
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
/// temporary file beside `path`, which [`McapFile::finish`] renames to
/// `path`. Dropped without `finish`, the temporary file is removed.
pub struct McapFile {
    writer: Option<McapWriter<BufWriter<File>>>,
    tmp: PathBuf,
    path: PathBuf,
}

impl McapFile {
    /// Starts a log that will end up at `path`.
    pub fn create(path: impl AsRef<Path>, state_names: &[String]) -> Result<Self, LogError> {
        let path = path.as_ref().to_path_buf();
        let name = path.file_name().ok_or(LogError::BadArgument("path"))?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".tmp{}", std::process::id()));
        let tmp = path.with_file_name(tmp_name);
        let file = File::create(&tmp)?;
        let writer = match McapWriter::new(BufWriter::new(file), state_names) {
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
