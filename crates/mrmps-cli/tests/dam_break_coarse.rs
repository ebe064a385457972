//! Coarse dam break (H/d = 30, `--spacing-scale 4`) through the command line,
//! to t = 1.0 s (t·√(g/H) ≈ 4.0): physical sanity at stated bounds
//! (docs/VALIDATION.md, "Dam break"). Measured at this resolution: the front
//! reaches the right wall at t* = 2.58, P1 first exceeds 0.1 ρgH at t* = 2.76.

use std::path::PathBuf;
use std::process::Command;

const H: f64 = 0.6;
const G: f64 = 9.81;
const RHO_G_H: f64 = 1000.0 * G * H;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrmps-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The first time a column reaches `level` (None if never).
fn first_time(t: &[f64], v: &[f64], level: f64) -> Option<f64> {
    t.iter()
        .zip(v)
        .find(|(_, &x)| x.is_finite() && x >= level)
        .map(|(&t, _)| t)
}

#[test]
fn coarse_dam_break_is_physically_sane() {
    let out = out_dir("dam-break-coarse");
    let case = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../cases/dam_break_single.toml");
    let status = Command::new(env!("CARGO_BIN_EXE_mrmps"))
        .args(["run", case.to_str().unwrap()])
        .args(["--spacing-scale", "4", "--end-time", "1.0", "--quiet"])
        .args(["--set", "time.frame_interval=0.5"])
        .args(["--out", out.to_str().unwrap()])
        .status()
        .expect("run mrmps");
    assert!(status.success(), "mrmps run failed: {status:?}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    // Mass: 60 × 30 fluid particles, none lost (spray removal would count here).
    let fluid = summary["particles"]["fluid"].as_u64().unwrap();
    let removed = summary["particles"]["removed_fluid"].as_u64().unwrap();
    assert_eq!(fluid + removed, 1800);
    assert_eq!(removed, 0, "no particle may leave the tank before t = 1 s");

    let (header, rows) = mrmps::io::csv::read_csv(&out.join("timeseries.csv")).unwrap();
    let col = |name: &str| {
        let k = header.iter().position(|h| h == name).unwrap();
        rows.iter().map(|r| r[k]).collect::<Vec<f64>>()
    };
    let t_star: Vec<f64> = col("t").iter().map(|t| t * (G / H).sqrt()).collect();
    let front = col("front_x");
    let p1: Vec<f64> = col("P1").iter().map(|p| p / RHO_G_H).collect();

    // The front reaches the right wall (x = 3.22 m, less 1.5 spacings) within
    // t* ∈ [2.2, 2.9]: shallow-water theory gives 2.0 (front speed 2√(gH)), the
    // experiment's P1 rise 2.48, published particle codes 2.4-2.6.
    let arrival = first_time(&t_star, &front, 3.22 - 0.03).expect("front never reaches the wall");
    assert!(
        (2.2..=2.9).contains(&arrival),
        "front arrival t* = {arrival}"
    );
    // On its way: at t* = 1.5 the front is at x/H ∈ [3.2, 4.2] (Martin & Moyce
    // and Koshizuka & Oka, rescaled: about 3.7; measured here 3.6).
    let k = t_star.iter().position(|&t| t >= 1.5).unwrap();
    let x_over_h = front[k] / H;
    assert!(
        (3.2..=4.2).contains(&x_over_h),
        "front x/H = {x_over_h} at t* = 1.5"
    );

    // P1 stays at zero until the front arrives, then rises above 0.1 ρgH
    // within 0.6 in t* (experiment: 2.48 after an arrival near 2.4).
    for (&t, &p) in t_star.iter().zip(&p1) {
        if t < arrival - 0.05 {
            assert!(
                p.abs() < 0.02,
                "P1 = {p} ρgH at t* = {t}, before the front arrives"
            );
        }
    }
    let rise = first_time(&t_star, &p1, 0.1).expect("P1 never rises");
    assert!(
        rise >= arrival - 0.05 && rise <= arrival + 0.6,
        "P1 rise t* = {rise}, arrival {arrival}"
    );
    // After the impact the mean wall pressure over t* ∈ [3, 4] is of the order of
    // the experiment's (0.55 ρgH there): between 0.2 and 1.0 ρgH.
    let window: Vec<f64> = t_star
        .iter()
        .zip(&p1)
        .filter(|(t, p)| (3.0..=4.0).contains(*t) && p.is_finite())
        .map(|(_, &p)| p)
        .collect();
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    assert!(
        (0.2..=1.0).contains(&mean),
        "mean P1 over t* ∈ [3, 4] = {mean} ρgH"
    );

    // No fluid particle of the last frame has gone through a wall or the floor:
    // all lie between the side walls and above the floor. Spray thrown above the
    // 2 m walls by the first impact is counted and bounded: at most 0.5 % of the
    // fluid (measured: none at t = 1 s; 2 with the earlier correction threshold 0.5).
    let pvd = mrmps::io::PvdSeries::from_existing(&out.join("frames.pvd")).unwrap();
    let (_, last) = pvd.frames().last().expect("a frame");
    let frame = mrmps::io::vtu::read_vtu(&out.join(last)).unwrap();
    let kind = frame.array("kind").unwrap().to_scalars().unwrap();
    let mut above_walls = 0;
    for (q, k) in frame.positions.iter().zip(kind) {
        if k == 0.0 {
            assert!(
                q[0] > -0.01 && q[0] < 3.23 && q[1] > -0.01,
                "fluid particle through a wall at {q:?}"
            );
            above_walls += usize::from(q[1] > 2.0);
        }
    }
    assert!(above_walls <= 9, "{above_walls} particles above the walls");
    let _ = std::fs::remove_dir_all(&out);
}
