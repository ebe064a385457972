use super::checks::wall_sensor_sees_a_wall;
use super::source::{edit_distance, nearest};
use super::*;
use mrmps::Kind;

const GOOD: &str = r#"name = "t"
[geometry]
tank_width = 1.0
tank_height = 1.2
spacing = 0.1

[[geometry.fluid]]
origin = [0.0, 0.0]
size = [1.0, 0.5]

[time]
end = 0.1
dt_max = 1e-3

[[probes]]
kind = "pressure"
name = "p"
x = 0.5
y = 0.1
radius = 0.2

[[probes]]
kind = "wall_pressure"
name = "w"
x = 1.0
y = 0.2
size = 0.1
"#;

fn parse(text: &str, overrides: &[&str]) -> Result<Loaded, CaseError> {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    parse_str(text, "case.toml", &o, 1.0)
}

fn err(text: &str, overrides: &[&str]) -> String {
    parse(text, overrides)
        .expect_err("must be refused")
        .to_string()
}

/// GOOD with a fine zone over the lower 0.2 m.
fn zoned(zone: &str) -> String {
    GOOD.replace("[time]", &format!("[[geometry.zones]]\n{zone}\n\n[time]"))
}

#[test]
fn zones_make_two_sizes_with_fine_walls_and_deep_enough_dummies() {
    let l = parse(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.2]\nspacing = 0.05"),
        &[],
    )
    .expect("zoned case");
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let c = &l.case;
    assert!(c.is_multi_resolution());
    assert_eq!(c.wall_spacing(), 0.05);
    // Coarse fluid (0.1) beside 0.05 walls sees them out to r_e:
    // ((2.1·0.1 + 2.1·0.05)/2 − 0.05 + 0.025)/0.05 = 2.65 → 3 layers; the fine
    // fluid needs its Laplacian radius, 4, which wins.
    assert_eq!(c.dummy_layers(), 4);
    // Coarser fluid needs more than the walls' own size: at 0.3 (6 L_w),
    // ((2.1·0.3 + 2.1·0.05)/2 − 0.15 + 0.025)/0.05 = 4.85 → 5.
    let coarser = parse(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.2]\nspacing = 0.05")
            .replace("spacing = 0.1", "spacing = 0.3"),
        &[],
    )
    .expect("zoned case");
    assert_eq!(coarser.case.dummy_layers(), 5);
    let p = c.particles();
    let fine = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid && p.spacing[i] == 0.05)
        .count();
    let coarse = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid && p.spacing[i] == 0.1)
        .count();
    assert_eq!((fine, coarse), (20 * 4, 10 * 3));
    assert!((0..p.len()).all(|i| p.kind[i] == Kind::Fluid || p.spacing[i] == 0.05));
    // --spacing-scale scales every size.
    let o: Vec<String> = Vec::new();
    let scaled = parse_str(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.2]\nspacing = 0.05"),
        "case.toml",
        &o,
        0.5,
    )
    .expect("scaled")
    .case;
    assert_eq!(scaled.geometry.zones[0].spacing, 0.025);
    assert_eq!(scaled.wall_spacing(), 0.025);
}

/// GOOD (0.1 m fluid) with 0.05 m walls below y = 0.3 m, 0.1 m above.
fn wall_zoned(spacing: &str) -> String {
    GOOD.replace("spacing = 0.1\n", "spacing = 0.1\nwall_spacing = 0.05\n")
            .replace(
                "[time]",
                &format!(
                    "[[geometry.wall_zones]]\norigin = [-1.0, 0.3]\nsize = [3.0, 2.0]\nspacing = {spacing}\n\n[time]"
                ),
            )
}

