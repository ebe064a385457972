//! The run loop as a library type: stepping to a time, observers, a stop
//! request (checkpoint, `interrupted`), and resume giving the same state bit
//! for bit as a run that never stopped.

use mrmps_engine::output::{self, Status, Summary};
use mrmps_engine::runner::{Observer, Outcome, Progress, Written};
use mrmps_engine::{case, Case, RunOptions, Runner};
use std::path::{Path, PathBuf};

fn coarse_a1(end: f64) -> Case {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/hydrostatic_a1.toml");
    let overrides = [
        format!("time.end={end:?}"),
        "time.output_interval=0.005".into(),
        "time.frame_interval=0.01".into(),
    ];
    case::load_scaled(&file, &overrides, 8.0).expect("A1").case
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrmps-runner-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[derive(Default)]
struct Count {
    steps: u64,
    rows: usize,
    frames: Vec<String>,
    stop_after: Option<(u64, mrmps_engine::StopFlag)>,
}

impl Observer for Count {
    fn progress(&mut self, p: &Progress) {
        self.steps += 1;
        assert!(p.time <= p.end + 1e-12 && p.report.dt > 0.0);
        if let Some((n, flag)) = &self.stop_after {
            if self.steps == *n {
                flag.request(2);
            }
        }
    }
    fn written(&mut self, w: &Written) {
        match w {
            Written::Row(_) => self.rows += 1,
            Written::Frame(_, name) => self.frames.push(name.clone()),
            Written::Checkpoint(_) => {}
        }
    }
}

/// A run of `case` in `dir` stopped on request after its fifth step (a
/// checkpoint, `interrupted`).
fn stopped_after_five_steps(case: &Case, dir: &Path) -> Runner {
    let opts = RunOptions::default();
    let mut runner = Runner::start(case, dir, &opts).unwrap();
    let mut stopper = Count {
        stop_after: Some((5, opts.stop.clone())),
        ..Count::default()
    };
    assert_eq!(runner.run(&mut stopper).unwrap(), Outcome::Interrupted(2));
    runner
}

/// The bytes of the last frame of a run directory.
fn last_frame(dir: &Path) -> Vec<u8> {
    let pvd = mrmps::io::PvdSeries::from_existing(&dir.join(output::PVD)).unwrap();
    let (_, name) = pvd.frames().last().unwrap().clone();
    std::fs::read(dir.join(name)).unwrap()
}

#[test]
fn advance_observe_stop_and_resume() {
    let case = coarse_a1(0.04);
    // Straight through, stepped to a time first.
    let a = out_dir("straight");
    let mut runner = Runner::start(&case, &a, &RunOptions::default()).unwrap();
    let mut seen = Count::default();
    let steps = runner.advance_to(0.02, &mut seen).unwrap();
    assert!(steps > 0 && runner.simulation().time >= 0.02 - 1e-12);
    assert!(runner.simulation().time < 0.02 + runner.simulation().dt_max + 1e-12);
    assert_eq!(runner.outcome(), None);
    assert_eq!(Summary::read(&a).unwrap().status, Status::Running);
    assert_eq!(runner.run(&mut seen).unwrap(), Outcome::Completed);
    assert_eq!(seen.steps, runner.simulation().step_count);
    assert_eq!(seen.frames.len(), 4, "{:?}", seen.frames); // t = 0.01 … 0.04
    assert!(seen.rows >= 8);
    let summary = Summary::read(&a).unwrap();
    assert_eq!(summary.status, Status::Completed);
    assert_eq!(summary.steps, seen.steps);

    // Stopped on request after 5 steps: a checkpoint, `interrupted`.
    let b = out_dir("stopped");
    let runner = stopped_after_five_steps(&case, &b);
    assert_eq!(runner.simulation().step_count, 5);
    assert!(b.join(output::CHECKPOINT).exists());
    let summary = Summary::read(&b).unwrap();
    assert_eq!(summary.status, Status::Interrupted);
    assert!(summary.reason.unwrap().contains("step 5"));

    // Resumed to the end: the same last frame, bit for bit.
    let mut runner = Runner::resume(&b, None, &[], &RunOptions::default()).unwrap();
    assert_eq!(runner.resumed_from().map(|r| r.1), Some(5));
    assert_eq!(
        runner.run(&mut Count::default()).unwrap(),
        Outcome::Completed
    );
    assert_eq!(last_frame(&a), last_frame(&b));
    assert_eq!(
        std::fs::read(a.join(output::TIMESERIES)).unwrap(),
        std::fs::read(b.join(output::TIMESERIES)).unwrap()
    );
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_bad_output_directory_is_refused_before_any_step() {
    let case = coarse_a1(0.01);
    let file = out_dir("a-file");
    std::fs::write(&file, b"not a directory").unwrap();
    let err = Runner::start(&case, &file, &RunOptions::default()).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("cannot be written"), "{err}");
    let _ = std::fs::remove_file(file);
}

#[test]
fn a_resumed_run_writes_rows_and_frames_at_a_changed_interval_from_the_checkpoint_on() {
    let case = coarse_a1(0.04);
    let dir = out_dir("rescheduled");
    let t0 = stopped_after_five_steps(&case, &dir).simulation().time;
    // The stored schedule's next row is at 0.005 s, after several steps; a row
    // at every step and a frame every 0.002 s are asked from here on.
    let set = [
        "time.output_interval=1e-9".to_string(),
        "time.frame_interval=0.002".to_string(),
        "time.end=0.02".to_string(),
    ];
    let mut runner = Runner::resume(&dir, None, &set, &RunOptions::default()).unwrap();
    let mut seen = Count::default();
    assert_eq!(runner.run(&mut seen).unwrap(), Outcome::Completed);
    assert_eq!(seen.rows as u64, seen.steps, "one row at every step");
    let t1 = runner.simulation().time;
    let expected = ((t1 - t0) / 0.002 + 1e-9).floor() as usize;
    assert_eq!(
        seen.frames.len(),
        expected,
        "frames between t = {t0} and {t1} s at 0.002 s"
    );
    let _ = std::fs::remove_dir_all(dir);
}
