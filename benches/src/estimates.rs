//! Reads criterion's results back (`<criterion dir>/<group>/<id>/new/
//! estimates.json`), so that a benchmark binary can print ratios of the
//! benchmarks it has just run.

use std::path::PathBuf;
use std::time::SystemTime;

/// The directory criterion writes to, found the way criterion finds it:
/// `$CRITERION_HOME`, else `$CARGO_TARGET_DIR/criterion`, else the target
/// directory reported by `cargo metadata`, else `target/criterion`.
pub fn criterion_dir() -> PathBuf {
    if let Some(home) = std::env::var_os("CRITERION_HOME") {
        return PathBuf::from(home);
    }
    if let Some(target) = std::env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(target).join("criterion");
    }
    let from_metadata = std::env::var_os("CARGO").and_then(|cargo| {
        let out = std::process::Command::new(cargo)
            .args(["metadata", "--format-version", "1", "--no-deps"])
            .output()
            .ok()?;
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
        Some(PathBuf::from(v.get("target_directory")?.as_str()?))
    });
    from_metadata
        .map(|t| t.join("criterion"))
        .unwrap_or_else(|| PathBuf::from("target/criterion"))
}

/// One benchmark's estimates, ns per iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Median of the per-iteration times of the samples.
    pub median: f64,
    /// Lower bound of the 95 % confidence interval of the median.
    pub median_lo: f64,
    /// Upper bound of the 95 % confidence interval of the median.
    pub median_hi: f64,
    /// Mean per-iteration time.
    pub mean: f64,
}

/// The estimates of benchmark `group/id`, if criterion wrote them at or
/// after `since` (so that a ratio never mixes two runs).
pub fn read(group: &str, id: &str, since: SystemTime) -> Option<Estimate> {
    let path = criterion_dir()
        .join(group)
        .join(id)
        .join("new")
        .join("estimates.json");
    let modified = std::fs::metadata(&path).ok()?.modified().ok()?;
    if modified < since {
        return None;
    }
    let text = std::fs::read_to_string(&path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let point = |name: &str| v.get(name)?.get("point_estimate")?.as_f64();
    let ci = |name: &str, bound: &str| {
        v.get(name)?
            .get("confidence_interval")?
            .get(bound)?
            .as_f64()
    };
    Some(Estimate {
        median: point("median")?,
        median_lo: ci("median", "lower_bound")?,
        median_hi: ci("median", "upper_bound")?,
        mean: point("mean")?,
    })
}