#[test]
fn wall_zones_grade_the_walls_and_bad_ones_are_refused() {
    let l = parse(&wall_zoned("0.1"), &[]).expect("graded walls");
    let c = &l.case;
    assert!(c.is_multi_resolution());
    assert_eq!(c.wall_spacings().collect::<Vec<_>>(), vec![0.05, 0.1]);
    // Fine walls beside 0.1 fluid (r_e reach: 3 layers), the walls' own
    // Laplacian radius (4) wins; coarse walls beside their own size: 4.
    assert_eq!(c.dummy_layers_for(0.05), 4);
    assert_eq!(c.dummy_layers_for(0.1), 4);
    let p = c.particles();
    let walls = |l: f64| {
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Wall && p.spacing[i] == l && p.pos[i][0] < 0.0)
            .count()
    };
    // Left wall: 6 fine rows below 0.3 m (and the fine corner), 9 coarse above.
    assert_eq!(walls(0.05), 6 + 1);
    assert_eq!(walls(0.1), 9);
    // The domain reaches past the deepest dummies (5 coarse layers, 0.5 m).
    assert!(c.domain()[0][0] <= -0.5);
    // The wall sensor of GOOD (x = 1, y = 0.2) sees the fine stretch.
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let e = err(&wall_zoned("0"), &[]);
    assert!(
        e.contains("geometry.wall_zones[0].spacing") && e.contains("positive"),
        "{e}"
    );
    // A wall zone that crosses no wall line is warned about.
    let none = parse(&wall_zoned("0.1").replace("[-1.0, 0.3]", "[5.0, 5.0]"), &[]).expect("runs");
    assert!(
        none.warnings
            .iter()
            .any(|w| w.contains("geometry.wall_zones[0]") && w.contains("crosses none")),
        "{:?}",
        none.warnings
    );
    // A wall zone edge off the lattice lines of the walls is warned about.
    let off = parse(
        &wall_zoned("0.1").replace("[-1.0, 0.3]", "[-1.0, 0.33]"),
        &[],
    )
    .expect("runs");
    assert!(
        off.warnings
            .iter()
            .any(|w| w.contains("geometry.wall_zones") && w.contains("Left wall from 0 to 0.33")),
        "{:?}",
        off.warnings
    );
    // --spacing-scale scales the wall zones too.
    let scaled = parse(&wall_zoned("0.1"), &[]).map(|mut l| {
        l.case.scale_spacing(0.5);
        l.case
    });
    assert_eq!(scaled.expect("scaled").geometry.wall_zones[0].spacing, 0.05);
}

#[test]
fn bad_zones_are_refused_or_warned_about() {
    let e = err(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.2]\nspacing = -0.05"),
        &[],
    );
    assert!(
        e.contains("geometry.zones[0].spacing") && e.contains("positive"),
        "{e}"
    );
    let e = err(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.2]\nspacing = 0.001"),
        &[],
    );
    assert!(
        e.contains("geometry.zones[0].spacing") && e.contains("at most 16"),
        "{e}"
    );
    let e = err(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, -0.2]\nspacing = 0.05"),
        &[],
    );
    assert!(e.contains("geometry.zones[0].size"), "{e}");
    let e = err(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.2]\nspacing = 0.05"),
        &["geometry.wall_spacing=0"],
    );
    assert!(e.contains("geometry.wall_spacing"), "{e}");
    // A zone edge half-way through a coarse row (0.25 m): fine and coarse
    // particles overlap there. (An edge at 0.23 m tiles: the fine lattice
    // stops at 0.2 m, where the coarse rows begin.)
    let l = parse(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.25]\nspacing = 0.05"),
        &[],
    )
    .expect("runs");
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("geometry.fluid[0]") && w.contains("do not tile")),
        "{:?}",
        l.warnings
    );
    // Too few dummy layers for the pair radius of coarse fluid and fine walls.
    let e = err(
        &zoned("origin = [0.0, 0.0]\nsize = [1.0, 0.2]\nspacing = 0.05"),
        &["geometry.dummy_layers=2"],
    );
    assert!(e.contains("geometry.dummy_layers"), "{e}");
}

#[test]
fn wall_sensors_find_the_walls_on_the_tank_lines() {
    // Width 10.4 spacings: the right wall still sits at w + L/2.
    let (w, h, l) = (1.04, 0.5, 0.1);
    assert!(wall_sensor_sees_a_wall(w, h, l, w, 0.2, 0.2));
    assert!(wall_sensor_sees_a_wall(w, h, l, 0.0, 0.2, 0.2));
    assert!(wall_sensor_sees_a_wall(w, h, l, 0.5, 0.0, 0.2));
    assert!(!wall_sensor_sees_a_wall(w, h, l, 0.5, 0.2, 0.2));
    assert!(!wall_sensor_sees_a_wall(w, h, l, w - 0.1, 0.2, 0.2));
}

