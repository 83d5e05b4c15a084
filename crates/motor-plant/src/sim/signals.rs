//! The signals of a run, defined once: the table at the end of this file
//! gives each signal its name, unit, place in the order, type and field in
//! an MCAP log, and the [`signals!`] macro makes from it everything that
//! names the signals one by one: [`SIGNALS`], [`Record::NAMES`], the
//! buffers of [`Run`], the row [`Sample`], the loop's [`Block`], the
//! sizing of the buffers and the access by name ([`Run::column`]).
//!
//! The order is the one the Python package shows (`SIGNAL_NAMES`): time,
//! reference, true and measured output, the controller's breakdown and
//! status, the disturbance, the plant states.

use serde::{Deserialize, Serialize};

use crate::ParamError;

/// What one sample of a signal holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SignalKind {
    /// One `f64`.
    F64,
    /// One `u8` (the controller's status bits).
    U8,
    /// One `f64` per plant state, stored row-major (`n_states` entries per
    /// sample).
    States,
}

/// Where an MCAP log ([`crate::mcap_log`]) writes a signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LogField {
    /// The topic, one of [`crate::mcap_log::TOPICS`]; empty for the time
    /// `t`, which every message holds first.
    pub topic: &'static str,
    /// The name of the field in the topic's messages.
    pub field: &'static str,
    /// The description of the field in the topic's JSON Schema (empty for
    /// none).
    pub description: &'static str,
}

/// One signal of a [`Run`]: an entry of [`SIGNALS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Signal {
    /// The name: of the [`Run`] field, of the [`Sample`] field and in
    /// [`Record`].
    pub name: &'static str,
    /// The unit (empty where it is the plant's own: the disturbance, the
    /// states, see [`crate::plant`]).
    pub unit: &'static str,
    /// What one sample holds.
    pub kind: SignalKind,
    /// Its field in an MCAP log.
    pub log: LogField,
}

/// A signal's buffer in a [`Run`], by element type ([`Run::column`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Column<'a> {
    /// An `f64` signal (the states too, row-major).
    F64(&'a Vec<f64>),
    /// A `u8` signal.
    U8(&'a Vec<u8>),
}

/// A signal's buffer in a [`Run`], mutable ([`Run::column_mut`]).
#[derive(Debug, PartialEq)]
pub enum ColumnMut<'a> {
    /// An `f64` signal (the states too, row-major).
    F64(&'a mut Vec<f64>),
    /// A `u8` signal.
    U8(&'a mut Vec<u8>),
}

impl<'a> From<&'a Vec<f64>> for Column<'a> {
    fn from(v: &'a Vec<f64>) -> Self {
        Column::F64(v)
    }
}
impl<'a> From<&'a Vec<u8>> for Column<'a> {
    fn from(v: &'a Vec<u8>) -> Self {
        Column::U8(v)
    }
}
impl<'a> From<&'a mut Vec<f64>> for ColumnMut<'a> {
    fn from(v: &'a mut Vec<f64>) -> Self {
        ColumnMut::F64(v)
    }
}
impl<'a> From<&'a mut Vec<u8>> for ColumnMut<'a> {
    fn from(v: &'a mut Vec<u8>) -> Self {
        ColumnMut::U8(v)
    }
}

/// One value of a [`Sample`], for a writer that walks the signals in the
/// order of [`SIGNALS`] ([`Sample::values`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Value<'a> {
    F64(f64),
    U8(u8),
    States(&'a [f64]),
}

impl From<f64> for Value<'_> {
    fn from(v: f64) -> Self {
        Value::F64(v)
    }
}
impl From<u8> for Value<'_> {
    fn from(v: u8) -> Self {
        Value::U8(v)
    }
}

/// The [`SignalKind`] of a per-sample element type.
trait Element {
    const KIND: SignalKind;
}
impl Element for f64 {
    const KIND: SignalKind = SignalKind::F64;
}
impl Element for u8 {
    const KIND: SignalKind = SignalKind::U8;
}

