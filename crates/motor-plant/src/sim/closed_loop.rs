//! The closed loop: the order of events of the module docs
//! ([`super`]), monomorphised on the plant, the controller, an ideal
//! sensor, the presence of a disturbance and a lean record.

use smc_core::real::all_finite;
use smc_core::{Controller, Measurement, RPM_PER_UNIT, Reference};

use super::signals::{BLOCK, Block};
use super::{MAX_SPEED_RPM, Run, Scenario, SimError};
use crate::disturbance::Disturbance;
use crate::plant::Plant;
use crate::reference::{RefSample, ReferenceSpec};
use crate::sensor::Sensor;

/// The reference of the current sample, in rpm (what is recorded) and in
/// the controller's units, evaluated again only when the sample time
/// reaches the end of the interval over which the reference holds its
/// value ([`ReferenceSpec::held_until`]): a step or a constant costs one
/// comparison per sample instead of a call and three divisions, and the
/// values are the same, bit for bit, as evaluating every sample.
struct HeldReference {
    spec: ReferenceSpec,
    until: f64,
    rpm: RefSample,
    model: Reference<f64>,
}

impl HeldReference {
    fn new(spec: ReferenceSpec) -> Self {
        Self {
            spec,
            until: f64::NEG_INFINITY,
            rpm: RefSample::default(),
            model: Reference::default(),
        }
    }

    /// The reference at `t` (s, not NaN).
    #[inline(always)]
    fn at(&mut self, t: f64) -> (RefSample, Reference<f64>) {
        if t >= self.until {
            self.evaluate(t);
        }
        (self.rpm, self.model)
    }

    #[inline(never)]
    fn evaluate(&mut self, t: f64) {
        let rs = self.spec.eval(t);
        self.rpm = rs;
        self.model = Reference::new(
            rs.r / RPM_PER_UNIT,
            rs.r_dot / RPM_PER_UNIT,
            rs.r_ddot / RPM_PER_UNIT,
        );
        self.until = self.spec.held_until(t);
    }
}

/// The closed loop, monomorphised on an ideal sensor (`IDEAL`: no sensor
/// model and no angle), on the presence of a disturbance (`DIST`) and on
/// a recorded set within `Record::METRICS` (`LEAN`: only those signals are
/// stored per sample).
/// Exactly the order of events of the module docs. Compiled for the
/// processor's encoding where it has one ([`crate::cpu::host_encoded`]).
#[inline(never)]
pub(super) fn run_loop<
    const N: usize,
    P: Plant<N>,
    C: Controller<f64>,
    const IDEAL: bool,
    const DIST: bool,
    const LEAN: bool,
>(
    scenario: &Scenario,
    plant: P,
    controller: &mut C,
    dist: Disturbance,
    run: &mut Run,
) -> Result<(), SimError> {
    crate::cpu::host_encoded(Loop::<N, P, C, IDEAL, DIST, LEAN> {
        scenario,
        plant,
        controller,
        dist,
        run,
    })
}

/// The arguments of [`run_loop`] as a [`pulp::WithSimd`] operation: its
/// `with_simd`, the whole loop, is inlined into the function pulp compiles
/// for the features it enables.
struct Loop<'a, const N: usize, P, C, const IDEAL: bool, const DIST: bool, const LEAN: bool> {
    scenario: &'a Scenario,
    plant: P,
    controller: &'a mut C,
    dist: Disturbance,
    run: &'a mut Run,
}

impl<
    const N: usize,
    P: Plant<N>,
    C: Controller<f64>,
    const IDEAL: bool,
    const DIST: bool,
    const LEAN: bool,
