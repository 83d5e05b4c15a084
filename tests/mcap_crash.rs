//! Crash safety and atomicity of `motor_plant::mcap_log::McapFile`.
//!
//! - `finished_file_appears_only_complete`: the destination path does not
//!   exist while a log is written (samples go to a differently named
//!   temporary file), and a reader polling it concurrently sees it only
//!   complete (summary and every message), because `finish` renames the
//!   synced temporary file.
//! - `sigkill_mid_run_keeps_every_completed_chunk` (ignored by default: it
//!   needs the Python `mcap` reader of the project's venv, see below): a
//!   real child process streams a live closed loop slowly into a log; it is
//!   killed with SIGKILL in the middle of a chunk; the Python `mcap` stream
//!   reader then recovers every message of every completed chunk from the
//!   temporary file it left, with the right values, up to the truncated
//!   last chunk. Run it with
//!   `cargo test -p smc-tests --release --test mcap_crash -- --ignored`
//!   after `scripts/venv.sh` has built `.venv` (or with `SMC_PYTHON`
//!   naming an interpreter that has `mcap`).
//!
//! The child is this test binary itself, re-run with `SMC_MCAP_CHILD` set
//! on the ignored `child_stream` test.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use motor_plant::Sample;
use motor_plant::mcap_log::McapFile;
use smc_core::{Controller, Design, Measurement, NominalModel, Prrl2Smc, Reference};

/// Samples per chunk in the tests.
const CHUNK: u32 = 100;
/// Sample period, s.
const DT: f64 = 1e-4;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smc-mcap-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A live closed loop (PRRL 2-SMC on the nominal model) writing sample `k`
/// with checkable fields: `t = k DT`, `r = 1000 + k mod 7` rpm.
struct Loop {
    c: Prrl2Smc<f64>,
    m: NominalModel<f64>,
    y: f64,
    y_dot: f64,
    states: [f64; 2],
}

impl Loop {
    fn new() -> Self {
        let d = Design::<f64>::paper();
        Self {
            c: Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap(),
            m: NominalModel::paper(),
            y: 0.0,
            y_dot: 0.0,
            states: [0.0; 2],
        }
    }

    fn step(&mut self, k: u64, f: &mut McapFile) {
        let r = 1.0 + (k % 7) as f64 / 1000.0;
        let o = self.c.step(
            &Reference::constant(r),
            &Measurement::full(self.y, self.y_dot),
        );
        self.states = [self.y, self.y_dot];
        let s = Sample {
            t: k as f64 * DT,
            r: 1000.0 + (k % 7) as f64,
            r_dot: 0.0,
            r_ddot: 0.0,
            y_true: self.y * 1000.0,
            y_dot_true: self.y_dot * 1000.0,
            y_meas: self.y * 1000.0,
            y_dot_meas: self.y_dot * 1000.0,
            u: o.u,
            u_applied: o.u,
            u_eq: o.u_eq,
            u_sw: o.u_sw,
            s: o.s,
            s_dot: o.s_dot,
            e: o.e,
            e_dot: o.e_dot,
            status: o.status.0,
            d: 0.0,
            states: &self.states,
        };
        f.write_sample(&s).unwrap();
        self.y_dot += DT * self.m.accel(self.y, self.y_dot, o.u, 0.0);
        self.y += DT * self.y_dot;
    }
}

/// The child: streams samples slowly until killed, reporting `s k` after
/// each sample and `c n` after each completed chunk of `n` samples.
#[test]
#[ignore = "the child process of sigkill_mid_run_keeps_every_completed_chunk"]
fn child_stream() {
    let Ok(path) = std::env::var("SMC_MCAP_CHILD") else {
        return;
    };
    let names = ["y".to_string(), "y_dot".to_string()];
    let mut f = McapFile::create_with_chunk(&path, &names, CHUNK).unwrap();
    let mut lp = Loop::new();
    let out = std::io::stdout();
    for k in 0u64.. {
        lp.step(k, &mut f);
        let mut o = out.lock();
        writeln!(o, "s {k}").unwrap();
        if (k + 1) % u64::from(CHUNK) == 0 {
            writeln!(o, "c {}", k + 1).unwrap();
        }
        o.flush().unwrap();
        std::thread::sleep(Duration::from_micros(500));
    }
}

/// Reads an MCAP file (possibly truncated) with the Python `mcap` stream
/// reader, chunk by chunk, and checks every message it holds.
const READER: &str = r#"
import json, sys
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.records import Channel, Chunk, Message

path, dt = sys.argv[1], float(sys.argv[2])
topics, per_seq = {}, {}
chunks = messages = bad = 0
end = "footer"
with open(path, "rb") as f:
    try:
        for rec in StreamReader(f, emit_chunks=True, validate_crcs=True).records:
            inner = breakup_chunk(rec, validate_crc=True) if isinstance(rec, Chunk) else [rec]
            if isinstance(rec, Chunk):
                chunks += 1
            for r in inner:
                if isinstance(r, Channel):
                    topics[r.id] = r.topic
                elif isinstance(r, Message):
                    messages += 1
                    k = r.sequence
                    per_seq[k] = per_seq.get(k, 0) + 1
                    d = json.loads(r.data)
                    t = k * dt
                    ok = d["t"] == t and r.log_time == round(t * 1e9)
                    topic = topics.get(r.channel_id)
                    if topic == "/reference":
                        ok = ok and d["r"] == 1000.0 + k % 7
                    elif topic == "/controller":
                        ok = ok and abs(d["u"]) <= 12.0
                    elif topic is None:
                        ok = False
                    bad += 0 if ok else 1
    except Exception as e:  # the truncation point
        end = type(e).__name__