/// Samples buffered on the stack before they are appended to the [`Run`]:
/// one `extend_from_slice` per buffer and block instead of one push per
/// buffer and sample.
pub(super) const BLOCK: usize = 64;

/// The signal table to the items that name the signals one by one. Each
/// entry: doc comment, `name: type [unit] => topic field description;`,
/// first those with one value of type `f64` or `u8` per sample, then the
/// plant states (a row of `f64` per sample), last.
macro_rules! signals {
    (
        one_per_sample {
            $(
                $(#[doc = $doc:literal])+
                $name:ident: $ty:ident [$unit:literal] => $topic:literal $field:literal $desc:literal;
            )+
        }
        $(#[doc = $sdoc:literal])+
        states [$sunit:literal] => $stopic:literal $sfield:literal $sdesc:literal;
    ) => {
        /// The index of each signal in [`SIGNALS`] (its bit in a
        /// [`Record`]).
        #[allow(non_camel_case_types)]
        #[derive(Debug, Clone, Copy)]
        enum Bit {
            $($name,)+
            states,
        }

        /// Number of signals.
        const COUNT: usize = Bit::states as usize + 1;

        /// Every signal of a [`Run`], in the order of its fields, of
        /// [`Record::NAMES`] and of the Python package's `SIGNAL_NAMES`.
        pub const SIGNALS: [Signal; COUNT] = [
            $(Signal {
                name: stringify!($name),
                unit: $unit,
                kind: <$ty as Element>::KIND,
                log: LogField { topic: $topic, field: $field, description: $desc },
            },)+
            Signal {
                name: "states",
                unit: $sunit,
                kind: SignalKind::States,
                log: LogField { topic: $stopic, field: $sfield, description: $sdesc },
            },
        ];

        impl Record {
            /// The names of the signals, in the order of the bits (and of
            /// [`SIGNALS`] and the fields of [`Run`]).
            pub const NAMES: [&'static str; COUNT] = [$(stringify!($name),)+ "states"];
        }

        /// Everything recorded by a simulation, one entry per controller
        /// sample `k` (time `t[k] = k dt`) in every `Vec` of a recorded
        /// signal (see [`Record`]; all by default), except `states`
        /// (row-major, `n_states` entries per sample). The buffers of the
        /// signals not recorded are empty.
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        pub struct Run {
            /// The signals recorded (all unless the run was made with
            /// [`Run::recording`]); a reused run keeps its set.
            #[serde(default)]
            pub recorded: Record,
            /// Controller sample period, s.
            pub dt: f64,
            /// RK4 substeps per sample.
            pub substeps: u32,
            /// Whether `y'` was given to the controller.
            pub measure_y_dot: bool,
            /// Names of the plant states (with units), `n_states` of them.
            pub state_names: Vec<String>,
            /// Number of plant states.
            pub n_states: usize,
            $(
                $(#[doc = $doc])+
                pub $name: Vec<$ty>,
            )+
            $(#[doc = $sdoc])+
            pub states: Vec<f64>,
            /// Set when the run diverged: the time (s) of the first sample
            /// whose true speed lies beyond
            /// [`MAX_SPEED_RPM`](super::MAX_SPEED_RPM) (or is not finite)
            /// or whose `y'` is not finite; the run stops there and the
            /// buffers end before it.
            pub diverged_at: Option<f64>,
        }

        /// One sample of a closed loop, the row of a [`Run`]; same units
        /// as the [`Run`] fields of the same name.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Sample<'a> {
            $(
                $(#[doc = $doc])+
                pub $name: $ty,
            )+
            $(#[doc = $sdoc])+
            pub states: &'a [f64],
        }

        impl<'a> Sample<'a> {
            /// The values in the order of [`SIGNALS`].
            pub(crate) fn values(&self) -> [Value<'a>; COUNT] {
                [$(Value::from(self.$name),)+ Value::States(self.states)]
            }
        }

        impl Run {
            /// Sample `k` as one row, for logging: `None` past the end, or
            /// when the run does not record every signal (a row has them
            /// all).
            pub fn sample(&self, k: usize) -> Option<Sample<'_>> {
                if !self.recorded.contains(Record::ALL) {
                    return None;
                }
                Some(Sample {
                    $($name: *self.$name.get(k)?,)+
                    states: self.state(k)?,
                })
            }

            /// The buffer of the signal `name` (of [`Record::NAMES`];
            /// `None` for another name); `states` is row-major.
            pub fn column(&self, name: &str) -> Option<Column<'_>> {
                Some(match name {
                    $(stringify!($name) => Column::from(&self.$name),)+
                    "states" => Column::F64(&self.states),
                    _ => return None,
                })
            }

            /// [`column`](Self::column), mutable.
            pub fn column_mut(&mut self, name: &str) -> Option<ColumnMut<'_>> {
                Some(match name {
                    $(stringify!($name) => ColumnMut::from(&mut self.$name),)+
                    "states" => ColumnMut::F64(&mut self.states),
                    _ => return None,
                })
            }

            /// Empties every buffer and reserves room for exactly `n`
            /// samples of `n_states` states in those of the recorded
            /// signals (and `t`); false when a reservation fails.
            fn clear_and_reserve(&mut self, n: usize, n_states: usize) -> bool {
                let rec = self.recorded.union(Record::T);
                $(
                    self.$name.clear();
                    if rec.has_index(Bit::$name as usize)
                        && self.$name.try_reserve_exact(n).is_err()
                    {
                        return false;
                    }
                )+
                self.states.clear();
                if rec.has_index(Bit::states as usize) {
                    let Some(len) = n.checked_mul(n_states) else {
                        return false;
                    };
                    if self.states.try_reserve_exact(len).is_err() {
                        return false;
                    }
                }
                true
            }
        }

        /// One block of recorded samples of a plant of `N` states, the
        /// fields of [`Run`] by sample: the loop stores into it and
        /// [`flush`](Self::flush)es it into the run every [`BLOCK`]
        /// samples.
        pub(super) struct Block<const N: usize> {
            $(pub(super) $name: [$ty; BLOCK],)+
            pub(super) states: [[f64; N]; BLOCK],
        }

        impl<const N: usize> Block<N> {
            pub(super) fn new() -> Self {
                Self {
                    $($name: [<$ty>::default(); BLOCK],)+
                    states: [[0.0; N]; BLOCK],
                }
            }

            /// Appends the first `len` samples of the recorded signals (and
            /// `t`) to `run`.
            pub(super) fn flush(&self, run: &mut Run, len: usize) {
                let rec = run.recorded.union(Record::T);
                $(
                    if rec.has_index(Bit::$name as usize) {
                        run.$name.extend_from_slice(&self.$name[..len]);
                    }
                )+
                if rec.has_index(Bit::states as usize) {
                    run.states.extend_from_slice(self.states[..len].as_flattened());
                }
            }
        }
    };
}

/// The signals a [`Run`] records, a set of the names of its buffers:
/// [`Record::ALL`] by default. A run that records fewer signals costs
/// less memory (8 bytes per sample and signal) and less time per sample;
/// the buffers of the signals left out stay empty, and the time `t` is
/// always recorded (it is the run's length). Nothing else changes: the
/// signals recorded are bit for bit those of a run that records all.
///
/// ```
/// use motor_plant::{ControllerSetup, Record, Run, Scenario, simulate_into};
/// let mut run = Run::recording(Record::from_names(["y_true", "u"]).unwrap());
/// let mut c = ControllerSetup::default().build().unwrap();
/// simulate_into(&Scenario::default(), &mut c, &mut run).unwrap();
/// assert_eq!(run.u.len(), run.len());
/// assert!(run.s.is_empty() && run.states.is_empty());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "Vec<String>", into = "Vec<String>")]
pub struct Record(u32);

/// The bit of `b` in a [`Record`].
const fn bit(b: Bit) -> u32 {
    1 << b as u32
}

impl Record {
    /// Every signal (the default).
    pub const ALL: Record = Record((1 << COUNT) - 1);
    /// The time alone (always recorded).
    pub const T: Record = Record(bit(Bit::t));
    /// What the step metrics of [`crate::metrics::StepResponse`] read:
    /// `t, r, y_true, u, u_applied, s`.
    pub const METRICS: Record = Record(
        bit(Bit::t)
            | bit(Bit::r)
            | bit(Bit::y_true)
            | bit(Bit::u)
            | bit(Bit::u_applied)
            | bit(Bit::s),
    );

    /// The set of the named signals (and `t`). Error:
    /// [`ParamError::Inconsistent`] naming `record` for an unknown name.
    pub fn from_names<S: AsRef<str>>(
        names: impl IntoIterator<Item = S>,
    ) -> Result<Self, ParamError> {
        let mut bits = Self::T.0;
        for name in names {
            let i = Self::NAMES.iter().position(|n| *n == name.as_ref()).ok_or(
                ParamError::Inconsistent {
                    name: "record",
                    why: "names a signal that a run does not have (see Record::NAMES)",
                },
            )?;
            bits |= 1 << i;
        }
        Ok(Self(bits))
    }

    /// Whether the signal of index `i` of [`NAMES`](Self::NAMES) is
    /// recorded.
    #[inline(always)]
    pub const fn has_index(self, i: usize) -> bool {
        self.0 & (1 << i) != 0
    }

    /// Whether the named signal is recorded (false for an unknown name).
    pub fn has(self, name: &str) -> bool {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .is_some_and(|i| self.has_index(i))
    }

    /// Whether every signal of `other` is recorded.
    pub const fn contains(self, other: Record) -> bool {
        self.0 & other.0 == other.0
    }

    /// The union of two sets.
    pub const fn union(self, other: Record) -> Record {
        Record(self.0 | other.0)
    }

    /// The names of the recorded signals, in the order of
    /// [`NAMES`](Self::NAMES).
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        Self::NAMES
            .iter()
            .enumerate()
            .filter(move |(i, _)| self.has_index(*i))
            .map(|(_, n)| *n)
    }
}

impl Default for Record {
    fn default() -> Self {
        Self::ALL
    }
}

impl TryFrom<Vec<String>> for Record {
    type Error = ParamError;
    fn try_from(names: Vec<String>) -> Result<Self, ParamError> {
        Self::from_names(names)
    }
}

impl From<Record> for Vec<String> {
    fn from(r: Record) -> Self {
        r.names().map(str::to_owned).collect()
    }
}

impl Run {
    /// The signals the step metrics read (true speed, command, applied
    /// command, `s`), for [`crate::metrics::StepMetrics::compute`].
    pub fn step_response(&self) -> crate::metrics::StepResponse<'_> {
        crate::metrics::StepResponse {
            t: &self.t,
            r: &self.r,
            y: &self.y_true,
            u: &self.u,
            u_applied: &self.u_applied,
            s: &self.s,
        }
    }

    /// An empty run that records the signals of `record` (and `t`).
    pub fn recording(record: Record) -> Self {
        Self {
            recorded: record.union(Record::T),
            ..Self::default()
        }
    }

    /// Empties every buffer and reserves room for exactly `n` samples of a
    /// plant with `names.len()` states: a fresh `Run` gets buffers of
    /// exactly that capacity, a reused one keeps its allocations (and
    /// grows them only when `n` exceeds them), so repeated runs allocate
    /// nothing. The reservations are fallible: a run too long for the
    /// memory at hand is an error naming `duration`, not an abort of the
    /// process.
    pub(super) fn prepare(
        &mut self,
        n: usize,
        names: &[&str],
        dt: f64,
        substeps: u32,
        y_dot: bool,
    ) -> Result<(), ParamError> {
        self.dt = dt;
        self.substeps = substeps;
        self.measure_y_dot = y_dot;
        if !self
            .state_names
            .iter()
            .map(String::as_str)
            .eq(names.iter().copied())
        {
            self.state_names = names.iter().map(|s| (*s).to_owned()).collect();
        }
        self.n_states = names.len();
        self.diverged_at = None;
        if !self.clear_and_reserve(n, names.len()) {
            return Err(ParamError::OutOfRange {
                name: "duration",
                range: "(0, a length whose buffers fit in memory]",
            });
        }
        Ok(())
    }

    /// Number of recorded samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The plant state at sample `k`, plant units.
    pub fn state(&self, k: usize) -> Option<&[f64]> {
        self.states.get(k * self.n_states..(k + 1) * self.n_states)
    }
}

signals! {
    one_per_sample {
        /// Time `t_k`, s.
        t: f64 ["s"] => "" "t" "time, s";
        /// Reference `r`, rpm.
        r: f64 ["rpm"] => "/reference" "r" "set point, rpm";
        /// Reference derivative `r'`, rpm/s.
        r_dot: f64 ["rpm/s"] => "/reference" "r_dot" "rpm/s";
        /// Reference second derivative `r''`, rpm/s^2.
        r_ddot: f64 ["rpm/s^2"] => "/reference" "r_ddot" "rpm/s^2";
        /// True output speed `y`, rpm.
        y_true: f64 ["rpm"] => "/plant" "y" "true speed, rpm";
        /// True `y'`, rpm/s.
        y_dot_true: f64 ["rpm/s"] => "/plant" "y_dot" "rpm/s";
        /// Measured speed (after encoder, noise, delay), rpm.
        y_meas: f64 ["rpm"] => "/measurement" "y" "measured speed, rpm";
        /// Measured `y'`, rpm/s (given to the controller only when
        /// `measure_y_dot`).
        y_dot_meas: f64 ["rpm/s"] => "/measurement" "y_dot" "measured derivative, rpm/s";
        /// Controller command `u`, V (already within the controller's `u_max`).
        u: f64 ["V"] => "/controller" "u" "command, V";
        /// Voltage applied to the plant (`u` clamped to the actuator limit), V.
        u_applied: f64 ["V"] => "/controller" "u_applied" "applied voltage, V";
        /// Equivalent-control part `u_eq`, V (controller breakdown).
        u_eq: f64 ["V"] => "/controller" "u_eq" "equivalent control, V";
        /// Switching part `u_sw`, V (controller breakdown).
        u_sw: f64 ["V"] => "/controller" "u_sw" "switching control, V";
        /// Sliding variable `s`, controller units (built from krpm errors).
        s: f64 ["krpm-based"] => "/controller" "s" "sliding variable, controller units";
        /// `s'`, controller units per second.
        s_dot: f64 ["krpm-based/s"] => "/controller" "s_dot" "";
        /// Tracking error `e = r - ym` as the controller saw it, krpm.
        e: f64 ["krpm"] => "/controller" "e" "error, krpm";
        /// `e'`, krpm/s.
        e_dot: f64 ["krpm/s"] => "/controller" "e_dot" "krpm/s";
        /// Controller status flags ([`smc_core::Status`] bits).
        status: u8 ["bits"] => "/controller" "status" "smc_core::Status bits";
        /// Disturbance `d(t_k)`, the plant's disturbance unit.
        d: f64 [""] => "/disturbance" "d" "disturbance, plant unit";
    }
    /// Plant states at `t_k`, row-major, plant units.
    states [""] => "/plant" "states" "plant states by name, plant units";
}
