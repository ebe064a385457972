//! The pressure-noise guards of issue 14. First: the coarse dam break (H/d = 30, the
//! shipped case at spacing scale 4) to t = 1.45 s (t* = 5.86) with the shipped
//! defaults, and the raw scatter of P1 over t* ∈ [3, 5.5] as `mrmps validate`
//! measures it (validation/noise.rs), its negative share and its plateau.
//!
//! The dam break is chaotic after the impact, so the bounds come from an
//! ensemble of runs that differ only in round-off (validation/noise_ensemble.sh;
//! the history of each bound is in docs/VALIDATION.md, "Pressure noise"). With
//! the defaults of 2026-12-23 (the source's divergence within 2.6 L, dry
//! walls) the six-member ensemble reads 0.105 ± 0.013 ρgH (members
//! 0.094-0.129), 0.4 ± 0.6 % negative and a plateau of 0.487 ± 0.005, and this
//! run 0.105, 0 % and 0.496: the scatter bound lies 2.7 standard deviations
//! above the mean, the plateau's three below it. The defaults before
//! 2026-12-23 (0.159 ± 0.015, members 0.145-0.188) and before 2026-12-17
//! (scatter 0.274 ± 0.046, 4.0 % negative, plateau 0.429) fail the scatter
//! bound. With free slip in the source's divergence (`wall_slip = "free_slip"`,
//! the default since 2026-12-23, night) six members read 0.107 ± 0.018
//! (0.078-0.131), 1.3 ± 0.9 % negative (0.5-2.8 %) and a plateau of 0.500 ±
//! 0.010, and this run 0.097, 1.8 % and 0.494. The negative-share bound moved
//! from 2 % to 3.5 %, 2.5 standard deviations above the new mean: 2 % lay
//! inside the new ensemble's spread (two of six members above it), and the
//! defaults before 2026-12-17 (4.0 %) still fail it. The other two bounds are
//! unchanged. About 30 s in release.

use mrmps_engine::output;
use mrmps_engine::runner::Silent;
use mrmps_engine::validation::metrics::window_mean;
use mrmps_engine::validation::noise::sensor_noise;
use mrmps_engine::{case, RunOptions, Runner};
use std::path::Path;

/// Raw P1 scatter bound [ρgH].
const P1_RAW_SCATTER_BOUND: f64 = 0.14;
/// Share of negative raw P1 samples after the rise.
const P1_NEGATIVE_SHARE_BOUND: f64 = 0.035;
/// Lowest mean raw P1 over t* ∈ [3, 5.5] [ρgH] (the experiment: 0.544).
const P1_PLATEAU_LOWER_BOUND: f64 = 0.47;

/// P1's raw scatter, negative share and plateau (t* 3-5.5) of `case_file`
/// at `scale` to t = 1.45 s with the defaults.
fn p1_noise(case_file: &str, scale: f64) -> (f64, f64, f64) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(case_file);
    // No frames: the probes are all this test reads.
    let overrides = ["time.end=1.45".to_string(), "time.frame_interval=10".into()];
    let case = case::load_scaled(&file, &overrides, scale).unwrap().case;
    let dir = std::env::temp_dir().join(format!(
        "mrmps-noise-guard-{}-{}",
        case.name,
        std::process::id()
    ));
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
    // `mrmps validate`'s plateau: the mean over t* ∈ [3, 5.5].
    let plateau = window_mean(&signal, 3.0, 5.5).expect("the run covers t* 3-5.5");
    std::fs::remove_dir_all(&dir).ok();
    let scatter = noise.raw_scatter.expect("the run covers t* 3-5.5");
    let negative = noise.negative_share.expect("P1 rises");
    println!(
        "{case_file} at scale {scale}: P1 raw scatter {scatter:.3} ρgH, negative share {negative:.3}, plateau {plateau:.3}"
    );
    (scatter, negative, plateau)
}

#[test]
fn coarse_dam_break_p1_noise_and_level_stay_within_their_bounds() {
    let (scatter, negative, plateau) = p1_noise("dam_break_single.toml", 4.0);
    assert!(
        scatter < P1_RAW_SCATTER_BOUND,
        "P1 raw scatter {scatter:.3} ρgH above its bound {P1_RAW_SCATTER_BOUND}"
    );
    assert!(
        negative < P1_NEGATIVE_SHARE_BOUND,
        "P1 negative share {negative:.3} above its bound {P1_NEGATIVE_SHARE_BOUND}"
    );
    assert!(
        plateau > P1_PLATEAU_LOWER_BOUND,
        "P1 plateau {plateau:.3} ρgH below its bound {P1_PLATEAU_LOWER_BOUND}"
    );
}

/// Raw P1 scatter bound of the three-size dam break at scale 2 [ρgH].
const MULTI_P1_RAW_SCATTER_BOUND: f64 = 0.20;

/// The three-size dam break (`cases/dam_break_multi.toml` at scale 2: sizes
/// 0.04, 0.02 and 0.01 m, the finest at the wall) to 1.45 s: its wall sensor
/// sits among fine particles, and coarser particles whose free-surface flag
/// flipped in the shallow water at the wall made it twice as noisy as the
/// single run's. With the free-surface band (`solver.surface_band` = 0.03) an
/// ensemble of four (docs/VALIDATION.md, 2026-12-18) read 0.179 ± 0.024,
/// without it 0.325 ± 0.013; with the defaults of 2026-12-18 four members
/// read 0.184 ± 0.015 (2026-12-23). With the defaults of 2026-12-23 (the
/// divergence within 2.6 L, dry walls) four members read 0.123 ± 0.024
/// (0.101-0.156), and this run 0.101: the bound lies three standard
/// deviations above their mean. With free slip (the default since
/// 2026-12-23, night) four members read 0.109 ± 0.011 and this run 0.107.
/// About 60 s in release on one thread.
#[test]
fn three_size_dam_break_p1_noise_stays_within_its_bound() {
    let (scatter, _, _) = p1_noise("dam_break_multi.toml", 2.0);
    assert!(
        scatter < MULTI_P1_RAW_SCATTER_BOUND,
        "three-size P1 raw scatter {scatter:.3} ρgH above its bound {MULTI_P1_RAW_SCATTER_BOUND}"
    );
}
