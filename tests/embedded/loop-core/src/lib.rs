//! The closed loop that the firmware and the host both run, so that the two
//! sides execute the same source on the same inputs.
//!
//! Plant: the f32 nominal motor model `y'' = -An y' - Bn y + Cn u`
//! ([`NominalModel::paper`]), integrated by classical RK4 with one substep
//! of `H = 1e-4 s` per controller sample; the command is held over the
//! substep (zero-order hold). Controller at 10 kHz, reference a constant
//! 1 krpm from rest, [`STEPS`] = 5000 samples (0.5 s). The measurement is
//! the exact model state (speed and acceleration) and the encoder count of
//! the shaft angle; the encoder observer cases read only the count. A case
//! may corrupt that count from a sample on ([`CountFault`]): the sensor
//! faults of a real drive, for the supervised cases.
//!
//! Everything here is `f32` arithmetic that Rust compiles without
//! contraction (no fused multiply-add unless asked for), and every
//! transcendental goes through the pure-Rust `libm` behind `num-traits`, so
//! the results are expected to agree bit for bit between a Cortex-M4F and
//! an x86-64 host.

#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use smc_core::{Controller, Measurement, NominalModel, Output, Reference, SensorFault, Status};

pub mod cases;
pub mod retune;

pub use cases::{Case, Supervision, Visit, for_each_case};
pub use retune::{VisitRetune, for_each_retune_case, run_retuned};

/// Integration step and controller sample period, s.
pub const H: f32 = 1e-4;
/// Number of controller samples (0.5 s at 10 kHz).
pub const STEPS: u32 = 5000;
/// Constant set point, krpm (1000 rpm, the paper's step test).
pub const SET_POINT: f32 = 1.0;
/// Input limit of every controller, V.
pub const U_MAX: f32 = 12.0;

/// What one closed-loop run leaves behind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoopResult {
    /// Bits of the speed after the last substep, krpm (`f32::to_bits`).
    pub final_speed_bits: u32,
    /// FNV-1a (32 bit) over the little-endian bytes of `u.to_bits()` of
    /// every step, in order.
    pub checksum: u32,
    /// Largest `|u|` seen, as bits (to spot a saturating controller).
    pub max_abs_u_bits: u32,
    /// Steps whose output raised any status flag other than `STARTED`.
    pub flagged_steps: u32,
    /// What the encoder supervision saw, for a supervised controller.
    pub supervision: Option<SupervisionResult>,
}

/// The encoder supervision's account of one closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SupervisionResult {
    /// The fault latched at the end of the run.
    pub fault: Option<SensorFault>,
    /// The first sample (from 0) whose output raised
    /// [`Status::SENSOR_FAULT`].
    pub detected_at: Option<u32>,
    /// Count differences the supervisor ignored as glitches.
    pub glitches: u32,
}

/// A sensor fault injected into the count the loop feeds, from sample
/// `from` on (`c0` is the count the shaft gives at that sample, `c` the
/// count it gives now, modulo the counter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CountFault {
    /// The count as the shaft gives it.
    None,
    /// The count frozen at `c0` (cable off, encoder supply lost).
    Stuck {
        /// First faulted sample.
        from: u32,
    },
    /// The count mirrored about `c0`, `c0 - (c - c0)` (A/B swapped).
    Swapped {
        /// First faulted sample.
        from: u32,
    },
    /// The count shifted by `by` counts for good (a counter upset).
    Jump {
        /// First faulted sample.
        from: u32,
        /// The shift, counts.
        by: u32,
    },
}

impl CountFault {
    /// The count fed at sample `k` for the shaft's count `c`, `c0` being
    /// the shaft's count at the first faulted sample.
    pub fn apply(&self, k: u32, c: u32, c0: u32) -> u32 {
        let mask = (1u32 << COUNTER_BITS) - 1;
        match *self {
            CountFault::None => c,
            CountFault::Stuck { from } if k >= from => c0,
            CountFault::Swapped { from } if k >= from => c0.wrapping_sub(c.wrapping_sub(c0)) & mask,
            CountFault::Jump { from, by } if k >= from => c.wrapping_add(by) & mask,
            _ => c,
        }
    }

