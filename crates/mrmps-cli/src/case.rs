//! Case files: TOML under `cases/`, every key documented in docs/CASES.md.
//! Reading, command-line overrides (`--set`), validation and the particle set-up.
//!
//! Every mistake is caught before a particle is made and reported as a
//! [`CaseError`] naming the file, the TOML line (where the key is in the file) or
//! the `--set` that brought it, the dotted key, the bad value and what is allowed.
//! Unknown keys and enum values come with the nearest valid name. The known keys
//! are those of the serde types (`deny_unknown_fields`), so this list never goes
//! out of date when a parameter is added.

use mrmps::geometry::{
    add_graded_tank_walls, add_tank_walls, fill_block_zoned, wall_stretches, FluidBlock, Tank,
    WallLine, Zone,
};
use mrmps::params::{Physics, SolverParams, TimeParams};
use mrmps::probes::Probe;
use mrmps::Particles;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::Path;

/// A user mistake in a case: one or more lines, each naming the file and the key.
#[derive(Debug)]
pub struct CaseError(pub String);

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// `[geometry]`: an open-top tank and blocks of fluid.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Inner tank width [m].
    pub tank_width: f64,
    /// Inner tank (side wall) height [m].
    pub tank_height: f64,
    /// Particle spacing L [m] of the fluid outside every zone.
    pub spacing: f64,
    /// Spacing of the wall and dummy particles [m]; default: the finest fluid spacing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_spacing: Option<f64>,
    /// Dummy layers behind the wall layer; default: enough for the Laplacian radius
    /// of every pair of sizes.
    pub dummy_layers: Option<usize>,
    /// Rectangles of fluid.
    pub fluid: Vec<Block>,
    /// Resolution zones (multi-resolution): the fluid inside each has its spacing;
    /// where zones overlap the later one wins.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<ZoneSpec>,
    /// Wall zones (multi-resolution walls): the stretch of tank wall line (the
    /// floor y = 0, the side walls x = 0 and x = tank_width) inside each gets its
    /// spacing; elsewhere the walls have `wall_spacing`. The later zone wins.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wall_zones: Vec<ZoneSpec>,
}

/// One `[[geometry.zones]]` rectangle.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZoneSpec {
    /// Lower-left corner [m].
    pub origin: [f64; 2],
    /// Width and height [m].
    pub size: [f64; 2],
    /// Particle spacing inside [m].
    pub spacing: f64,
}

/// One `[[geometry.fluid]]` rectangle.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Lower-left corner [m].
    pub origin: [f64; 2],
    /// Width and height [m].
    pub size: [f64; 2],
}

/// `[output]`.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Output {
    /// Add the hydrostatic figures (slope, binned error, …) to summary.json.
    pub hydrostatic_report: bool,
}

/// A whole case file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Case name (default output directory `runs/<name>`).
    pub name: String,
    /// Free text: what the case reproduces.
    #[serde(default)]
    pub description: String,
    /// Tank and fluid.
    pub geometry: Geometry,
    /// Fluid constants.
    #[serde(default)]
    pub physics: Physics,
    /// Numerical options.
    #[serde(default)]
    pub solver: SolverParams,
    /// Time stepping.
    #[serde(default)]
    pub time: TimeParams,
    /// Probes written to timeseries.csv.
    #[serde(default)]
    pub probes: Vec<Probe>,
    /// Output options.
    #[serde(default)]
    pub output: Output,
}

/// A case that passed validation, with the warnings it raised (things that run
/// but may not be what was meant, e.g. a tank that is not a whole number of
/// spacings).
#[derive(Debug)]
pub struct Loaded {
    /// The case with overrides and the spacing scale applied.
    pub case: Case,
    /// One line each, naming the file and key like the errors.
    pub warnings: Vec<String>,
}

/// The most particles a case may make (a typo such as `spacing = 1e-6` would
/// otherwise exhaust the memory before anything is reported).
pub const MAX_PARTICLES: f64 = 5.0e7;

/// Reads a case, applies `--set KEY=VALUE` overrides, then validates (warnings
/// are dropped; `mrmps run` uses [`load_scaled`]).
#[allow(dead_code)] // the entry point for front ends without --spacing-scale
pub fn load(path: &Path, overrides: &[String]) -> Result<Case, CaseError> {
    load_scaled(path, overrides, 1.0).map(|l| l.case)
}

/// Reads a case, applies the overrides and the spacing scale (`--spacing-scale`),
/// then validates the case as it will run.
pub fn load_scaled(
    path: &Path,
    overrides: &[String],
    spacing_scale: f64,
) -> Result<Loaded, CaseError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| CaseError(format!("{file}: cannot read: {e}")))?;
    parse_bytes(&bytes, &file, overrides, spacing_scale)
}

/// [`parse_str`] for raw bytes: text that is not UTF-8 is an error, not a panic.
pub fn parse_bytes(
    bytes: &[u8],
    file: &str,
    overrides: &[String],
    spacing_scale: f64,
) -> Result<Loaded, CaseError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        CaseError(format!(
            "{file}:{line}: not UTF-8 text (invalid byte at offset {at})"
        ))
    })?;
    parse_str(text, file, overrides, spacing_scale)
}

