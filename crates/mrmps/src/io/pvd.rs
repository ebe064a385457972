//! ParaView collection files (`.pvd`) listing a time series of `.vtu` frames.

use super::{invalid_data, write_atomic, xml_attr, xml_escape};
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// A `.pvd` time series. Each [`push`](PvdSeries::push) rewrites the whole
/// file atomically, so the file on disk always lists every frame so far and
/// is never half written.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdSeries {
    path: PathBuf,
    frames: Vec<(f64, String)>,
}

impl PvdSeries {
    /// A new, empty series that will be written to `pvd_path` on the first
    /// [`push`](PvdSeries::push). Nothing is read or written yet.
    pub fn new(pvd_path: &Path) -> Self {
        PvdSeries {
            path: pvd_path.to_path_buf(),
            frames: Vec::new(),
        }
    }

    /// Reads the frames listed in an existing `.pvd` file (to resume a run).
    /// Fails with `NotFound` if the file does not exist and `InvalidData` if
    /// a `<DataSet>` lacks a numeric `timestep` or a `file` attribute.
    pub fn from_existing(pvd_path: &Path) -> io::Result<Self> {
        let text = fs::read_to_string(pvd_path)?;
        let frames = parse_frames(&text).map_err(|m| invalid_data(pvd_path, m))?;
        Ok(PvdSeries {
            path: pvd_path.to_path_buf(),
            frames,
        })
    }

    /// Appends a frame at `time` whose `.vtu` file is `relative_vtu_path`
    /// (relative to the `.pvd` file's directory) and rewrites the file.
    /// Fails with `InvalidInput` if `time` is not finite.
    pub fn push(&mut self, time: f64, relative_vtu_path: &str) -> io::Result<()> {
        if !time.is_finite() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{}: frame time {time} is not finite", self.path.display()),
            ));
        }
        self.frames.push((time, relative_vtu_path.to_string()));
        self.write()
    }

    /// Drops, in memory only, every frame with a time greater than `time`
    /// (e.g. frames written after the checkpoint a run resumes from). The
    /// file is rewritten by the next [`push`](PvdSeries::push) or
    /// [`write`](PvdSeries::write).
    pub fn truncate_after(&mut self, time: f64) {
        self.frames.retain(|(t, _)| *t <= time);
    }

    /// Rewrites the `.pvd` file atomically with the frames held now.
    pub fn write(&self) -> io::Result<()> {
        write_atomic(&self.path, |out| write_collection(out, &self.frames))
    }

    /// The frames so far as `(time, relative .vtu path)`, in push order.
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// The path of the `.pvd` file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

fn write_collection<W: Write>(out: &mut W, frames: &[(f64, String)]) -> io::Result<()> {
    writeln!(out, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        out,
        r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#
    )?;
    writeln!(out, "  <Collection>")?;
    for (t, file) in frames {
        writeln!(
            out,
            r#"    <DataSet timestep="{t}" group="" part="0" file="{}"/>"#,
            xml_escape(file)
        )?;
    }
    writeln!(out, "  </Collection>")?;
    writeln!(out, "</VTKFile>")
}

/// Scans the `<DataSet .../>` tags of a collection file.
fn parse_frames(text: &str) -> Result<Vec<(f64, String)>, String> {
    let mut frames = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("<DataSet") {
        let len = rest[start..]
            .find('>')
            .ok_or("unterminated <DataSet> tag")?;
        let tag = &rest[start + 1..start + len];
        let t = xml_attr(tag, "timestep").ok_or("<DataSet> without timestep")?;
        let t: f64 = t
            .trim()
            .parse()
            .map_err(|_| format!("bad timestep \"{t}\""))?;
        let file = xml_attr(tag, "file").ok_or("<DataSet> without file")?;
        frames.push((t, file));
        rest = &rest[start + len..];
    }
    Ok(frames)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_util::TempDir;

    #[test]
    fn push_and_read_back() {
        let tmp = TempDir::new("frames.pvd");
        let path = tmp.file("frames.pvd");
        let mut s = PvdSeries::new(&path);
        s.push(0.0, "frames/f_000000.vtu").expect("push");
        s.push(0.1, "frames/f_000001.vtu").expect("push");
        s.push(1.0 / 3.0, "frames/a&b.vtu").expect("push");
        assert!(!path.with_extension("pvd.tmp").exists());
        let back = PvdSeries::from_existing(&path).expect("read");
        assert_eq!(back, s);
        assert_eq!(back.frames()[2], (1.0 / 3.0, "frames/a&b.vtu".to_string()));
        let text = fs::read_to_string(&path).expect("text");
        assert!(text
            .contains(r#"<DataSet timestep="0.1" group="" part="0" file="frames/f_000001.vtu"/>"#));
    }

    #[test]
    fn resume_truncates_and_appends() {
        let tmp = TempDir::new("resume.pvd");
        let path = tmp.file("resume.pvd");
        let mut s = PvdSeries::new(&path);
        for i in 0..5 {
            s.push(i as f64 * 0.5, &format!("f{i}.vtu")).expect("push");
        }
        let mut r = PvdSeries::from_existing(&path).expect("read");
        r.truncate_after(1.0);
        r.push(1.25, "g.vtu").expect("push");
        let back = PvdSeries::from_existing(&path).expect("read");
        let times: Vec<f64> = back.frames().iter().map(|f| f.0).collect();
        assert_eq!(times, vec![0.0, 0.5, 1.0, 1.25]);
    }

    #[test]
    fn missing_and_bad_files() {
        let tmp_missing = TempDir::new("nope.pvd");
        let missing = tmp_missing.file("nope.pvd");
        let err = PvdSeries::from_existing(&missing).expect_err("missing");
        assert_eq!(err.kind(), io::ErrorKind::NotFound);
        let tmp_bad = TempDir::new("bad.pvd");
        let bad = tmp_bad.file("bad.pvd");
        fs::write(&bad, r#"<DataSet timestep="x" file="a.vtu"/>"#).expect("write");
        let err = PvdSeries::from_existing(&bad).expect_err("bad");
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        let mut s = PvdSeries::new(&bad);
        assert!(s.push(f64::NAN, "a.vtu").is_err());
    }
}
