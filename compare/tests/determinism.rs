//! Determinism (issue "Trustworthy runs", "Long runs"): the same seed gives
//! the same bits whatever the event-queue implementation of the ED engine
//! and whatever the number of threads of a sweep. Checked on every output
//! file, byte for byte, not only on a summary; the one file left out is
//! `timing.toml` (wall-clock time).

mod common;

use compare::scenario::pipe_fall::{self, PipeFall, PipeFallParams, RunEnd, RunOptions};
use compare::sweep::{parse_axis, run_sweep, Selection};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every file under `dir` (relative path -> bytes), the wall-clock
/// timings (`timing.toml`, in any folder) left out.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut m = common::files(dir);
    m.retain(|p, _| p.file_name().unwrap() != "timing.toml");
    m
}

/// The text of a parameter-carrying file with its `queue = "..."` line
/// (plain in params.toml, `# `-prefixed in the CSV headers) replaced by a
/// placeholder, and how many lines were replaced.
fn without_queue(bytes: &[u8]) -> (Vec<u8>, usize) {
    let mut n = 0;
    let mut out = Vec::with_capacity(bytes.len());
    for line in bytes.split_inclusive(|&b| b == b'\n') {
        let body = line.strip_prefix(b"# ").unwrap_or(line);
        if body.starts_with(b"queue = \"") {
            n += 1;
            out.extend_from_slice(b"queue = ?\n");
        } else {
            out.extend_from_slice(line);
        }
    }
    (out, n)
}

#[test]
fn every_queue_gives_the_same_bytes_in_every_file() {
    let tmp = tempfile::tempdir().unwrap();
    // A lively pile (v_rms ten times the paper's) so that the queues have
    // many events to order: thousands of collisions in 4 ms.
    let base = PipeFallParams {
        n: 200,
        t_end_ms: 4.0,
        v_rms_m_s: 0.3,
        seed: 5,
        ..PipeFallParams::default()
    };
    let opts = RunOptions {
        vtk: true,
        dump: true,
        ..RunOptions::default()
    };
    let mut outputs = Vec::new();
    for q in [
        ed::QueueKind::BinaryHeap,
        ed::QueueKind::Tournament,
        ed::QueueKind::Calendar,
    ] {
        let dir = tmp.path().join(pipe_fall::params::queue_name(q));
        let p = PipeFallParams {
            queue: q,
            ..base.clone()
        };
        let end = pipe_fall::run_with(&p, &dir, &(), &opts).unwrap();
        let RunEnd::Done(r) = end else {
            panic!("the run stopped early: {end:?}")
        };
        // Enough collisions for an ordering difference to show, the
        // dynamic preparation's included (the queues order those too).
        let all = r.collisions + r.prep.as_ref().map_or(0, |p| p.collisions);
        assert!(all > 1000, "{all} collisions");
        outputs.push((q, files(&dir), r.events));
    }
    let (q0, reference, events0) = &outputs[0];
    for (q, f, events) in &outputs[1..] {
        assert_eq!(events, events0, "{q:?} against {q0:?}");
        assert_eq!(
            f.keys().collect::<Vec<_>>(),
            reference.keys().collect::<Vec<_>>()
        );
        for (name, bytes) in f {
            let (a, na) = without_queue(bytes);
            let (b, nb) = without_queue(&reference[name]);
            // Each file names the queue at most once (parameter headers);
            // the frames do not name it.
            assert_eq!(na, nb, "{}", name.display());
            assert!(na <= 1, "{}", name.display());
            assert!(
                a == b,
                "{} differs between queues {q:?} and {q0:?}",
                name.display()
            );
        }
    }
}

#[test]
fn a_sweep_writes_the_same_bytes_with_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let base: Vec<(String, String)> = [("n", "200"), ("t_end", "2"), ("v_rms", "0.3")]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let axes = vec![
        parse_axis("eps=0.9,0.98").unwrap(),
        parse_axis("seed=1,2").unwrap(),
    ];
    let mut outputs = Vec::new();
    for threads in [1, 2] {
        let dir = tmp.path().join(format!("threads{threads}"));
        let r = run_sweep(
            &PipeFall,
            &base,
            &axes,
            &dir,
            Some(threads),
            Selection::All,
            &|_| {},
        )
        .unwrap();
        assert!(r.failed.is_empty(), "{:?}", r.failed);
        assert_eq!(r.points, 4);
        outputs.push(files(&dir));
    }
    let (one, two) = (&outputs[0], &outputs[1]);
    assert_eq!(
        one.keys().collect::<Vec<_>>(),
        two.keys().collect::<Vec<_>>()
    );
    // The summary and each point's tables and figures.
    assert!(one.len() > 4 * 10, "{:?}", one.keys());
    for (name, bytes) in one {
        assert!(
            bytes == &two[name],
            "{} differs between 1 and 2 threads",
            name.display()
        );
    }
}
