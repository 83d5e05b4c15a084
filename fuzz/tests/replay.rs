//! Replays every committed corpus file of every fuzz target through the
//! target's library function (the body its `fuzz_target!` calls), on
//! stable and without libFuzzer: a contract that no longer matches the
//! core fails here, under `make test`, and not only in a fuzzing run.

use std::fs;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// A target's body.
type Body = fn(&[u8]);

/// Every target, by the name of its `fuzz_targets/<name>.rs` and
/// `corpus/<name>/`.
const TARGETS: &[(&str, Body)] = &[
    ("construct", smc_fuzz::construct),
    ("step_sequence", smc_fuzz::step_sequence),
    ("observer_sequence", smc_fuzz::observer_sequence),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The names of the entries of `dir` (hidden ones skipped: libFuzzer's
/// scratch files), sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

/// Every target has a corpus and an entry above, and every corpus a
/// target: none is left out of the replay.
#[test]
fn every_target_is_replayed() {
    let listed: Vec<String> = {
        let mut v: Vec<String> = TARGETS.iter().map(|(n, _)| n.to_string()).collect();
        v.sort();
        v
    };
    let bins: Vec<String> = names(&root().join("fuzz_targets"))
        .into_iter()
        .map(|n| n.trim_end_matches(".rs").to_string())
        .collect();
    assert_eq!(bins, listed, "fuzz_targets/ against the replayed targets");
    assert_eq!(
        names(&root().join("corpus")),
        listed,
        "corpus/ against the replayed targets"
    );
}

#[test]
fn committed_corpus_honours_the_contracts() {
    let mut failed = Vec::new();
    let mut total = 0;
    for (name, run) in TARGETS {
        let dir = root().join("corpus").join(name);
        let files = names(&dir);
        assert!(!files.is_empty(), "{}: no corpus file", dir.display());
        for f in files {
            let data = fs::read(dir.join(&f)).unwrap();
            total += 1;
            if catch_unwind(AssertUnwindSafe(|| run(&data))).is_err() {
                failed.push(format!("{name}/{f}"));
            }
        }
    }
    assert!(
        failed.is_empty(),
        "{} of {total} corpus files break their target's contract (panic messages above): {failed:?}",
        failed.len()
    );
}
