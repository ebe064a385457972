//! Coarse A1 (H/d = 25) through the command line, to 5 s: the checks of the
//! hydrostatic case at looser, stated tolerances (docs/VALIDATION.md).

use std::path::PathBuf;
use std::process::Command;

fn case_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(name)
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrmps-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn coarse_still_tank_stays_still_and_hydrostatic() {
    let out = out_dir("a1-coarse");
    let status = Command::new(env!("CARGO_BIN_EXE_mrmps"))
        .args(["run", case_path("hydrostatic_a1.toml").to_str().unwrap()])
        .args([
            "--spacing-scale",
            "4",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .expect("run mrmps");
    assert!(status.success(), "mrmps run failed: {status:?}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    assert!((summary["simulated_time"].as_f64().unwrap() - 5.0).abs() < 0.01);
    assert_eq!(summary["particles"]["fluid"], 625);
    let h = &summary["hydrostatic"];
    let slope = h["slope_ratio"].as_f64().unwrap();
    let binned = h["binned_error"].as_f64().unwrap();
    let rms = h["rms_velocity"].as_f64().unwrap();
    // Stated tolerances at H/d = 25 (measured: slope 0.36 %, binned 0.55 %,
    // RMS 3.0e-4 m/s, kinetic energy −28 % over the last second): slope and binned pressure within 1 % of ρg and ρgh,
    // RMS velocity under 0.002 m/s (the fine-case gate is 0.005 m/s), no
    // interior particle flagged as surface.
    assert!((slope - 1.0).abs() < 0.01, "slope ratio {slope}");
    assert!(binned < 0.01, "binned error {binned}");
    assert!(rms < 0.002, "rms velocity {rms} m/s");
    assert_eq!(h["deep_surface_particles"], 0);

    // Kinetic energy does not grow over the last second: the mean over
    // [4.5, 5] is not above the mean over [3.5, 4] by more than 20 %.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..3], &["t", "dt", "kinetic_energy"]);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let mean_ke = |a: f64, b: f64| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r[0] >= a && r[0] < b)
            .map(|r| r[2])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (early, late) = (mean_ke(3.5, 4.0), mean_ke(4.5, 5.01));
    assert!(
        late <= 1.2 * early,
        "kinetic energy grew: {early} -> {late}"
    );
    // The probe at y = 0.1 m reads ρ g (h − y) within 3 %.
    let col = header.iter().position(|c| *c == "p_y0.1").unwrap();
    let p = rows.last().unwrap()[col];
    let expected = 1000.0 * 9.81 * (h["surface_height"].as_f64().unwrap() - 0.1);
    assert!(
        (p - expected).abs() < 0.03 * expected,
        "probe {p} vs {expected}"
    );
    // Frames and their series exist.
    assert!(out.join("frames.pvd").exists());
    assert!(out.join("frames/frame_00000.vtu").exists());
    let _ = std::fs::remove_dir_all(&out);
}

/// Runs A1 with one `--set` override that must be refused; returns (exit code, stderr).
fn run_with_bad_override(tag: &str, assignment: &str) -> (Option<i32>, String) {
    let out = out_dir(tag);
    let o = Command::new(env!("CARGO_BIN_EXE_mrmps"))
        .args(["run", case_path("hydrostatic_a1.toml").to_str().unwrap()])
        .args([
            "--set",
            assignment,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("run mrmps");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn unknown_key_is_a_clear_error_with_exit_code_2() {
    let (code, err) = run_with_bad_override("bad-key", "solver.gamam=0.1");
    assert_eq!(code, Some(2));
    assert!(
        err.contains("hydrostatic_a1.toml") && err.contains("gamam"),
        "{err}"
    );
}

#[test]
fn non_positive_spacing_is_rejected() {
    let (code, err) = run_with_bad_override("bad-spacing", "geometry.spacing=-0.01");
    assert_eq!(code, Some(2));
    assert!(err.contains("geometry.spacing"), "{err}");
}

/// Coarse A2 (H/d = 40 below y = 0.4 m, 20 above), to 3 s: no particle at the
/// interface is taken for free surface, and the pressure is continuous across it.
#[test]
fn coarse_two_size_tank_is_hydrostatic_across_the_interface() {
    let out = out_dir("a2-coarse");
    let status = Command::new(env!("CARGO_BIN_EXE_mrmps"))
        .args(["run", case_path("hydrostatic_a2.toml").to_str().unwrap()])
        .args([
            "--spacing-scale",
            "2.5",
            "--end-time",
            "3",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .expect("run mrmps");
    assert!(status.success(), "mrmps run failed: {status:?}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    // 16 × 40 fine and 12 × 20 coarse fluid particles.
    assert_eq!(summary["fluid_by_spacing"]["0.025"], 640);
    assert_eq!(summary["fluid_by_spacing"]["0.05"], 240);
    let h = &summary["hydrostatic"];
    let slope = h["slope_ratio"].as_f64().unwrap();
    let binned = h["binned_error"].as_f64().unwrap();
    let rms = h["rms_velocity"].as_f64().unwrap();
    assert_eq!(h["deep_surface_particles"], 0);
    // Stated tolerances (measured at this resolution with the graded walls of
    // the case: slope 0.48 %, binned 0.89 %, RMS 5.1e-4 m/s; fine walls
    // throughout: 0.56 %, 0.84 %, 5.9e-4 m/s; docs/VALIDATION.md): slope and
    // binned error within 1.5 %, RMS velocity under 0.002 m/s.
    assert!((slope - 1.0).abs() < 0.015, "slope ratio {slope}");
    assert!(binned < 0.015, "binned error {binned}");
    assert!(rms < 0.002, "rms velocity {rms} m/s");

    // The time series splits the kinetic energy by particle size, and the parts
    // add up to the total on every row.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..5],
        &[
            "t",
            "dt",
            "kinetic_energy",
            "kinetic_energy_L0.025",
            "kinetic_energy_L0.05"
        ]
    );
    let mut rows = 0;
    for line in lines {
        let r: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert!(
            (r[3] + r[4] - r[2]).abs() <= 1e-9 * r[2],
            "row {line}: the sizes' kinetic energies do not add up"
        );
        rows += 1;
    }
    assert!(rows > 100);

    // The last frame: particles within 0.15 m of the interface (y = 0.4 m).
    let pvd = mrmps::io::PvdSeries::from_existing(&out.join("frames.pvd")).expect("frames.pvd");
    let (_, last) = pvd.frames().last().cloned().expect("a frame");
    let frame = mrmps::io::read_vtu(&out.join(last)).expect("read frame");
    let array = |name: &str| frame.array(name).and_then(|a| a.to_scalars()).unwrap();
    let (kind, surface, pressure, spacing) = (
        array("kind"),
        array("free_surface"),
        array("pressure"),
        array("spacing"),
    );
    let surface_height = h["surface_height"].as_f64().unwrap();
    let rho_g = 1000.0 * 9.81;
    let (mut below, mut above) = (Vec::new(), Vec::new());
    for (i, q) in frame.positions.iter().enumerate() {
        if kind[i] != 0.0 || (q[1] - 0.4).abs() > 0.15 {
            continue;
        }
        assert_eq!(
            surface[i], 0.0,
            "interface particle at {q:?} flagged as free surface"
        );
        // Pressure against ρg(h − y), away from the side walls.
        if q[0] > 0.15 && q[0] < 0.85 {
            let rel = pressure[i] / (rho_g * (surface_height - q[1])) - 1.0;
            if spacing[i] < 0.03 {
                below.push(rel);
            } else {
                above.push(rel);
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mb, ma) = (mean(&below), mean(&above));
    // Continuity: the mean relative error of each side within 2 %, and the two
    // sides within 2 % of each other.
    assert!(below.len() > 50 && above.len() > 10);
    assert!(
        mb.abs() < 0.02 && ma.abs() < 0.02 && (mb - ma).abs() < 0.02,
        "below {mb}, above {ma}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