/// Parses and validates a case from its TOML text; `file` names it in messages.
pub fn parse_str(
    text: &str,
    file: &str,
    overrides: &[String],
    spacing_scale: f64,
) -> Result<Loaded, CaseError> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| {
        let (at, quote) = match e.span() {
            Some(s) => {
                let (l, c) = line_col(text, s.start);
                let src = text.lines().nth(l - 1).unwrap_or("").trim_end();
                (format!(":{l}:{c}"), format!("\n  {l} | {src}"))
            }
            None => (String::new(), String::new()),
        };
        CaseError(format!(
            "{file}{at}: not valid TOML: {}{quote}",
            e.message().trim_end()
        ))
    })?;
    let mut src = Source {
        file,
        text,
        doc: toml_edit::ImDocument::parse(text).ok(),
        overrides: Vec::new(),
    };
    for o in overrides {
        let path = apply_override(&mut table, o)
            .map_err(|e| CaseError(format!("{file}: --set {o}: {e}")))?;
        src.overrides.push((path, o.clone()));
    }
    let mut case: Case =
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let path = convert_path(e.path());
            let (path, msg) = explain_serde_error(path, e.inner().message());
            CaseError(src.locate(&path, &msg))
        })?;
    if !(spacing_scale > 0.0 && spacing_scale.is_finite()) {
        return Err(CaseError(format!(
            "--spacing-scale {spacing_scale}: must be a positive number"
        )));
    }
    case.scale_spacing(spacing_scale);
    let scaled = if spacing_scale == 1.0 {
        String::new()
    } else {
        format!(" (after --spacing-scale {spacing_scale})")
    };
    let issues = validate_issues(&case);
    if !issues.is_empty() {
        let lines: Vec<String> = issues
            .iter()
            .map(|(p, m)| {
                let m = if p.first() == Some(&Seg::Key("geometry".into())) {
                    format!("{m}{scaled}")
                } else {
                    m.clone()
                };
                src.locate(p, &m)
            })
            .collect();
        return Err(CaseError(lines.join("\nerror: ")));
    }
    let warnings = warnings(&case)
        .iter()
        .map(|(p, m)| src.locate(p, &format!("{m}{scaled}")))
        .collect();
    Ok(Loaded { case, warnings })
}

/// One step of a dotted key path.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

fn key(parts: &[&str]) -> Vec<Seg> {
    parts.iter().map(|p| Seg::Key(p.to_string())).collect()
}

fn path_string(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.as_bytes()[..offset].iter();
    let line = before.filter(|&&b| b == b'\n').count() + 1;
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    (line, text[start..offset].chars().count() + 1)
}

/// Where a case came from: the file text (for line numbers) and the overrides.
struct Source<'a> {
    file: &'a str,
    text: &'a str,
    doc: Option<toml_edit::ImDocument<&'a str>>,
    overrides: Vec<(Vec<Seg>, String)>,
}

impl Source<'_> {
    /// `file:line: key: message`, or `file: --set K=V: message` when the key came
    /// from an override.
    fn locate(&self, path: &[Seg], msg: &str) -> String {
        let shown = path_string(path);
        let body = if shown.is_empty() {
            msg.to_string()
        } else {
            format!("{shown}: {msg}")
        };
        if let Some((p, o)) = self
            .overrides
            .iter()
            .rev()
            .find(|(p, _)| path.starts_with(p))
        {
            let body = if p.as_slice() == path { msg } else { &body };
            return format!("{}: --set {o}: {body}", self.file);
        }
        let after = self
            .overrides
            .iter()
            .filter(|(p, _)| p.starts_with(path))
            .map(|(_, o)| format!("--set {o}"))
            .collect::<Vec<_>>();
        let after = if after.is_empty() {
            String::new()
        } else {
            format!(" (after {})", after.join(", "))
        };
        match self.line_of(path) {
            Some(line) => format!("{}:{line}: {body}{after}", self.file),
            None => format!("{}: {body}{after}", self.file),
        }
    }

    /// The line of the deepest part of `path` found in the file.
    fn line_of(&self, path: &[Seg]) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        span_of(doc.as_item(), path).map(|s| line_col(self.text, s.start).0)
    }
}

/// The span of the deepest element of `path` present in the document (the key
/// where there is one, else the table header or the value).
fn span_of(root: &toml_edit::Item, path: &[Seg]) -> Option<Range<usize>> {
    use toml_edit::{Item, Value};
    #[derive(Clone, Copy)]
    enum Node<'a> {
        Item(&'a Item),
        Value(&'a Value),
        Table(&'a toml_edit::Table),
    }
    let mut node = Node::Item(root);
    let mut best = None;
    for seg in path {
        let next = match (seg, node) {
            (Seg::Key(k), Node::Item(Item::Table(t)) | Node::Table(t)) => t
                .get_key_value(k)
                .map(|(key, item)| (key.span().or(item.span()), Node::Item(item))),
            (
                Seg::Key(k),
                Node::Item(Item::Value(Value::InlineTable(t))) | Node::Value(Value::InlineTable(t)),
            ) => t
                .get_key_value(k)
                .map(|(key, item)| (key.span().or(item.span()), Node::Item(item))),
            (Seg::Index(i), Node::Item(Item::ArrayOfTables(a))) => {
                a.get(*i).map(|t| (t.span(), Node::Table(t)))
            }
            (
                Seg::Index(i),
                Node::Item(Item::Value(Value::Array(a))) | Node::Value(Value::Array(a)),
            ) => a.get(*i).map(|v| (v.span(), Node::Value(v))),
            _ => None,
        };
        match next {
            Some((span, n)) => {
                if span.is_some() {
                    best = span;
                }
                node = n;
            }
            None => break,
        }
    }
    best
}

fn convert_path(path: &serde_path_to_error::Path) -> Vec<Seg> {
    use serde_path_to_error::Segment;
    path.iter()
        .filter_map(|s| match s {
            Segment::Map { key } => Some(Seg::Key(key.clone())),
            Segment::Seq { index } => Some(Seg::Index(*index)),
            Segment::Enum { .. } | Segment::Unknown => None,
        })
        .collect()
}

/// The names quoted in backticks in a serde message, in order.
fn backticked(msg: &str) -> Vec<String> {
    msg.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// Levenshtein distance (on chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The known name nearest to `word`, if it is near enough to be a typo.
fn nearest<'a>(word: &str, known: &'a [String]) -> Option<&'a str> {
    let lower = word.to_lowercase();
    known
        .iter()
        .map(|k| (edit_distance(&lower, &k.to_lowercase()), k))
        .filter(|(d, k)| *d <= (k.chars().count() / 3).max(2))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k.as_str())
}