#[test]
fn the_good_case_and_the_shipped_cases_pass() {
    let l = parse(GOOD, &[]).expect("good case");
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    // Every case file shipped in cases/.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases");
    let mut loaded = 0;
    for entry in std::fs::read_dir(&dir).expect("cases/") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            let name = path.display().to_string();
            let l = load_scaled(&path, &[], 1.0).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(l.warnings.is_empty(), "{name}: {:?}", l.warnings);
            loaded += 1;
        }
    }
    assert!(loaded >= 6, "{loaded} cases");
}

#[test]
fn overrides_replace_and_add_keys() {
    let mut t: toml::Table = toml::from_str("[time]\nend = 1.0\n[[b]]\nx = 1\n").unwrap();
    apply_override(&mut t, "time.end=2.5").unwrap();
    apply_override(&mut t, "solver.gradient=conservative").unwrap();
    apply_override(&mut t, "solver.collision.enabled=true").unwrap();
    apply_override(&mut t, "b[0].x=3").unwrap();
    assert_eq!(t["time"]["end"].as_float(), Some(2.5));
    assert_eq!(t["solver"]["gradient"].as_str(), Some("conservative"));
    assert_eq!(t["solver"]["collision"]["enabled"].as_bool(), Some(true));
    assert_eq!(t["b"][0]["x"].as_integer(), Some(3));
    // One past the end appends; further is out of range.
    apply_override(&mut t, "b[1]={x = 4}").unwrap();
    assert_eq!(t["b"][1]["x"].as_integer(), Some(4));
    for bad in [
        "no_equals_sign",
        "=1",
        "time..end=1",
        "time.end.x=1",
        "b[3].x=1",
        "b.x=1",
        "time[0]=1",
        "time.end=[1,",
    ] {
        assert!(apply_override(&mut t, bad).is_err(), "{bad}");
    }
}

#[test]
fn unknown_keys_get_a_suggestion_and_a_line() {
    let text = GOOD.replace("spacing = 0.1", "spacng = 0.1\nspacing = 0.1");
    let e = err(&text, &[]);
    assert!(e.starts_with("case.toml:5: geometry.spacng: unknown key `spacng` in [geometry]; did you mean `spacing`?"), "{e}");
    let e = err(GOOD, &["solver.gamam=0.1"]);
    assert!(
        e.contains("--set solver.gamam=0.1") && e.contains("did you mean `gamma`?"),
        "{e}"
    );
    let e = err(GOOD, &["solvr.gamma=0.1"]);
    assert!(e.contains("did you mean `solver`?"), "{e}");
    let e = err(&GOOD.replace("radius = 0.2", "radus = 0.2"), &[]);
    assert!(
        e.contains("probes[0].radus") && e.contains("`radius`"),
        "{e}"
    );
    let e = err(&GOOD.replace("\"pressure\"", "\"presure\""), &[]);
    assert!(
        e.contains("probes[0].kind") && e.contains("\"pressure\"?"),
        "{e}"
    );
    let e = err(GOOD, &["solver.gradient=conservativ"]);
    assert!(e.contains("did you mean \"conservative\"?"), "{e}");
}

#[test]
fn wrong_types_and_missing_keys_name_the_key() {
    let e = err(&GOOD.replace("end = 0.1", "end = \"soon\""), &[]);
    assert!(
        e.starts_with("case.toml:12: time.end: wrong type: found string \"soon\", expected f64"),
        "{e}"
    );
    let e = err(GOOD, &["time.end=abc"]);
    assert!(
        e.contains("--set time.end=abc") && e.contains("expected f64"),
        "{e}"
    );
    let e = err(&GOOD.replace("spacing = 0.1\n", ""), &[]);
    assert!(
        e.starts_with("case.toml:2: geometry: missing required key `spacing` in [geometry]"),
        "{e}"
    );
    let e = err("name = \"x\"\n", &[]);
    assert!(e.contains("missing the required table [geometry]"), "{e}");
}