> pulp::WithSimd for Loop<'_, N, P, C, IDEAL, DIST, LEAN>
{
    type Output = Result<(), SimError>;

    /// The whole loop, inlined into the function pulp compiles.
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let Loop {
            scenario,
            mut plant,
            controller,
            mut dist,
            run,
        } = self;
        let dt = scenario.dt;
        let n = scenario.samples();
        let substeps = scenario.substeps;
        let h = dt / f64::from(substeps);
        let limit = scenario.actuator_limit.unwrap_or(f64::INFINITY);
        let y_dot_given = scenario.measure_y_dot;

        plant.reset();
        controller.reset();
        let mut x = plant.initial_state();
        let mut d_now = if DIST { dist.eval(0.0) } else { 0.0 };
        let out0 = plant.output(&x, 0.0, d_now);
        let has_angle = plant.angle_rev(&x).is_some();
        let mut angle = plant.angle_rev(&x).unwrap_or(0.0);
        let need_angle = !IDEAL && scenario.sensor.encoder_cpr.is_some();
        let integrate_angle = need_angle && !has_angle;
        let mut sensor = Sensor::new(&scenario.sensor, dt, out0.y, out0.y_dot, angle)?;

        run.prepare(n, &P::STATE_NAMES, dt, substeps, y_dot_given)?;
        let mut block = Block::<N>::new();
        let mut reference = HeldReference::new(scenario.reference);
        let mut u_applied = 0.0;
        let mut k = 0;
        let upper = crate::cpu::UpperGuard::new();
        while k < n {
            let len = BLOCK.min(n - k);
            // no stale upper register halves slowing the block (crate::cpu)
            upper.clear();
            for j in 0..len {
                // through i64, exact as usize (k + j < n, a buffer length, is
                // at most isize::MAX): one conversion instruction instead of
                // the unsigned sequence
                let t = (k + j) as i64 as f64 * dt;
                let (rs, r) = reference.at(t);
                let out = plant.output(&x, u_applied, d_now);
                // within the physical range (NaN is not), `y'` finite
                if !(out.y.abs() <= MAX_SPEED_RPM && all_finite([out.y_dot])) {
                    block.flush(run, j);
                    run.diverged_at = Some(t);
                    return Ok(());
                }
                let (ym, ydm, count) = if IDEAL {
                    (out.y, out.y_dot, None)
                } else {
                    if has_angle && need_angle {
                        angle = plant.angle_rev(&x).unwrap_or(angle);
                    }
                    let reading = sensor.measure(out.y, out.y_dot, angle);
                    (reading.y, reading.y_dot, reading.count)
                };
                let m = Measurement {
                    y: ym / RPM_PER_UNIT,
                    y_dot: if y_dot_given {
                        Some(ydm / RPM_PER_UNIT)
                    } else {
                        None
                    },
                    count,
                };
                let o = controller.step(&r, &m);
                let u = if all_finite([o.u]) { o.u } else { 0.0 };
                // `f64::clamp`'s two comparisons (`maxsd`, `minsd`), without its
                // check per sample that the bounds are ordered (`limit` is
                // positive, validated)
                u_applied = u;
                if u_applied < -limit {
                    u_applied = -limit;
                }
                if u_applied > limit {
                    u_applied = limit;
                }
                controller.applied(u_applied);

                block.t[j] = t;
                if LEAN {
                    // the signals of `Record::METRICS`, the recorded set being
                    // among them; none outside it is stored (a store nobody
                    // reads still takes a slot of the store buffer)
                    block.r[j] = rs.r;
                    block.y_true[j] = out.y;
                    block.u[j] = o.u;
                    block.u_applied[j] = u_applied;
                    block.s[j] = o.s;
                } else {
                    block.r[j] = rs.r;
                    block.r_dot[j] = rs.r_dot;
                    block.r_ddot[j] = rs.r_ddot;
                    block.y_true[j] = out.y;
                    block.y_dot_true[j] = out.y_dot;
                    block.y_meas[j] = ym;
                    block.y_dot_meas[j] = ydm;
                    block.u[j] = o.u;
                    block.u_applied[j] = u_applied;
                    block.u_eq[j] = o.u_eq;
                    block.u_sw[j] = o.u_sw;
                    block.s[j] = o.s;
                    block.s_dot[j] = o.s_dot;
                    block.e[j] = o.e;
                    block.e_dot[j] = o.e_dot;
                    block.status[j] = o.status.0;
                    block.d[j] = d_now;
                    block.states[j].copy_from_slice(x.as_slice());
                }

                if !DIST && !integrate_angle {
                    for _ in 0..substeps {
                        plant.advance(&mut x, u_applied, [0.0; 3], h);
                    }
                    continue;
                }
                let mut d0 = d_now;
                for i in 0..substeps {
                    let t0 = t + f64::from(i) * h;
                    let (dm, d1) = if DIST {
                        (dist.eval(t0 + 0.5 * h), dist.eval(t0 + h))
                    } else {
                        (0.0, 0.0)
                    };
                    if integrate_angle {
                        let y0 = plant.output(&x, u_applied, d0).y;
                        plant.advance(&mut x, u_applied, [d0, dm, d1], h);
                        let y1 = plant.output(&x, u_applied, d1).y;
                        angle += 0.5 * (y0 + y1) / 60.0 * h;
                    } else {
                        plant.advance(&mut x, u_applied, [d0, dm, d1], h);
                    }
                    d0 = d1;
                }
                d_now = d0;
            }
            block.flush(run, len);
            k += len;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Column, PlantSpec, Record, simulate_any_into};
    use super::*;
    use crate::disturbance::DisturbanceSpec;
    use crate::sensor::SensorSpec;
    use crate::{ControllerSetup, ControllerSpec};

    /// Every buffer as bits, in the order of [`Record::NAMES`].
    fn bits(run: &Run) -> Vec<Vec<u64>> {
        Record::NAMES
            .iter()
            .map(|name| match run.column(name).expect("a signal") {
                Column::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
                Column::U8(v) => v.iter().map(|&x| u64::from(x)).collect(),
            })
            .collect()
    }

    /// The loop compiled for x86-64-v3 gives the baseline copy's bits
    /// (crate::cpu): every variant of the loop (ideal or modelled sensor,
    /// with or without a disturbance, lean or whole record), the designed
    /// and the general power, a two-state and a four-state plant.
    #[test]
    fn both_encodings_give_the_same_bits() {
        if !crate::cpu::has_v3() {
            eprintln!("no x86-64-v3 here: the baseline copy is compared with itself");
        }
        let encoder = SensorSpec {
            noise_rms: 0.5,
            seed: 3,
            encoder_cpr: Some(1024),
            delay_samples: 1,
            ..SensorSpec::default()
        };
        let step = DisturbanceSpec::Step {
            at: 0.1,
            amplitude: -120.0,
        };
        let mut cases = Vec::new();
        for (spec, alpha) in [
            (ControllerSpec::prrl(), None),
            (ControllerSpec::prrl(), Some(0.7)),
        ] {
            let mut spec = spec;
            if let (ControllerSpec::Prrl { alpha: a, .. }, Some(v)) = (&mut spec, alpha) {
                *a = v;
            }
            cases.push((Scenario::default(), spec));
            cases.push((
                Scenario {
                    disturbances: vec![step],
                    ..Scenario::default()
                },
                spec,
            ));
            cases.push((
                Scenario {
                    sensor: encoder,
                    ..Scenario::default()
                },
                spec,
            ));
        }
        cases.push((
            Scenario {
                plant: PlantSpec::Drive {
                    params: crate::DriveParams::default(),
                },
                sensor: encoder,
                disturbances: vec![DisturbanceSpec::Step {
                    at: 0.1,
                    amplitude: 2e-3,
                }],
                substeps: 4,
                duration: 0.2,
                ..Scenario::default()
            },
            ControllerSpec::eker_tanh(),
        ));
        for (sc, spec) in cases {
            for record in [Record::ALL, Record::from_names(["y_true", "u"]).unwrap()] {
                let setup = ControllerSetup::new(spec);
                let (mut host, mut base) = (Run::recording(record), Run::recording(record));
                simulate_any_into(&sc, &mut setup.build().unwrap(), &mut host).unwrap();
                crate::cpu::BASELINE_ONLY.set(true);
                let r = simulate_any_into(&sc, &mut setup.build().unwrap(), &mut base);
                crate::cpu::BASELINE_ONLY.set(false);
                r.unwrap();
                assert!(host.len() > 1000, "{spec:?}");
                assert_eq!(bits(&host), bits(&base), "{spec:?} {sc:?}");
            }
        }
    }
}