n = len(per_seq)
contiguous = sorted(per_seq) == list(range(n)) and all(v == 5 for v in per_seq.values())
print(f"chunks {chunks}")
print(f"messages {messages}")
print(f"samples {n}")
print(f"bad {bad}")
print(f"contiguous {int(contiguous)}")
print(f"end {end}")
"#;

fn python() -> PathBuf {
    if let Ok(p) = std::env::var("SMC_PYTHON") {
        return PathBuf::from(p);
    }
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(".venv")
        .join("bin")
        .join("python")
}

fn read_with_python(path: &Path) -> std::collections::HashMap<String, String> {
    let py = python();
    let out = Command::new(&py)
        .arg("-c")
        .arg(READER)
        .arg(path)
        .arg(DT.to_string())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {py:?} (set SMC_PYTHON or build .venv): {e}"));
    assert!(
        out.status.success(),
        "python reader failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

#[test]
#[ignore = "needs the Python mcap reader (.venv or SMC_PYTHON); run with --ignored"]
fn sigkill_mid_run_keeps_every_completed_chunk() {
    let dir = scratch("crash");
    let dest = dir.join("run.mcap");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["child_stream", "--exact", "--ignored", "--nocapture"])
        .env("SMC_MCAP_CHILD", &dest)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let tmp = dir.join(format!(".run.mcap.tmp{}", child.id()));
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let (mut written, mut flushed_chunks, mut last_flush) = (0u64, 0u64, 0u64);
    // wait for five completed chunks, then kill a third of the way into
    // the sixth
    while let Some(Ok(line)) = lines.next() {
        if let Some(k) = line.strip_prefix("s ") {
            written = k.parse::<u64>().unwrap() + 1;
            if flushed_chunks >= 5 && written >= last_flush + u64::from(CHUNK) / 3 {
                break;
            }
        } else if let Some(n) = line.strip_prefix("c ") {
            flushed_chunks += 1;
            last_flush = n.parse().unwrap();
        }
    }
    child.kill().unwrap(); // SIGKILL on Unix: no destructor, no flush
    child.wait().unwrap();
    // the child may have written a few more samples before the signal
    for line in lines.map_while(Result::ok) {
        if let Some(k) = line.strip_prefix("s ") {
            written = k.parse::<u64>().unwrap() + 1;
        }
    }
    assert!(!dest.exists(), "an unfinished log reached its destination");
    assert!(tmp.exists(), "no temporary file {tmp:?}");
    let r = read_with_python(&tmp);
    let get = |k: &str| r[k].parse::<u64>().unwrap();
    let (chunks, messages, samples) = (get("chunks"), get("messages"), get("samples"));
    println!(
        "SIGKILL after {written} samples ({} messages): recovered {messages} messages \
         ({samples} samples) in {chunks} complete chunks; {} messages of the unfinished \
         chunk lost; reader stopped with {}",
        5 * written,
        5 * (written - samples),
        r["end"]
    );
    assert_eq!(get("bad"), 0, "wrong values");
    assert_eq!(get("contiguous"), 1, "samples missing or repeated");
    assert!(chunks >= 5 && chunks >= flushed_chunks, "{r:?}");
    // every message of every completed chunk, and only those
    assert_eq!(samples, chunks * u64::from(CHUNK), "{r:?}");
    assert_eq!(messages, 5 * samples);
    assert!(samples <= written && written - samples < u64::from(CHUNK) + 10);
    assert_ne!(
        r["end"], "footer",
        "a killed writer cannot have written a footer"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn finished_file_appears_only_complete() {
    let dir = scratch("atomic");
    let dest = dir.join("done.mcap");
    let n = 3000u64;
    let watcher = {
        let dest = dest.clone();
        std::thread::spawn(move || {
            // polls the destination; the first time it exists it must hold
            // the whole run
            for _ in 0..200_000 {
                if let Ok(bytes) = std::fs::read(&dest) {
                    return Some(bytes);
                }
                std::thread::sleep(Duration::from_micros(50));
            }
            None
        })
    };
    let names = ["y".to_string(), "y_dot".to_string()];
    let mut f = McapFile::create_with_chunk(&dest, &names, CHUNK).unwrap();
    let tmp = f.temp_path().to_path_buf();
    assert_ne!(tmp, dest);
    assert_eq!(
        tmp.parent(),
        dest.parent(),
        "rename must stay on one file system"
    );
    let mut lp = Loop::new();
    for k in 0..n {
        lp.step(k, &mut f);
        if k % 500 == 0 {
            assert!(!dest.exists(), "destination exists before finish");
            assert!(tmp.exists());
        }
    }
    assert_eq!(f.finish().unwrap(), dest);
    assert!(!tmp.exists(), "temporary file left behind");
    let seen = watcher
        .join()
        .unwrap()
        .expect("the watcher never saw the file");
    for bytes in [seen, std::fs::read(&dest).unwrap()] {
        let summary = mcap::Summary::read(&bytes).unwrap().expect("summary");
        let stats = summary.stats.expect("statistics");
        assert_eq!(stats.message_count, 5 * n);
        assert_eq!(stats.chunk_count as u64, n / u64::from(CHUNK));
        let mut count = 0u64;
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            m.unwrap();
            count += 1;
        }
        assert_eq!(count, 5 * n);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
