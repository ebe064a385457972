//! The pressure-noise guard of issue 14: the coarse dam break (H/d = 30, the
//! shipped case at spacing scale 4) to t = 1.45 s (t* = 5.86) with the shipped
//! defaults, and the raw scatter of P1 over t* ∈ [3, 5.5] as `mrmps validate`
//! measures it (validation/noise.rs). Measured 0.258 ρgH at commit c490892, and
//! 0.236 since the kept AMG hierarchy (5bd6a50), which changes only the
//! round-off (docs/VALIDATION.md, "Round-off spread"); the bound leaves 15 % over
//! the larger for round-off changes of a chaotic flow. A change that makes
//! the wall pressure noisier than that fails here. About 30 s in release.

use mrmps_engine::output;
use mrmps_engine::runner::Silent;
use mrmps_engine::validation::noise::sensor_noise;
use mrmps_engine::{case, RunOptions, Runner};
use std::path::Path;

/// Raw P1 scatter bound [ρgH]: the larger measured value, 0.258, plus 15 %.
const P1_RAW_SCATTER_BOUND: f64 = 0.30;
/// Share of negative raw P1 samples after the rise: measured 5.3 %, then 2.1 %.
const P1_NEGATIVE_SHARE_BOUND: f64 = 0.08;

#[test]
fn coarse_dam_break_p1_raw_scatter_stays_below_its_bound() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/dam_break_single.toml");
    // No frames: the probes are all this test reads.
    let overrides = ["time.end=1.45".to_string(), "time.frame_interval=10".into()];
    let case = case::load_scaled(&file, &overrides, 4.0).unwrap().case;
    let dir = std::env::temp_dir().join(format!("mrmps-noise-guard-{}", std::process::id()));
    let mut runner = Runner::start(&case, &dir, &RunOptions::default()).unwrap();
    runner.run(&mut Silent).unwrap();
    let (header, rows) = mrmps::io::read_csv(&dir.join(output::TIMESERIES)).unwrap();
    let col = |name: &str| header.iter().position(|c| c == name).unwrap();
    let (t, p1) = (col("t"), col("P1"));
    let height = 0.6;
    let rho_g_h = case.physics.density * case.physics.gravity[1].abs() * height;
    let t_scale = (case.physics.gravity[1].abs() / height).sqrt();
    let signal: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r[t] * t_scale, r[p1] / rho_g_h))
        .collect();
    let noise = sensor_noise("P1", &signal);
    std::fs::remove_dir_all(&dir).ok();
    let scatter = noise.raw_scatter.expect("the run covers t* 3-5.5");
    let negative = noise.negative_share.expect("P1 rises");
    println!("P1 raw scatter {scatter:.3} ρgH, negative share {negative:.3}");
    assert!(
        scatter < P1_RAW_SCATTER_BOUND,
        "P1 raw scatter {scatter:.3} ρgH above its bound {P1_RAW_SCATTER_BOUND}"
    );
    assert!(
        negative < P1_NEGATIVE_SHARE_BOUND,
        "P1 negative share {negative:.3} above its bound {P1_NEGATIVE_SHARE_BOUND}"
    );
}