#[test]
fn impossible_values_are_all_listed() {
    let text = GOOD
        .replace("spacing = 0.1", "spacing = -0.1")
        .replace("end = 0.1", "end = 0");
    let e = err(&text, &[]);
    assert!(
        e.contains("case.toml:5: geometry.spacing: -0.1: must be a positive number"),
        "{e}"
    );
    assert!(
        e.contains("case.toml:12: time.end: 0: must be a positive number"),
        "{e}"
    );
    let e = err(GOOD, &["physics.density=0"]);
    assert!(
        e.contains("--set physics.density=0: 0: must be a positive"),
        "{e}"
    );
    let e = err(GOOD, &["time.dt_max=-1"]);
    assert!(
        e.contains("--set time.dt_max=-1: -1: must be a positive number of seconds"),
        "{e}"
    );
}

#[test]
fn geometry_and_probe_checks() {
    let e = err(GOOD, &["geometry.fluid[0].size=[1.0, 2.0]"]);
    assert!(
        e.contains("geometry.fluid[0]") && e.contains("outside the tank"),
        "{e}"
    );
    let two = format!("{GOOD}\n[[geometry.fluid]]\norigin = [0.5, 0.4]\nsize = [0.2, 0.2]\n");
    let e = err(&two, &[]);
    assert!(
        e.contains("geometry.fluid[1]: overlaps geometry.fluid[0]"),
        "{e}"
    );
    let e = err(GOOD, &["probes[0].y=5"]);
    assert!(
        e.contains("--set probes[0].y=5: 5: outside the tank"),
        "{e}"
    );
    let e = err(GOOD, &["probes[1].x=0.5", "probes[1].y=0.6"]);
    assert!(e.contains("covers no wall particle"), "{e}");
    assert!(parse(GOOD, &["probes[1].x=0.5", "probes[1].y=0.0"]).is_ok());
    let e = err(GOOD, &["geometry.dummy_layers=1"]);
    assert!(e.contains("at least 3 dummy layers"), "{e}");
    let e = err(GOOD, &["probes[1].name=p"]);
    assert!(e.contains("used by two probes"), "{e}");
    let e = err(GOOD, &["probes[1].name=kinetic_energy_L0.01"]);
    assert!(e.contains("is reserved (a timeseries.csv column)"), "{e}");
    let e = err(GOOD, &["geometry.spacing=1e-6"]);
    assert!(e.contains("particles, more than"), "{e}");
    let l = parse(GOOD, &["geometry.spacing=0.15"]).expect("runs");
    assert_eq!(l.warnings.len(), 2, "{:?}", l.warnings);
    assert!(
        l.warnings[0].contains("geometry.tank_width"),
        "{:?}",
        l.warnings
    );
}

#[test]
fn syntax_errors_and_bad_bytes_give_a_line() {
    let e = err("name = \"x\n[geometry]\n", &[]);
    assert!(
        e.starts_with("case.toml:1:") && e.contains("not valid TOML"),
        "{e}"
    );
    let e = parse_bytes(b"name = \"x\"\n\xff\xfe", "c.toml", &[], 1.0)
        .expect_err("bytes")
        .to_string();
    assert!(e.starts_with("c.toml:2: not UTF-8"), "{e}");
}

