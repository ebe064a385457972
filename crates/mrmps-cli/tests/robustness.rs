//! Robust runs through the command line (issue 6): every class of bad input is
//! refused with exit code 2 and a message naming the file, key and value; an
//! instability stops with exit code 3 and a reason; checkpoints restart exactly;
//! a killed run leaves complete files; SIGINT / SIGTERM checkpoint and `resume`
//! completes. Every run is the hydrostatic tank at L = 0.08 m (144 fluid
//! particles, a few milliseconds per step).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_mrmps");

/// A fresh directory under the system temp dir, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::SeqCst);
        let d = std::env::temp_dir().join(format!("mrmps-robust-{tag}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("temp dir");
        Scratch(d)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Writes a case file and returns its path.
    fn case(&self, text: &str) -> PathBuf {
        let p = self.path("case.toml");
        std::fs::write(&p, text).expect("write case");
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A small valid case (lines numbered for the assertions on line numbers).
const CASE: &str = r#"name = "tiny"
[geometry]
tank_width = 0.8
tank_height = 0.96
spacing = 0.08

[[geometry.fluid]]
origin = [0.0, 0.0]
size = [0.8, 0.48]

[time]
end = 0.05
dt_max = 1.0e-3
output_interval = 0.005
frame_interval = 0.01

[[probes]]
kind = "pressure"
name = "p"
x = 0.4
y = 0.1
radius = 0.1

[[probes]]
kind = "wall_pressure"
name = "w"
x = 0.8
y = 0.2
size = 0.1

[[probes]]
kind = "height"
name = "h"
x = 0.4

[[probes]]
kind = "front"
name = "f"
"#;

fn mrmps(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run mrmps")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `mrmps run CASE --quiet --out DIR ARGS...` on the case text.
fn run_case(s: &Scratch, text: &str, args: &[&str]) -> Output {
    let case = s.case(text);
    let out = s.path("out");
    let mut all = vec![
        "run",
        case.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    mrmps(&all)
}

/// Asserts exit code 2, no panic, and that stderr contains every `needle`.
fn assert_refused(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "missing {n:?} in: {err}");
    }
}

fn refused(text: &str, args: &[&str], needles: &[&str]) {
    let s = Scratch::new("bad");
    let o = run_case(&s, text, args);
    assert_refused(&o, needles);
    assert!(
        !s.path("out").join("frames").exists(),
        "no output may be written for a refused case"
    );
}

#[test]
fn unknown_key_in_the_file_names_the_line_and_the_nearest_key() {
    let text = CASE.replace("dt_max = 1.0e-3", "dt_mx = 1.0e-3");
    refused(
        &text,
        &[],
        &[
            "case.toml:13: time.dt_mx: unknown key `dt_mx` in [time]; did you mean `dt_max`?",
            "allowed: `end`, `courant`",
        ],
    );
    let text = CASE.replace("[physics]", "").replace("[time]", "[tme]");
    refused(&text, &[], &["case.toml:11: tme", "did you mean `time`?"]);
}

#[test]
fn unknown_key_in_an_override_names_the_set() {
    refused(
        CASE,
        &["--set", "solver.pair_stabilizer.strenght=2"],
        &[
            "--set solver.pair_stabilizer.strenght=2",
            "did you mean `strength`?",
        ],
    );
    refused(
        CASE,
        &["--set", "probes[1].kind=wall_presure"],
        &["did you mean \"wall_pressure\"?"],
    );
}

#[test]
fn wrong_types_name_the_value_and_the_expected_type() {
    let text = CASE.replace("spacing = 0.08", "spacing = \"fine\"");
    refused(
        &text,
        &[],
        &["case.toml:5: geometry.spacing: wrong type: found string \"fine\", expected f64"],
    );
    refused(
        CASE,
        &["--set", "solver.collision.enabled=maybe"],
        &["--set solver.collision.enabled=maybe", "expected a boolean"],
    );
    refused(
        CASE,
        &["--set", "probes[0].x=[1,"],
        &["not a valid TOML value"],
    );
}

#[test]
fn missing_required_values_are_named() {
    let text = CASE.replace("spacing = 0.08\n", "");
    refused(
        &text,
        &[],
        &["case.toml:2: geometry: missing required key `spacing`"],
    );
    let text = CASE.replace("name = \"tiny\"\n", "");
    refused(&text, &[], &["missing required key `name`"]);
}

#[test]
fn non_positive_spacing_density_time_step_and_end_time() {
    for (set, needle) in [
        (
            "geometry.spacing=0",
            "geometry.spacing=0: 0: must be a positive number",
        ),
        (
            "physics.density=-1000",
            "physics.density=-1000: -1000: must be a positive number",
        ),
        (
            "time.dt_max=-1e-3",
            "time.dt_max=-1e-3: -0.001: must be a positive number",
        ),
        ("time.end=0", "time.end=0: 0: must be a positive number"),
        (
            "time.frame_interval=nan",
            "time.frame_interval=nan: NaN: must be a positive",
        ),
    ] {
        refused(CASE, &["--set", set], &[needle]);
    }
    let text = CASE.replace("end = 0.05", "end = -2.0");
    refused(
        &text,
        &[],
        &["case.toml:12: time.end: -2: must be a positive number of seconds"],
    );
    refused(CASE, &["--end-time=-1"], &["--end-time -1"]);
    refused(CASE, &["--spacing-scale", "0"], &["--spacing-scale 0"]);
    refused(
        CASE,
        &["--checkpoint-every", "0"],
        &["--checkpoint-every 0"],
    );
}

#[test]
fn fluid_block_outside_the_tank() {
    let text = CASE.replace("origin = [0.0, 0.0]", "origin = [0.4, 0.0]");
    refused(
        &text,
        &[],
        &[
            "case.toml:7: geometry.fluid[0]: block from (0.4, 0) to (",
            "lies outside the tank [0, 0.8] × [0, 0.96]",
        ],
    );
}

#[test]
fn overlapping_fluid_blocks() {
    let text = format!("{CASE}\n[[geometry.fluid]]\norigin = [0.0, 0.4]\nsize = [0.16, 0.16]\n");
    refused(
        &text,
        &[],
        &[
            "geometry.fluid[1]: overlaps geometry.fluid[0]",
            "may touch but not overlap",
        ],
    );
    // Touching blocks are fine.
    let text = format!("{CASE}\n[[geometry.fluid]]\norigin = [0.0, 0.48]\nsize = [0.16, 0.16]\n");
    let s = Scratch::new("touch");
    let o = run_case(&s, &text, &["--end-time", "0.002"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn probes_outside_the_tank() {
    for (set, needle) in [
        (
            "probes[0].y=1.5",
            "probes[0].y=1.5: 1.5: outside the tank: y must lie in [0, 0.96]",
        ),
        (
            "probes[0].radius=0",
            "probes[0].radius=0: 0: must be a positive number",
        ),
        ("probes[1].x=0.4", "covers no wall particle"),
        (
            "probes[1].y=-0.5",
            "probes[1].y=-0.5: -0.5: outside the tank",
        ),
        (
            "probes[2].x=-0.1",
            "probes[2].x=-0.1: -0.1: outside the tank",
        ),
        (
            "probes[3].floor_y=2",
            "probes[3].floor_y=2: 2: outside the tank",
        ),
        (
            "probes[3].band=-1",
            "probes[3].band=-1: -1: must be a positive number",
        ),
    ] {
        refused(CASE, &["--set", set], &[needle]);
    }
    let text = CASE.replace("x = 0.8\n", "x = 3.0\n");
    refused(
        &text,
        &[],
        &["case.toml:27: probes[1].x: 3: outside the tank"],
    );
}

#[test]
fn too_few_dummy_layers_for_the_laplacian_radius() {
    refused(
        CASE,
        &["--set", "geometry.dummy_layers=2"],
        &[
            "geometry.dummy_layers=2: 2: too few",
            "at least 3 dummy layers",
        ],
    );
    refused(
        CASE,
        &[
            "--set",
            "geometry.dummy_layers=3",
            "--set",
            "solver.re_lap_factor=6",
        ],
        &["at least 5 dummy layers"],
    );
}

#[test]
fn tank_not_a_whole_number_of_spacings_is_a_warning() {
    let s = Scratch::new("warn");
    let text = CASE
        .replace("tank_width = 0.8", "tank_width = 0.85")
        .replace("x = 0.8\n", "x = 0.85\n");
    let o = run_case(&s, &text, &["--end-time", "0.002"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning: ")
            && err.contains("case.toml:3: geometry.tank_width: 0.85 m is 10.6250 spacings"),
        "{err}"
    );
}

#[test]
fn syntax_errors_and_non_utf8_files_give_the_line() {
    let text = CASE.replace("spacing = 0.08", "spacing = = 0.08");
    refused(
        &text,
        &[],
        &["case.toml:5:", "not valid TOML", "5 | spacing = = 0.08"],
    );
    let s = Scratch::new("bytes");
    let case = s.path("case.toml");
    std::fs::write(&case, b"name = \"x\"\n[geometry]\n\xc3\x28 = 1\n").unwrap();
    let o = mrmps(&["run", case.to_str().unwrap(), "--quiet"]);
    assert_refused(&o, &["case.toml:3: not UTF-8"]);
    let o = mrmps(&["run", s.path("missing.toml").to_str().unwrap()]);
    assert_refused(&o, &["missing.toml: cannot read"]);
}

#[test]
fn an_output_directory_that_cannot_be_written_is_refused_before_the_run() {
    let s = Scratch::new("outdir");
    let case = s.case(CASE);
    let file = s.path("plain-file");
    std::fs::write(&file, "x").unwrap();
    let out = file.join("run");
    let o = mrmps(&[
        "run",
        case.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_refused(
        &o,
        &["output directory", "plain-file/run", "cannot be written"],
    );
}

#[test]
fn resume_refuses_missing_truncated_and_finished_checkpoints() {
    let s = Scratch::new("resume-bad");
    let dir = s.path("out");
    std::fs::create_dir_all(&dir).unwrap();
    let o = mrmps(&["resume", dir.to_str().unwrap(), "--quiet"]);
    assert_refused(&o, &["checkpoint.bin: no checkpoint to resume from"]);
    let o = run_case(
        &s,
        CASE,
        &["--end-time", "0.004", "--checkpoint-every", "0.002"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = mrmps(&["resume", dir.to_str().unwrap(), "--quiet"]);
    assert_refused(&o, &["already at t = 0.004", "pass a later --end-time"]);
    let ck = dir.join("checkpoint.bin");
    let bytes = std::fs::read(&ck).unwrap();
    std::fs::write(&ck, &bytes[..bytes.len() / 2]).unwrap();
    let o = mrmps(&[
        "resume",
        dir.to_str().unwrap(),
        "--end-time",
        "1",
        "--quiet",
    ]);
    assert_refused(&o, &["checkpoint.bin: truncated"]);
}

/// Reads summary.json of a run directory.
fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary is JSON")
}

#[test]
fn an_injected_instability_stops_with_a_reason_and_exit_code_3() {
    for (sets, reason, kind) in [
        (
            &["time.dt_max=1.0"][..],
            "left the domain at step 1",
            "left_domain",
        ),
        (
            // Jacobi: AMG converges within 3 iterations on this small tank.
            &[
                "solver.ppe_max_iterations=3",
                "solver.ppe_preconditioner=jacobi",
            ][..],
            "pressure solve did not converge at step 0",
            "ppe_not_converged",
        ),
        (
            // A collapsing column with a Courant number so small that the step
            // falls below dt_min once the water moves at 0.16 m/s.
            &[
                "geometry.fluid[0].size=[0.32, 0.48]",
                "time.courant=1e-3",
                "time.dt_min=5e-4",
            ][..],
            "time step collapsed",
            "time_step_collapsed",
        ),
    ] {
        let s = Scratch::new("unstable");
        let mut args = vec![];
        for set in sets {
            args.extend(["--set", set]);
        }
        let o = run_case(&s, CASE, &args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(3), "{err}");
        assert!(err.contains(reason), "{err}");
        let dir = s.path("out");
        let sm = summary(&dir);
        assert_eq!(sm["status"], "failed");
        let r = sm["reason"].as_str().unwrap();
        assert!(r.contains(reason), "{r}");
        assert_eq!(sm["failure"]["kind"], kind);
        if kind != "ppe_not_converged" {
            // Which particle, and where (the fastest one for a collapsed step).
            assert!(r.contains("particle") && r.contains(") m"), "{r}");
            assert!(sm["failure"]["position"].is_array(), "{sm}");
        }
        // The last state is the last frame, and it reads back.
        let pvd = mrmps::io::PvdSeries::from_existing(&dir.join("frames.pvd")).unwrap();
        let (t, last) = pvd.frames().last().unwrap().clone();
        assert_eq!(t, sm["simulated_time"].as_f64().unwrap());
        mrmps::io::read_vtu(&dir.join(last)).expect("last frame");
    }
}

/// Compares two run directories: identical timeseries.csv, frames.pvd and
/// frames, byte for byte (the frames hold the full f64 state).
fn assert_same_outputs(a: &Path, b: &Path) {
    for f in ["timeseries.csv", "frames.pvd"] {
        let (x, y) = (
            std::fs::read_to_string(a.join(f)).unwrap(),
            std::fs::read_to_string(b.join(f)).unwrap(),
        );
        assert_eq!(x, y, "{f} differs");
    }
    let pvd = mrmps::io::PvdSeries::from_existing(&a.join("frames.pvd")).unwrap();
    assert!(pvd.frames().len() >= 5);
    for (_, f) in pvd.frames() {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs");
    }
}

#[test]
fn checkpoint_and_resume_give_the_straight_run_bit_for_bit() {
    let s = Scratch::new("exact");
    let case = s.case(CASE);
    let (straight, split) = (s.path("straight"), s.path("split"));
    // A collapsing column, so that the state changes a lot from step to step.
    let base = [
        "--quiet",
        "--set",
        "time.dt_max=2e-3",
        "--set",
        "geometry.fluid[0].size=[0.32, 0.48]",
    ];
    let o = mrmps(
        &[
            &["run", case.to_str().unwrap(), "--end-time", "0.06", "--out"][..],
            &[straight.to_str().unwrap()],
            &base,
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Half the run, checkpointing every 0.01 s (and at the end)...
    let o = mrmps(
        &[
            &["run", case.to_str().unwrap(), "--end-time", "0.03"][..],
            &[
                "--checkpoint-every",
                "0.01",
                "--out",
                split.to_str().unwrap(),
            ],
            &base,
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!((summary(&split)["checkpoint_time"].as_f64().unwrap() - 0.03).abs() < 1e-9);
    // ... then the other half.
    let o = mrmps(&[
        "resume",
        split.to_str().unwrap(),
        "--end-time",
        "0.06",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(summary(&split)["steps"], summary(&straight)["steps"]);
    assert_eq!(summary(&split)["status"], "completed");
    assert_same_outputs(&straight, &split);

    // Resuming from an earlier checkpoint drops the rows and frames after it.
    let early = s.path("early");
    let o = mrmps(
        &[
            &["run", case.to_str().unwrap(), "--end-time", "0.04"][..],
            &[
                "--checkpoint-every",
                "0.02",
                "--out",
                early.to_str().unwrap(),
            ],
            &base,
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Put back the checkpoint at t = 0.02 (the run went on to 0.04).
    let o = mrmps(
        &[
            &["run", case.to_str().unwrap(), "--end-time", "0.02"][..],
            &[
                "--checkpoint-every",
                "0.02",
                "--out",
                s.path("ck").to_str().unwrap(),
            ],
            &base,
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::copy(s.path("ck/checkpoint.bin"), early.join("checkpoint.bin")).unwrap();
    let o = mrmps(&[
        "resume",
        early.to_str().unwrap(),
        "--end-time",
        "0.06",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_outputs(&straight, &early);
}

#[cfg(unix)]
mod signals {
    use super::*;
    use std::process::{Child, Stdio};

    /// Starts a long run (20 s of simulated time: it never ends by itself here).
    fn start(s: &Scratch, extra: &[&str]) -> (Child, PathBuf) {
        let case = s.case(CASE);
        let out = s.path("out");
        let child = Command::new(BIN)
            .args(["run", case.to_str().unwrap(), "--quiet", "--end-time", "20"])
            .args(["--out", out.to_str().unwrap()])
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn mrmps");
        (child, out)
    }

    /// Waits until timeseries.csv has at least `rows` data rows.
    fn wait_for_rows(child: &mut Child, out: &Path, rows: usize) {
        let t0 = Instant::now();
        loop {
            let n = std::fs::read_to_string(out.join("timeseries.csv"))
                .map(|t| t.lines().count().saturating_sub(1))
                .unwrap_or(0);
            if n >= rows {
                return;
            }
            if let Ok(Some(status)) = child.try_wait() {
                panic!("mrmps ended early: {status:?}");
            }
            assert!(t0.elapsed() < Duration::from_secs(60), "no progress");
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    fn signal(child: &Child, sig: i32) {
        // SAFETY: kill(2) on a child process we started and have not reaped.
        let rc = unsafe { libc::kill(child.id() as libc::pid_t, sig) };
        assert_eq!(rc, 0, "kill failed");
    }

    /// Every file a run left is complete: each frame listed in frames.pvd and
    /// each frames/*.vtu reads back whole, timeseries.csv parses with times
    /// increasing, and checkpoint.bin (if any) decodes.
    fn assert_complete(out: &Path) {
        let pvd = mrmps::io::PvdSeries::from_existing(&out.join("frames.pvd")).expect("pvd");
        assert!(!pvd.frames().is_empty());
        for (_, f) in pvd.frames() {
            assert!(out.join(f).exists(), "{f} listed but missing");
        }
        let mut n = 0;
        for entry in std::fs::read_dir(out.join("frames")).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "vtu") {
                let v = mrmps::io::read_vtu(&p).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(
                    v.arrays.len(),
                    mrmps_engine::output::FRAME_ARRAYS.len(),
                    "{}",
                    p.display()
                );
                assert!(v.arrays.iter().all(|(_, a)| match a {
                    mrmps::io::OwnedArray::F64(x) => x.len() == v.positions.len(),
                    mrmps::io::OwnedArray::Vec2(x) => x.len() == v.positions.len(),
                    mrmps::io::OwnedArray::U8(x) => x.len() == v.positions.len(),
                    mrmps::io::OwnedArray::U32(x) => x.len() == v.positions.len(),
                }));
                n += 1;
            }
        }
        assert!(n >= pvd.frames().len());
        let (header, rows) =
            mrmps::io::read_csv(&out.join("timeseries.csv")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(header.len(), 7);
        assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "times increase");
        let ck = out.join("checkpoint.bin");
        if ck.exists() {
            mrmps::io::checkpoint::load(&ck).unwrap_or_else(|e| panic!("{e}"));
        }
    }

    #[test]
    fn sigkill_leaves_complete_frames_csv_and_checkpoint() {
        // A frame and a row every step and a checkpoint every 2 steps, so that
        // the kill lands in the middle of writing one of them.
        for rows in [3, 11, 24] {
            let s = Scratch::new("kill");
            let (mut child, out) = start(
                &s,
                &[
                    "--set",
                    "time.frame_interval=0.001",
                    "--set",
                    "time.output_interval=0.001",
                    "--checkpoint-every",
                    "0.002",
                ],
            );
            wait_for_rows(&mut child, &out, rows);
            while !out.join("checkpoint.bin").exists() {
                std::thread::sleep(Duration::from_millis(1));
            }
            child.kill().expect("SIGKILL");
            child.wait().unwrap();
            assert_complete(&out);
            assert_eq!(summary(&out)["status"], "running");
            // A killed run resumes from its last checkpoint.
            let t = mrmps::io::checkpoint::load(&out.join("checkpoint.bin"))
                .unwrap()
                .state
                .time;
            let end = format!("{}", t + 0.003);
            let o = mrmps(&[
                "resume",
                out.to_str().unwrap(),
                "--end-time",
                &end,
                "--quiet",
            ]);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            assert_complete(&out);
        }
    }

    #[test]
    fn sigint_and_sigterm_interrupt_with_a_checkpoint_and_resume_completes() {
        for (sig, code, name) in [
            (libc::SIGINT, 130, "SIGINT"),
            (libc::SIGTERM, 143, "SIGTERM"),
        ] {
            let s = Scratch::new("int");
            let (mut child, out) = start(&s, &[]);
            wait_for_rows(&mut child, &out, 3);
            signal(&child, sig);
            let status = child.wait().unwrap();
            assert_eq!(status.code(), Some(code), "{name}");
            let sm = summary(&out);
            assert_eq!(sm["status"], "interrupted");
            let reason = sm["reason"].as_str().unwrap();
            assert!(
                reason.contains(&format!("interrupted by {name} at step")),
                "{reason}"
            );
            assert!(reason.contains("mrmps resume"), "{reason}");
            let t = sm["simulated_time"].as_f64().unwrap();
            assert_eq!(sm["checkpoint_time"].as_f64(), Some(t));
            assert_complete(&out);
            let rows_before = mrmps::io::read_csv(&out.join("timeseries.csv"))
                .unwrap()
                .1
                .len();
            let end = format!("{}", t + 0.02);
            let o = mrmps(&[
                "resume",
                out.to_str().unwrap(),
                "--end-time",
                &end,
                "--quiet",
            ]);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            let sm = summary(&out);
            assert_eq!(sm["status"], "completed");
            assert!(sm["simulated_time"].as_f64().unwrap() >= t + 0.02 - 1e-9);
            assert_complete(&out);
            let rows = mrmps::io::read_csv(&out.join("timeseries.csv")).unwrap().1;
            assert!(rows.len() > rows_before);
        }
    }
}