    /// The first faulted sample (`u32::MAX` for none).
    pub fn from(&self) -> u32 {
        match *self {
            CountFault::None => u32::MAX,
            CountFault::Stuck { from }
            | CountFault::Swapped { from }
            | CountFault::Jump { from, .. } => from,
        }
    }
}

impl LoopResult {
    /// The final speed, krpm.
    pub fn final_speed(&self) -> f32 {
        f32::from_bits(self.final_speed_bits)
    }
    /// The largest `|u|`, V.
    pub fn max_abs_u(&self) -> f32 {
        f32::from_bits(self.max_abs_u_bits)
    }
}

const FNV_OFFSET: u32 = 0x811c_9dc5;
const FNV_PRIME: u32 = 0x0100_0193;

/// FNV-1a over the four little-endian bytes of `word`, continuing `hash`.
#[inline]
pub fn fnv1a_u32(mut hash: u32, word: u32) -> u32 {
    for byte in word.to_le_bytes() {
        hash ^= u32::from(byte);
        hash = hash.wrapping_mul(FNV_PRIME);
    }
    hash
}

/// Model state: speed `y` (krpm) and its derivative `v` (krpm/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Plant {
    /// Speed, krpm.
    pub y: f32,
    /// Acceleration, krpm/s.
    pub v: f32,
    /// Shaft angle, revolutions (read by the encoder).
    pub theta: f32,
}

/// Counts per revolution of the loop's encoder (16-bit encoder).
pub const CPR: u32 = 65_536;
/// The encoder's counter width, bits (a 16-bit timer: it wraps).
pub const COUNTER_BITS: u8 = 16;

impl Plant {
    /// The encoder's raw counter value: `floor(theta * CPR)` modulo
    /// `2^COUNTER_BITS`.
    pub fn count(&self) -> u32 {
        let x = self.theta * CPR as f32;
        let mut n = x as i64;
        if (n as f32) > x {
            n -= 1;
        }
        (n as u32) & ((1u32 << COUNTER_BITS) - 1)
    }
}

impl Plant {
    /// One classical RK4 step of length `h` with the input `u` held.
    #[inline]
    pub fn rk4(&mut self, m: &NominalModel<f32>, u: f32, h: f32) {
        let f = |y: f32, v: f32| (v, m.accel(y, v, u, 0.0));
        let half = 0.5 * h;
        let (k1y, k1v) = f(self.y, self.v);
        let (k2y, k2v) = f(self.y + half * k1y, self.v + half * k1v);
        let (k3y, k3v) = f(self.y + half * k2y, self.v + half * k2v);
        let (k4y, k4v) = f(self.y + h * k3y, self.v + h * k3v);
        let sixth = h / 6.0;
        // theta' = y (krpm) * 1000 / 60 rev/s, with the stages of y
        let rev_per_s = 1000.0 / 60.0;
        self.theta += sixth
            * rev_per_s
            * (self.y
                + 2.0 * (self.y + half * k1y)
                + 2.0 * (self.y + half * k2y)
                + (self.y + h * k3y));
        self.y += sixth * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
        self.v += sixth * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
}

/// What a run accumulates of its commands: their checksum, the largest
/// `|u|` and the flagged steps.
pub(crate) struct Tally {
    checksum: u32,
    max_abs_u: f32,
    flagged_steps: u32,
}

impl Tally {
    pub(crate) fn new() -> Self {
        Self {
            checksum: FNV_OFFSET,
            max_abs_u: 0.0,
            flagged_steps: 0,
        }
    }