#[test]
fn suggestions() {
    let known: Vec<String> = ["gamma", "gradient", "kernel"].map(String::from).to_vec();
    assert_eq!(nearest("gamam", &known), Some("gamma"));
    assert_eq!(nearest("GRADIENT", &known), Some("gradient"));
    assert_eq!(nearest("zzzzzzzz", &known), None);
    assert_eq!(edit_distance("kitten", "sitting"), 3);
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    /// Lines of a valid case and fragments that break it in many ways.
    const FRAGMENTS: &[&str] = &[
        "[geometry]",
        "[[geometry.fluid]]",
        "[[probes]]",
        "[time]",
        "[solver]",
        "[solver.collision]",
        "[physics]",
        "[output]",
        "name = \"x\"",
        "spacing = 0.1",
        "spacing = -1",
        "spacing = 0",
        "spacing = nan",
        "spacing = inf",
        "spacing = 1e-300",
        "tank_width = 1e300",
        "tank_height = -0.0",
        "dummy_layers = 18446744073709551615",
        "dummy_layers = -1",
        "origin = [0.0, 0.0]",
        "size = [1e308, 1e308]",
        "size = []",
        "size = [1, 2, 3]",
        "kind = \"height\"",
        "kind = \"front\"",
        "kind = \"wall_pressure\"",
        "x = 1",
        "y = \"a\"",
        "radius = 0.0",
        "band = -1",
        "end = 1e-320",
        "dt_max = 0",
        "re_lap_factor = 1e308",
        "re_factor = nan",
        "gamma = 2",
        "cutoff = 1.0",
        "ppe_max_iterations = 0",
        "gravity = [0, -9.81]",
        "gravity = [nan, 1]",
        "hydrostatic_report = \"yes\"",
        "= 1",
        "[",
        "]]",
        "\"",
        "'''",
        "a.b.c = 1",
        "x = { y = 1 }",
        "probes = 3",
        "geometry = []",
        "fluid = [{origin=[0,0], size=[1,1]}]",
        "\u{0}",
        "é = 1",
        "1979-05-27T07:32:00Z",
    ];

    fn case_text() -> impl Strategy<Value = String> {
        let good: Vec<String> = GOOD.lines().map(String::from).collect();
        let frag = prop::sample::select(FRAGMENTS);
        (
            Just(good),
            prop::collection::vec((0usize..40, frag, 0u8..4), 0..8),
        )
            .prop_map(|(mut lines, edits)| {
                for (at, f, op) in edits {
                    let at = at % (lines.len() + 1);
                    match op {
                        0 => lines.insert(at, f.to_string()),
                        1 if at < lines.len() => lines[at] = f.to_string(),
                        2 if at < lines.len() => {
                            lines.remove(at);
                        }
                        _ => {
                            if let Some(line) = lines.get_mut(at) {
                                let cut = line.len() / 2;
                                if line.is_char_boundary(cut) {
                                    line.truncate(cut);
                                }
                            }
                        }
                    }
                }
                lines.join("\n")
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn mutated_cases_never_panic(text in case_text(), scale in prop::sample::select(vec![1.0, 8.0, 0.5, 1e-9, f64::NAN])) {
            let _ = parse_str(&text, "f.toml", &[], scale);
        }

        #[test]
        fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
            let _ = parse_str(&text, "f.toml", &[], 1.0);
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
            let _ = parse_bytes(&bytes, "f.toml", &[], 1.0);
        }

        #[test]
        fn arbitrary_overrides_never_panic(o in "[a-z_.\\[\\]0-9]{0,30}=[ -~]{0,20}") {
            let _ = parse_str(GOOD, "f.toml", &[o], 1.0);
        }
    }
}

#[test]
fn a_surface_band_outside_its_range_is_refused() {
    for bad in [
        "solver.surface_band=-0.01",
        "solver.surface_band=0.6",
        "solver.surface_band=nan",
    ] {
        let e = err(GOOD, &[bad]);
        assert!(e.contains("solver.surface_band"), "{bad}: {e}");
    }
    assert!(parse(GOOD, &["solver.surface_band=0.05"]).is_ok());
    // The default band must not make other legal thresholds fail: it narrows.
    assert!(parse(GOOD, &["solver.surface_beta_low=0.95"]).is_ok());
}

#[test]
fn a_divergence_radius_past_the_laplacians_or_with_another_divergence_is_refused() {
    for (bad, says) in [
        (vec!["solver.re_divergence_factor=4.5"], "must not exceed"),
        (vec!["solver.re_divergence_factor=0"], "positive"),
        (
            vec![
                "solver.re_divergence_factor=3.1",
                "solver.source_divergence=\"corrected\"",
            ],
            "\"eq7\" only",
        ),
    ] {
        let e = err(GOOD, &bad);
        assert!(
            e.contains("solver.re_divergence_factor") && e.contains(says),
            "{bad:?}: {e}"
        );
    }
    assert!(parse(GOOD, &["solver.re_divergence_factor=3.1"]).is_ok());
}