/// Rewrites serde's message for a person: the key, the bad value and what is allowed.
fn explain_serde_error(mut path: Vec<Seg>, msg: &str) -> (Vec<Seg>, String) {
    let names = backticked(msg);
    let table = |path: &[Seg]| {
        let t = path_string(path);
        if t.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in [{t}]")
        }
    };
    let allowed = |known: &[String]| {
        known
            .iter()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if msg.starts_with("unknown field") {
        if let Some((bad, known)) = names.split_first() {
            if path.last() == Some(&Seg::Key(bad.clone())) {
                path.pop();
            }
            let hint = nearest(bad, known)
                .map(|k| format!("; did you mean `{k}`?"))
                .unwrap_or_default();
            let known_list = if known.is_empty() {
                "none".to_string()
            } else {
                allowed(known)
            };
            let m = format!(
                "unknown key `{bad}` {}{hint} (allowed: {known_list})",
                table(&path)
            );
            path.push(Seg::Key(bad.clone()));
            return (path, m);
        }
    }
    if msg.starts_with("unknown variant") {
        if let Some((bad, known)) = names.split_first() {
            // Probes are tagged by `kind`; serde reports the element, not the key.
            if matches!(path.last(), Some(Seg::Index(_))) {
                path.push(Seg::Key("kind".into()));
            }
            let hint = nearest(bad, known)
                .map(|k| format!("; did you mean \"{k}\"?"))
                .unwrap_or_default();
            return (
                path,
                format!(
                    "\"{bad}\" is not a valid value{hint} (allowed: {})",
                    known
                        .iter()
                        .map(|k| format!("\"{k}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
    }
    if msg.starts_with("missing field") {
        if let Some(missing) = names.first() {
            let m = match path_string(&path).as_str() {
                "" if missing == "geometry" => "missing the required table [geometry]".to_string(),
                "geometry" if missing == "fluid" => {
                    "missing [[geometry.fluid]]: at least one block of fluid is required"
                        .to_string()
                }
                _ => format!("missing required key `{missing}` {}", table(&path)),
            };
            return (path, m);
        }
    }
    if let Some(rest) = msg.strip_prefix("invalid type: ") {
        return (path, format!("wrong type: found {rest}"));
    }
    (path, msg.to_string())
}

/// Parses `a.b[2].c` into segments.
fn parse_key_path(key: &str) -> Result<Vec<Seg>, String> {
    let mut path = Vec::new();
    if key.trim().is_empty() {
        return Err("empty key".into());
    }
    for part in key.trim().split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        let valid = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if name.is_empty() || !name.chars().all(valid) {
            return Err(format!(
                "invalid key `{key}`: use dotted names, e.g. time.end or geometry.fluid[0].size"
            ));
        }
        path.push(Seg::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| format!("invalid index in `{key}`"))?;
            let index: usize = rest[1..close]
                .trim()
                .parse()
                .map_err(|_| format!("invalid index in `{key}`"))?;
            path.push(Seg::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Ok(path)
}

/// Sets a dotted key (`time.end`, `solver.collision.enabled`,
/// `geometry.fluid[0].size`) to a TOML value (a bare word that is not valid TOML
/// is taken as a string). Returns the key's path.
fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<Vec<Seg>, String> {
    let (key, raw) = assignment
        .split_once('=')
        .ok_or_else(|| "expected KEY=VALUE, e.g. --set time.end=2.0".to_string())?;
    let path = parse_key_path(key)?;
    let raw = raw.trim();
    let parsed = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"));
    let value = match parsed {
        Some(v) => v,
        None if raw.starts_with(['[', '{', '"', '\'']) => {
            return Err(format!("`{raw}` is not a valid TOML value"))
        }
        None => toml::Value::String(raw.to_string()),
    };
    let mut slot = SlotMut::Table(table);
    let (last, parents) = path.split_last().ok_or("empty key")?;
    for (depth, seg) in parents.iter().enumerate() {
        let here = path_string(&path[..=depth]);
        let next: &mut toml::Value = match (seg, slot) {
            (Seg::Key(k), SlotMut::Table(t)) => t
                .entry(k.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            (Seg::Index(i), SlotMut::Array(a)) => {
                let n = a.len();
                a.get_mut(*i)
                    .ok_or_else(|| format!("{here}: index out of range ({n} element(s))"))?
            }
            (Seg::Key(_), SlotMut::Array(_)) => {
                return Err(format!(
                    "`{}` is an array: give an index, e.g. {}[0]",
                    path_string(&path[..depth]),
                    path_string(&path[..depth])
                ))
            }
            (Seg::Index(_), SlotMut::Table(_)) => {
                return Err(format!("`{}` is not an array", path_string(&path[..depth])))
            }
        };
        slot = match next {
            toml::Value::Table(t) => SlotMut::Table(t),
            toml::Value::Array(a) => SlotMut::Array(a),
            other => return Err(format!("`{here}` is a {}, not a table", other.type_str())),
        };
    }
    let prefix = path_string(&path[..path.len() - 1]);
    match (last, slot) {
        (Seg::Key(k), SlotMut::Table(t)) => {
            t.insert(k.clone(), value);
        }
        (Seg::Index(i), SlotMut::Array(a)) => {
            let n = a.len();
            *a.get_mut(*i).ok_or_else(|| {
                format!(
                    "{}: index out of range ({n} element(s))",
                    path_string(&path)
                )
            })? = value;
        }
        (Seg::Key(_), SlotMut::Array(_)) => {
            return Err(format!(
                "`{prefix}` is an array: give an index, e.g. {prefix}[0]"
            ))
        }
        (Seg::Index(_), SlotMut::Table(_)) => return Err(format!("`{prefix}` is not an array")),
    }
    Ok(path)
}

enum SlotMut<'a> {
    Table(&'a mut toml::Table),
    Array(&'a mut Vec<toml::Value>),
}

type Issues = Vec<(Vec<Seg>, String)>;

fn finite_positive(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// Appends an issue unless `v` is a positive finite number.
fn positive(issues: &mut Issues, path: &[&str], v: f64, unit: &str) {
    if !finite_positive(v) {
        issues.push((key(path), format!("{v}: must be a positive number{unit}")));
    }
}

fn in_range(issues: &mut Issues, path: &[&str], v: f64, lo: f64, hi: f64) {
    if !(lo..=hi).contains(&v) {
        issues.push((key(path), format!("{v}: must lie in [{lo}, {hi}]")));
    }
}

fn non_negative(issues: &mut Issues, path: &[&str], v: f64) {
    if !(v >= 0.0 && v.is_finite()) {
        issues.push((key(path), format!("{v}: must be a number >= 0")));
    }
}

/// Dummy layers the kernel radii need behind the wall layer: a fluid particle
/// next to the wall (half a spacing from its line) must see full layers out to
/// max(r_e, r_e,lap): the wall layer plus this many dummy layers.
pub fn dummy_layers_needed(s: &SolverParams) -> usize {
    let r = s.re_factor.max(s.re_lap_factor);
    if r.is_finite() && r > 0.0 {
        (r.ceil() as usize).saturating_sub(1)
    } else {
        0
    }
}

/// Checks values that deserialize but cannot be simulated: one (key, message)
/// per problem.
fn validate_issues(c: &Case) -> Issues {
    let mut is = Issues::new();
    let bad_name = c.name.trim().is_empty()
        || c.name == "."
        || c.name == ".."
        || c.name
            .chars()
            .any(|ch| ch == '/' || ch == '\\' || ch.is_control());
    if bad_name {
        is.push((
            key(&["name"]),
            format!(
                "{:?}: must be a non-empty name without '/', '\\' or control characters (it names the output directory runs/<name>)",
                c.name
            ),
        ));
    }
    geometry_issues(c, &mut is);
    let p = &c.physics;
    positive(&mut is, &["physics", "density"], p.density, " (kg/m³)");
    non_negative(&mut is, &["physics", "viscosity"], p.viscosity);
    if !(p.gravity[0].is_finite() && p.gravity[1].is_finite()) {
        is.push((
            key(&["physics", "gravity"]),
            format!("{:?}: must be two finite numbers (m/s²)", p.gravity),
        ));
    }
    solver_issues(&c.solver, &mut is);
    let t = &c.time;
    positive(&mut is, &["time", "end"], t.end, " of seconds");
    positive(&mut is, &["time", "courant"], t.courant, "");
    if !(t.courant_isolated > 0.0 && t.courant_isolated <= 0.5) {
        is.push((
            key(&["time", "courant_isolated"]),
            format!(
                "{}: must be in (0, 0.5]: an isolated particle may not move more than the neighbour list's skin (L/2) in one step",
                t.courant_isolated
            ),
        ));
    }
    if let Some(dt) = t.dt_max {
        positive(&mut is, &["time", "dt_max"], dt, " of seconds");
        if finite_positive(dt) && t.dt_min >= dt {
            is.push((
                key(&["time", "dt_min"]),
                format!(
                    "{}: must be below time.dt_max = {dt} (a step below dt_min stops the run)",
                    t.dt_min
                ),
            ));
        }
    }
    non_negative(&mut is, &["time", "dt_min"], t.dt_min);
    positive(
        &mut is,
        &["time", "output_interval"],
        t.output_interval,
        " of seconds",
    );
    positive(
        &mut is,
        &["time", "frame_interval"],
        t.frame_interval,
        " of seconds",
    );
    probe_issues(c, &mut is);
    is
}

fn geometry_issues(c: &Case, is: &mut Issues) {
    let g = &c.geometry;
    let before = is.len();
    positive(is, &["geometry", "spacing"], g.spacing, " (m)");
    positive(is, &["geometry", "tank_width"], g.tank_width, " (m)");
    positive(is, &["geometry", "tank_height"], g.tank_height, " (m)");
    if let Some(w) = g.wall_spacing {
        positive(is, &["geometry", "wall_spacing"], w, " (m)");
    }
    let all_zones = g
        .zones
        .iter()
        .enumerate()
        .map(|(k, z)| ("zones", k, z))
        .chain(
            g.wall_zones
                .iter()
                .enumerate()
                .map(|(k, z)| ("wall_zones", k, z)),
        );
    for (list, k, z) in all_zones {
        let path = |field: &str| {
            vec![
                Seg::Key("geometry".into()),
                Seg::Key(list.into()),
                Seg::Index(k),
                Seg::Key(field.into()),
            ]
        };
        if !finite_positive(z.spacing) {
            is.push((
                path("spacing"),
                format!("{}: must be a positive number (m)", z.spacing),
            ));
        } else if finite_positive(g.spacing) {
            let ratio = (z.spacing / g.spacing).max(g.spacing / z.spacing);
            if ratio > 16.0 {
                is.push((
                    path("spacing"),
                    format!(
                        "{}: {ratio:.0} times the base spacing {}: at most 16 (a 2:1 ratio between neighbouring zones is what the method is tested with)",
                        z.spacing, g.spacing
                    ),
                ));
            }
        }
        if !(z.origin.iter().all(|v| v.is_finite()) && z.size.iter().all(|v| finite_positive(*v))) {
            is.push((
                path("size"),
                format!(
                    "origin {:?}, size {:?}: the size must be two positive numbers and the origin finite (m)",
                    z.origin, z.size
                ),
            ));
        }
    }
    if is.len() > before {
        return; // the checks below need a spacing and a tank
    }
    let sizes = mrmps::resolution::distinct_spacings(
        &std::iter::once(g.spacing)
            .chain(g.zones.iter().map(|z| z.spacing))
            .chain(c.wall_spacings())
            .collect::<Vec<_>>(),
    );
    if sizes.len() > mrmps::resolution::MAX_SIZES {
        is.push((
            key(&["geometry", "zones"]),
            format!(
                "{} particle sizes: at most {} are supported",
                sizes.len(),
                mrmps::resolution::MAX_SIZES
            ),
        ));
    }
    let l = g.spacing;
    let needed = if c.is_multi_resolution() {
        let mut auto = c.clone();
        auto.geometry.dummy_layers = None;
        auto.wall_spacings()
            .map(|lw| auto.dummy_layers_for(lw))
            .max()
            .unwrap_or(0)
            .saturating_sub(1)
    } else {
        dummy_layers_needed(&c.solver)
    };
    if let Some(layers) = g.dummy_layers {
        if layers < needed {
            is.push((
                key(&["geometry", "dummy_layers"]),
                format!(
                    "{layers}: too few for the kernel radius max(re_factor, re_lap_factor) = {} L: at least {needed} dummy layers behind the wall layer (or leave it out: default {})",
                    c.solver.re_factor.max(c.solver.re_lap_factor),
                    needed + 1
                ),
            ));
        }
    }
    if g.fluid.is_empty() {
        is.push((
            key(&["geometry", "fluid"]),
            "at least one [[geometry.fluid]] block is required".into(),
        ));
    }
    let tol = 1e-9 * g.tank_width.max(g.tank_height).max(l);
    let mut fluid_count = 0.0;
    for (k, b) in g.fluid.iter().enumerate() {
        let path = vec![
            Seg::Key("geometry".into()),
            Seg::Key("fluid".into()),
            Seg::Index(k),
        ];
        let finite = b.origin.iter().chain(&b.size).all(|v| v.is_finite());
        if !finite || b.size[0] <= 0.0 || b.size[1] <= 0.0 {
            is.push((
                path,
                format!(
                    "origin {:?}, size {:?}: the size must be two positive numbers and the origin finite (m)",
                    b.origin, b.size
                ),
            ));
            continue;
        }
        let inside = b.origin[0] >= -tol
            && b.origin[1] >= -tol
            && b.origin[0] + b.size[0] <= g.tank_width + tol
            && b.origin[1] + b.size[1] <= g.tank_height + tol;
        if !inside {
            is.push((
                path,
                format!(
                    "block from ({}, {}) to ({}, {}) lies outside the tank [0, {}] × [0, {}] (m)",
                    b.origin[0],
                    b.origin[1],
                    b.origin[0] + b.size[0],
                    b.origin[1] + b.size[1],
                    g.tank_width,
                    g.tank_height
                ),
            ));
            continue;
        }
        let (nx, ny) = (cells(b.size[0], l), cells(b.size[1], l));
        if nx < 1.0 || ny < 1.0 {
            is.push((
                path,
                format!(
                    "size {:?} is smaller than one spacing ({l} m): the block holds no particle",
                    b.size
                ),
            ));
        }
        fluid_count += nx * ny;
        for z in &g.zones {
            let common = |d: usize| {
                ((b.origin[d] + b.size[d]).min(z.origin[d] + z.size[d])
                    - b.origin[d].max(z.origin[d]))
                .max(0.0)
            };
            fluid_count +=
                common(0) * common(1) * (1.0 / (z.spacing * z.spacing) - 1.0 / (l * l)).max(0.0);
        }
    }
    for (a, ba) in g.fluid.iter().enumerate() {
        for (b, bb) in g.fluid.iter().enumerate().skip(a + 1) {
            let overlap = |d: usize| {
                (ba.origin[d] + ba.size[d]).min(bb.origin[d] + bb.size[d])
                    - ba.origin[d].max(bb.origin[d])
            };
            if overlap(0) > 1e-6 * l && overlap(1) > 1e-6 * l {
                is.push((
                    vec![
                        Seg::Key("geometry".into()),
                        Seg::Key("fluid".into()),
                        Seg::Index(b),
                    ],
                    format!(
                        "overlaps geometry.fluid[{a}] ({} m × {} m in common): fluid blocks may touch but not overlap",
                        overlap(0),
                        overlap(1)
                    ),
                ));
            }
        }
    }
    let layers = (c.dummy_layers() as f64).min(1e12) + 1.0;
    // The finest wall spacing: an upper bound of the wall count.
    let lw = c.wall_spacings().fold(f64::INFINITY, f64::min);
    let (nx, ny) = ((g.tank_width / lw).round(), (g.tank_height / lw).round());
    let walls = (nx + 2.0 * layers) * (ny + layers) - nx * ny;
    let total = fluid_count + walls;
    if total > MAX_PARTICLES {
        is.push((
            key(&["geometry", "spacing"]),
            format!(
                "{l}: the case would make about {total:.3e} particles, more than the {MAX_PARTICLES:.0e} allowed: use a larger spacing (or --spacing-scale)"
            ),
        ));
    }
}

/// Whole spacings in a length, as fill_block counts them.
fn cells(len: f64, l: f64) -> f64 {
    (len / l + 1e-9).floor()
}

fn solver_issues(s: &SolverParams, is: &mut Issues) {
    positive(is, &["solver", "re_factor"], s.re_factor, " (spacings)");
    positive(
        is,
        &["solver", "re_lap_factor"],
        s.re_lap_factor,
        " (spacings)",
    );
    in_range(is, &["solver", "gamma"], s.gamma, 0.0, 1.0);
    in_range(is, &["solver", "gamma_mixed"], s.gamma_mixed, 0.0, 1.0);
    non_negative(is, &["solver", "surface_alpha"], s.surface_alpha);
    non_negative(is, &["solver", "surface_beta_low"], s.surface_beta_low);
    non_negative(is, &["solver", "surface_beta_high"], s.surface_beta_high);
    if s.surface_beta_low > s.surface_beta_high {
        is.push((
            key(&["solver", "surface_beta_low"]),
            format!(
                "{}: must not exceed solver.surface_beta_high = {}",
                s.surface_beta_low, s.surface_beta_high
            ),
        ));
    }
    non_negative(is, &["solver", "compressibility"], s.compressibility);
    positive(is, &["solver", "ppe_tolerance"], s.ppe_tolerance, "");
    if s.ppe_max_iterations == 0 {
        is.push((
            key(&["solver", "ppe_max_iterations"]),
            "0: must be at least 1".into(),
        ));
    }
    positive(
        is,
        &["solver", "collision", "distance"],
        s.collision.distance,
        " (spacings)",
    );
    in_range(
        is,
        &["solver", "collision", "restitution"],
        s.collision.restitution,
        0.0,
        1.0,
    );
    let ps = &s.pair_stabilizer;
    non_negative(is, &["solver", "pair_stabilizer", "strength"], ps.strength);
    let q = ps.cutoff;
    if ps.strength != 0.0 && !(q > std::f64::consts::SQRT_2 && q < 2.0) {
        is.push((
            key(&["solver", "pair_stabilizer", "cutoff"]),
            format!("{q}: must lie between √2 and 2 spacings (exclusive)"),
        ));
    }
}

fn probe_issues(c: &Case, is: &mut Issues) {
    let g = &c.geometry;
    let (w, h, l) = (g.tank_width, g.tank_height, c.wall_spacing());
    let tol = 1e-9 * w.max(h).max(l);
    let mut names = std::collections::HashSet::new();
    for (k, p) in c.probes.iter().enumerate() {
        let at = |field: &str| {
            vec![
                Seg::Key("probes".into()),
                Seg::Index(k),
                Seg::Key(field.into()),
            ]
        };
        let name = p.name();
        if name.trim().is_empty() || name.contains([',', '"', '\n', '\r']) {
            is.push((
                at("name"),
                format!("{name:?}: must be a non-empty column name without commas, quotes or line breaks"),
            ));
        } else if ["t", "dt", "kinetic_energy"].contains(&name)
            || name.starts_with(crate::run::KINETIC_ENERGY_BY_SIZE)
        {
            is.push((
                at("name"),
                format!("\"{name}\" is reserved (a timeseries.csv column): choose another"),
            ));
        } else if !names.insert(name.to_string()) {
            is.push((
                at("name"),
                format!("\"{name}\" is used by two probes: names must be unique"),
            ));
        }
        let mut within = |field: &str, v: f64, lo: f64, hi: f64, what: &str| {
            if !(v.is_finite() && v >= lo - tol && v <= hi + tol) {
                is.push((
                    at(field),
                    format!("{v}: outside the tank: {what} must lie in [{lo}, {hi}] (m)"),
                ));
            }
        };
        match *p {
            Probe::Pressure { x, y, radius, .. } => {
                within("x", x, 0.0, w, "x");
                within("y", y, 0.0, h, "y");
                if !finite_positive(radius) {
                    is.push((
                        at("radius"),
                        format!("{radius}: must be a positive number (m)"),
                    ));
                }
            }
            Probe::Height { x, .. } => within("x", x, 0.0, w, "x"),
            Probe::Front { floor_y, band, .. } => {
                within("floor_y", floor_y, 0.0, h, "floor_y");
                if let Some(b) = band {
                    if !finite_positive(b) {
                        is.push((at("band"), format!("{b}: must be a positive number (m)")));
                    }
                }
            }
            Probe::WallPressure { x, y, size, .. } => {
                within("x", x, 0.0, w, "x");
                within("y", y, 0.0, h, "y");
                if !finite_positive(size) {
                    is.push((at("size"), format!("{size}: must be a positive number (m)")));
                } else if finite_positive(l)
                    && x.is_finite()
                    && y.is_finite()
                    && !sensor_sees_a_wall(c, x, y, size)
                {
                    is.push((
                        at("x"),
                        format!(
                            "{x}: the sensor at ({x}, {y}) of size {size} covers no wall particle: x must be a side wall face (0 or tank_width = {w}, within one spacing), or y the floor (0, within size/2)"
                        ),
                    ));
                }
            }
        }
    }
}

/// Whether a `wall_pressure` probe would average at least one wall particle of
/// the case's walls: on the uniform lattice without wall zones, else on the
/// walls themselves (built only when every spacing is valid).
fn sensor_sees_a_wall(c: &Case, x: f64, y: f64, size: f64) -> bool {
    let g = &c.geometry;
    if g.wall_zones.is_empty() {
        return wall_sensor_sees_a_wall(g.tank_width, g.tank_height, c.wall_spacing(), x, y, size);
    }
    // Building the walls is only safe for a valid geometry of a sane size
    // (the wall count is bounded by the finest wall spacing's).
    let finest = c.wall_spacings().fold(f64::INFINITY, f64::min);
    let valid = finite_positive(g.tank_width)
        && finite_positive(g.tank_height)
        && finite_positive(finest)
        && (2.0 * g.tank_height + g.tank_width) / finest * (c.dummy_layers() as f64 + 1.0)
            < MAX_PARTICLES;
    if !valid {
        return true; // the geometry errors say what is wrong
    }
    let p = c.walls();
    (0..p.len()).any(|i| {
        let q = p.pos[i];
        p.kind[i] == mrmps::Kind::Wall
            && (q[0] - x).abs() < p.spacing[i]
            && (q[1] - y).abs() <= 0.5 * size
    })
}

/// Whether a `wall_pressure` probe would average at least one wall particle of
/// the tank `add_tank_walls` builds (same lattice, same test as the probe).
fn wall_sensor_sees_a_wall(w: f64, h: f64, l: f64, x: f64, y: f64, size: f64) -> bool {
    // The wall layers of geometry.rs: side columns at x = −L/2 and w + L/2 (rows
    // j = −1 .. ny−1 at y = (j + ½)L), the floor row at y = −L/2 with n columns
    // spread evenly over the width (and the corners at −L/2 and w + L/2).
    let n = (w / l + 1e-9).round().max(1.0);
    let ny = (h / l + 1e-9).round();
    let covers = |q: [f64; 2]| (q[0] - x).abs() < l && (q[1] - y).abs() <= 0.5 * size;
    let j = ((y / l) - 0.5).round().clamp(-1.0, ny - 1.0);
    let side = [-0.5 * l, w + 0.5 * l]
        .iter()
        .any(|&cx| covers([cx, (j + 0.5) * l]));
    let dx = w / n;
    let i = ((x / dx) - 0.5).round().clamp(0.0, n - 1.0);
    let floor = [(i + 0.5) * dx, -0.5 * l, w + 0.5 * l]
        .iter()
        .any(|&cx| covers([cx, -0.5 * l]));
    side || floor
}

/// Things that run but may not be what was meant.
fn warnings(c: &Case) -> Issues {
    let g = &c.geometry;
    let l = c.wall_spacing();
    let mut ws = Issues::new();
    let k = g.tank_width / l;
    if (k - k.round()).abs() > 1e-6 {
        let n = (k + 1e-9).round().max(1.0);
        ws.push((
            key(&["geometry", "tank_width"]),
            format!(
                "{} m is {k:.4} spacings (L = {l} m), not a whole number: the walls stay on the tank lines and the {n} floor particles are spread {:.6} m apart instead of L; choose a spacing that divides the tank",
                g.tank_width,
                g.tank_width / n
            ),
        ));
    }
    let k = g.tank_height / l;
    if (k - k.round()).abs() > 1e-6 {
        ws.push((
            key(&["geometry", "tank_height"]),
            format!(
                "{} m is {k:.4} spacings (L = {l} m), not a whole number: the top of the side walls lands at {:.6} m instead of {} m; choose a spacing that divides the tank",
                g.tank_height,
                (k + 1e-9).round() * l,
                g.tank_height
            ),
        ));
    }
    let (w, h) = (g.tank_width, g.tank_height);
    let tank = Tank {
        width: w,
        height: h,
    };
    for (k, z) in library_zones(&g.wall_zones).iter().enumerate() {
        if !WallLine::ALL.iter().any(|l| l.crossed_by(&tank, z)) {
            ws.push((
                vec![
                    Seg::Key("geometry".into()),
                    Seg::Key("wall_zones".into()),
                    Seg::Index(k),
                ],
                format!(
                    "origin {:?}, size {:?} crosses none of the wall lines (the floor y = 0 for x in 0..{w}, the side walls x = 0 and x = {w} for y in 0..{h}): it changes no wall particle; let it reach past the line it is meant for",
                    z.origin, z.size
                ),
            ));
        }
    }
    if !g.wall_zones.is_empty() && c.wall_spacings().all(finite_positive) {
        for st in wall_stretches(&tank, c.wall_spacing(), &library_zones(&g.wall_zones)) {
            let k = (st.to - st.from) / st.spacing;
            if (k - k.round()).abs() > 1e-6 {
                let n = (k + 1e-9).round().max(1.0);
                ws.push((
                    key(&["geometry", "wall_zones"]),
                    format!(
                        "the {:?} wall from {} to {} m is {k:.4} spacings (L = {} m), not a whole number: its {n} wall particles are spread {:.6} m apart instead of L; put the wall zone edges on that wall's lattice lines",
                        st.line,
                        st.from,
                        st.to,
                        st.spacing,
                        (st.to - st.from) / n
                    ),
                ));
            }
        }
    }
    let l = g.spacing;
    if !g.zones.is_empty() {
        let zones = c.zones();
        for (k, b) in g.fluid.iter().enumerate() {
            let mut p = Particles::default();
            let block = FluidBlock {
                origin: b.origin,
                size: b.size,
            };
            fill_block_zoned(&mut p, &block, l, &zones);
            let covered: f64 = p.spacing.iter().map(|s| s * s).sum();
            let area = b.size[0] * b.size[1];
            if (covered - area).abs() > 1e-6 * area {
                ws.push((
                    vec![Seg::Key("geometry".into()), Seg::Key("fluid".into()), Seg::Index(k)],
                    format!(
                        "the zones do not tile this block: its particles stand for {covered:.6} m² of its {area:.6} m² (gaps or overlaps at the zone edges); put each zone edge on the lattice lines of the coarser size around it (whole multiples of its spacing from the block corner)"
                    ),
                ));
            }
        }
    }
    for (k, b) in g.fluid.iter().enumerate() {
        let (nx, ny) = (cells(b.size[0], l), cells(b.size[1], l));
        let whole = |len: f64| ((len / l) - (len / l).round()).abs() <= 1e-6;
        if !(whole(b.size[0]) && whole(b.size[1])) {
            ws.push((
                vec![
                    Seg::Key("geometry".into()),
                    Seg::Key("fluid".into()),
                    Seg::Index(k),
                    Seg::Key("size".into()),
                ],
                format!(
                    "{:?} is not a whole number of spacings (L = {l} m): filled with {nx} × {ny} particles, {} m × {} m",
                    b.size,
                    nx * l,
                    ny * l
                ),
            ));
        }
    }
    let frames = c.time.end / c.time.frame_interval;
    if frames > 1.0e5 {
        ws.push((
            key(&["time", "frame_interval"]),
            format!(
                "{}: the run would write about {frames:.0} frames",
                c.time.frame_interval
            ),
        ));
    }
    ws
}

/// The library's zones of a list of `[[geometry.zones]]` or `wall_zones`.
fn library_zones(list: &[ZoneSpec]) -> Vec<Zone> {
    list.iter()
        .map(|z| Zone {
            origin: z.origin,
            size: z.size,
            spacing: z.spacing,
        })
        .collect()
}

impl Case {
    /// Multiplies every particle spacing by `f` (`--spacing-scale`): the base
    /// spacing, the zones' and the walls'.
    pub fn scale_spacing(&mut self, f: f64) {
        let g = &mut self.geometry;
        g.spacing *= f;
        if let Some(w) = g.wall_spacing.as_mut() {
            *w *= f;
        }
        for z in g.zones.iter_mut().chain(g.wall_zones.iter_mut()) {
            z.spacing *= f;
        }
    }

    /// Every wall spacing: `wall_spacing()` and the wall zones'.
    pub fn wall_spacings(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(self.wall_spacing())
            .chain(self.geometry.wall_zones.iter().map(|z| z.spacing))
    }

    /// The spacing of the walls: `geometry.wall_spacing`, by default the finest
    /// fluid spacing.
    pub fn wall_spacing(&self) -> f64 {
        let g = &self.geometry;
        g.wall_spacing
            .unwrap_or_else(|| g.zones.iter().map(|z| z.spacing).fold(g.spacing, f64::min))
    }

    /// True when the case has more than one particle size.
    pub fn is_multi_resolution(&self) -> bool {
        let g = &self.geometry;
        let l = g.spacing;
        let same = |s: f64| (s - l).abs() <= 1e-9 * l;
        !(g.zones.iter().all(|z| same(z.spacing)) && self.wall_spacings().all(same))
    }

    /// Dummy layers in use: `geometry.dummy_layers`, by default ceil(re_lap_factor)
    /// (4), or more if the number-density radius needs more. With several sizes,
    /// a fluid particle of spacing L_f half its spacing from the wall line must
    /// see wall layers (spacing L_w) out to the pair radius (r·L_f + r·L_w)/2 of
    /// eq. 15: ceil(((r L_f + r L_w)/2 − L_f/2 + L_w/2)/L_w) layers, which is
    /// ceil(r) for one size. r is max(re_factor, re_lap_factor) for fluid of the
    /// wall's own size and re_factor for the other sizes: dummies are not in the
    /// PPE (assemble.rs), so beyond r_e they enter only the viscous Laplacian,
    /// whose wall shear is left truncated for the other sizes (ν∇²u is below
    /// 1e-5 g there). Covering r_e,lap for the coarse fluid as well doubled the
    /// wall particles of the three-size dam break (docs/VALIDATION.md).
    pub fn dummy_layers(&self) -> usize {
        self.dummy_layers_for(self.wall_spacing())
    }

    /// Dummy layers behind walls of spacing `lw` (`dummy_layers` for the walls of
    /// `wall_spacing`; wall zones have their own).
    pub fn dummy_layers_for(&self, lw: f64) -> usize {
        self.geometry.dummy_layers.unwrap_or_else(|| {
            let single =
                (self.solver.re_lap_factor.ceil() as usize).max(dummy_layers_needed(&self.solver));
            if !self.is_multi_resolution() {
                return single;
            }
            let s = &self.solver;
            let first_order = s
                .re_factor
                .max(s.pair_stabilizer.cutoff)
                .max(s.collision.distance);
            let g = &self.geometry;
            std::iter::once(g.spacing)
                .chain(g.zones.iter().map(|z| z.spacing))
                .map(|lf| {
                    let r = if (lf - lw).abs() <= 1e-9 * lw {
                        s.re_factor.max(s.re_lap_factor)
                    } else {
                        first_order
                    };
                    let reach = 0.5 * (r * lf + r * lw) - 0.5 * lf + 0.5 * lw;
                    (reach / lw - 1e-9).ceil().max(0.0) as usize
                })
                .fold(single, usize::max)
        })
    }

    /// The library's zones of the case.
    pub fn zones(&self) -> Vec<Zone> {
        library_zones(&self.geometry.zones)
    }

    /// The wall and dummy particles.
    pub fn walls(&self) -> Particles {
        let g = &self.geometry;
        let tank = Tank {
            width: g.tank_width,
            height: g.tank_height,
        };
        let mut p = Particles::default();
        if g.wall_zones.is_empty() {
            add_tank_walls(&mut p, &tank, self.wall_spacing(), self.dummy_layers());
        } else {
            add_graded_tank_walls(
                &mut p,
                &tank,
                self.wall_spacing(),
                &library_zones(&g.wall_zones),
                |lw| self.dummy_layers_for(lw),
            );
        }
        p
    }

    /// Builds the particles: fluid blocks (with their zones), then the walls.
    pub fn particles(&self) -> Particles {
        let g = &self.geometry;
        let mut p = Particles::default();
        let zones = self.zones();
        for b in &g.fluid {
            fill_block_zoned(
                &mut p,
                &FluidBlock {
                    origin: b.origin,
                    size: b.size,
                },
                g.spacing,
                &zones,
            );
        }
        p.extend(&self.walls());
        p
    }

    /// The box fluid particles may not leave: the tank and its walls, and as
    /// high again above the walls.
    pub fn domain(&self) -> [[f64; 2]; 2] {
        let g = &self.geometry;
        let m = self
            .wall_spacings()
            .map(|lw| (self.dummy_layers_for(lw) + 1) as f64 * lw)
            .fold(0.0, f64::max);
        [[-m, -m], [g.tank_width + m, 2.0 * g.tank_height]]
    }
}

#[cfg(test)]
mod tests {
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
        parse(text, overrides).expect_err("must be refused").0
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
        let none =
            parse(&wall_zoned("0.1").replace("[-1.0, 0.3]", "[5.0, 5.0]"), &[]).expect("runs");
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
            off.warnings.iter().any(
                |w| w.contains("geometry.wall_zones") && w.contains("Left wall from 0 to 0.33")
            ),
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
                let l = load_scaled(&path, &[], 1.0).unwrap_or_else(|e| panic!("{name}: {}", e.0));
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
            e.starts_with(
                "case.toml:12: time.end: wrong type: found string \"soon\", expected f64"
            ),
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
            .0;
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
}