    /// One step's output (`STARTED` alone is no flag).
    pub(crate) fn add(&mut self, out: &Output<f32>) {
        self.checksum = fnv1a_u32(self.checksum, out.u.to_bits());
        self.max_abs_u = self.max_abs_u.max(out.u.abs());
        let mut flags = out.status;
        flags.0 &= !Status::STARTED.0;
        if !flags.is_empty() {
            self.flagged_steps += 1;
        }
    }

    /// A step flagged for another reason (a refused re-tune).
    pub(crate) fn flag(&mut self) {
        self.flagged_steps += 1;
    }

    /// The run's result, its final speed `y` (krpm).
    pub(crate) fn result(self, y: f32, supervision: Option<SupervisionResult>) -> LoopResult {
        LoopResult {
            final_speed_bits: y.to_bits(),
            checksum: self.checksum,
            max_abs_u_bits: self.max_abs_u.to_bits(),
            flagged_steps: self.flagged_steps,
            supervision,
        }
    }
}

/// Runs the closed loop from rest for [`STEPS`] samples, the count fed
/// corrupted by `fault`.
pub fn run<C: Controller<f32> + Supervision>(ctrl: &mut C, fault: CountFault) -> LoopResult {
    let model = NominalModel::<f32>::paper();
    let reference = Reference::constant(SET_POINT);
    let mut plant = Plant::default();
    let mut tally = Tally::new();
    let mut detected_at = None;
    let mut c0 = 0;
    for k in 0..STEPS {
        // Every case gets the encoder count too; only an encoder observer
        // reads it (the others' results do not depend on it).
        let c = plant.count();
        if k == fault.from() {
            c0 = c;
        }
        let m = Measurement::full(plant.y, plant.v).with_count(fault.apply(k, c, c0));
        let out: Output<f32> = ctrl.step(&reference, &m);
        if detected_at.is_none() && out.status.contains(Status::SENSOR_FAULT) {
            detected_at = Some(k);
        }
        tally.add(&out);
        plant.rk4(&model, out.u, H);
    }
    let supervision = ctrl
        .supervision()
        .map(|(fault, glitches)| SupervisionResult {
            fault,
            detected_at,
            glitches,
        });
    tally.result(plant.y, supervision)
}

/// A fixed-size text buffer for formatting without allocation (the
/// firmware has no heap; the host uses it too, so both print the same
/// bytes through the same `core::fmt` code).
pub struct Line {
    buf: [u8; 256],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Self {
            buf: [0; 256],
            len: 0,
        }
    }
}

impl Line {
    /// The text written so far.
    pub fn as_str(&self) -> &str {
        // Only whole `&str`s are ever appended, and a write that does not
        // fit is refused whole, so the buffer is always valid UTF-8.
        core::str::from_utf8(&self.buf[..self.len]).unwrap_or("<invalid>")
    }
}

impl core::fmt::Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        if end > self.buf.len() {
            return Err(core::fmt::Error);
        }
        self.buf[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// The result line both sides print and `run.sh` compares:
/// `RESULT <name> final_speed_bits=0x... checksum=0x... ...`, and for a
/// supervised controller `sensor_fault=<name or none> detected_at=<sample
/// or none> glitches=<n>`.
pub fn result_line(name: &str, r: &LoopResult) -> Line {
    use core::fmt::Write;
    let mut line = Line::default();
    let _ = write!(
        line,
        "RESULT {name} final_speed_bits={:#010x} checksum={:#010x} final_speed_krpm={:?} max_abs_u_V={:?} flagged_steps={}",
        r.final_speed_bits,
        r.checksum,
        r.final_speed(),
        r.max_abs_u(),
        r.flagged_steps
    );
    if let Some(s) = r.supervision {
        let _ = write!(
            line,
            " sensor_fault={}",
            s.fault.map_or("none", SensorFault::name)
        );
        let _ = match s.detected_at {
            Some(k) => write!(line, " detected_at={k}"),
            None => write!(line, " detected_at=none"),
        };
        let _ = write!(line, " glitches={}", s.glitches);
    }
    line
}
