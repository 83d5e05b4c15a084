//! A design as a table: every gain of every controller, then the gain
//! conditions ([`Design`]'s `Display`).

use core::fmt;

use super::Design;
use crate::real::Real;

impl<T: Real + fmt::Display> fmt::Display for Design<T> {
    /// Every gain of every controller as a table (model units: speed in
    /// krpm), then the gain conditions.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.spec;
        let m = &s.model;
        writeln!(
            f,
            "model: An = {} 1/s, Bn = {} 1/s^2, Cn = {} krpm/(V s^2); dt = {} s, u_max = {} V, Dmax = {} krpm/s^2",
            m.an, m.bn, m.cn, s.dt, s.u_max, s.dmax
        )?;
        writeln!(
            f,
            "error dynamics: lambda = {} rad/s (time constant {} s), reaching omega_s = {} rad/s",
            self.lambda,
            self.time_constant(),
            self.omega_s
        )?;
        writeln!(f, "| controller | parameter | value | unit |")?;
        writeln!(f, "|---|---|---|---|")?;
        let rows: [(&str, &str, T, &str); 15] = [
            ("PRRL/Eker 2-SMC", "kp", s.kp, "1/s"),
            ("PRRL/Eker 2-SMC", "ki", s.ki, "1/s^2"),
            ("PRRL/Eker 2-SMC", "kd", s.kd, "-"),
            ("PRRL/Eker 2-SMC", "beta", self.beta, "1/s"),
            (
                "PRRL/Eker 2-SMC",
                "lambda1",
                self.lambda1,
                "V per unit of s",
            ),
            ("PRRL/Eker 2-SMC", "ks", self.ks, "V"),
            ("PRRL/Eker 2-SMC", "omega", self.omega, "units of s'"),
            ("PRRL 2-SMC", "k", self.k, "s^(1-alpha)/s"),
            ("PRRL 2-SMC", "alpha", self.alpha, "-"),
            ("first-order SMC", "lc", self.lambda, "1/s"),
            ("first-order SMC", "k_sw", self.ks, "V"),
            ("first-order SMC", "phi", self.phi, "units of s"),
            ("super-twisting", "lc", self.lambda, "1/s"),
            ("super-twisting", "k1", self.k1, "(krpm/s^2)^(1/2)"),
            ("super-twisting", "k2", self.k2, "krpm/s^3"),
        ];
        for (c, p, v, u) in rows {
            writeln!(f, "| {c} | {p} | {v} | {u} |")?;
        }
        match self.pid {
            Some(g) => {
                writeln!(f, "| PID (ZN) | kp | {} | V/krpm |", g.kp)?;
                writeln!(f, "| PID (ZN) | ki | {} | V/(krpm s) |", g.ki)?;
                writeln!(f, "| PID (ZN) | kd | {} | V s/krpm |", g.kd)?;
            }
            None => writeln!(f, "| PID (ZN) | - | no FOPDT equivalent | - |")?,
        }
        match self.feasibility() {
            Ok(r) => {
                for c in r.checks() {
                    writeln!(
                        f,
                        "condition {}: {} {} {} {} (margin {})",
                        c.rule,
                        c.value,
                        c.operator(),
                        c.bound,
                        if c.holds() { "holds" } else { "FAILS" },
                        c.margin()
                    )?;
                }
                if let Some(b) = self.bandwidth_bound {
                    writeln!(
                        f,
                        "bandwidth: the fastest the conditions allow, bounded by {b}"
                    )?;
                }
                Ok(())
            }
            Err(e) => writeln!(f, "conditions: {e}"),
        }
    }
}
