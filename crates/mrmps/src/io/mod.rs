//! Output file formats: VTK XML unstructured grids (`.vtu`), ParaView
//! collections (`.pvd`) and plain CSV time series.
//!
//! These are format writers (and matching readers) only. They carry no
//! policy: the front end decides when to write, where, and under which
//! names. Every writer that replaces a whole file does so atomically
//! (write to a temporary sibling, flush, sync, rename), so a killed process
//! never leaves a truncated file behind.

pub mod checkpoint;
pub mod csv;
pub mod pvd;
pub mod vtu;

pub use self::csv::{read_csv, CsvWriter};
pub use self::pvd::PvdSeries;
pub use self::vtu::{read_vtu, write_vtu, ArrayData, OwnedArray, PointArray, VtuData};

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary sibling used while `path` is being written: `name.tmp`
/// in the same directory, so the final rename never crosses file systems.
fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Replaces `path` atomically with `bytes` (temporary sibling, sync, rename), for
/// front-end files such as summaries: a killed process leaves the old file or
/// the new one, never a truncated one.
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic(path, |out| out.write_all(bytes))
}

/// Writes a file atomically: `fill` writes the contents into a buffered
/// temporary file, which is then flushed, synced and renamed over `path`.
/// On any error the temporary file is removed and `path` is left as it was.
fn write_atomic<F>(path: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let tmp = tmp_path(path);
    let result = write_and_sync(&tmp, fill).and_then(|()| fs::rename(&tmp, path));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    } else {
        sync_parent_dir(path);
    }
    result
}

fn write_and_sync<F>(tmp: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let mut out = BufWriter::new(File::create(tmp)?);
    fill(&mut out)?;
    out.flush()?;
    let file = out.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()
}

/// Best effort: makes the rename durable on Unix. Errors are ignored because
/// not every platform or file system allows syncing a directory.
fn sync_parent_dir(path: &Path) {
    #[cfg(unix)]
    if let Some(dir) = path.parent() {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// Escapes the five XML special characters for use in an attribute value.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// Reverses [`xml_escape`].
fn xml_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The value of attribute `name` in an XML start tag (the text between
/// `<` and `>`), unescaped. Simple scanning; enough for files we wrote.
fn xml_attr(tag: &str, name: &str) -> Option<String> {
    let mut rest = tag;
    while let Some(pos) = rest.find(name) {
        let before_ok = rest[..pos]
            .chars()
            .next_back()
            .is_none_or(char::is_whitespace);
        let after = rest[pos + name.len()..].trim_start();
        if before_ok {
            if let Some(val) = after.strip_prefix('=') {
                let val = val.trim_start();
                let quote = val.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let end = val[1..].find(quote)?;
                    return Some(xml_unescape(&val[1..1 + end]));
                }
            }
        }
        rest = &rest[pos + name.len()..];
    }
    None
}

/// An `InvalidData` error naming the file.
fn invalid_data(path: &Path, msg: impl std::fmt::Display) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}: {msg}", path.display()),
    )
}

/// Helpers for the tests of the format modules.
#[cfg(test)]
pub(crate) mod test_util {
    use std::path::PathBuf;

    /// A fresh directory under the system temp dir, removed on drop.
    pub(crate) struct TempDir(PathBuf);

    impl TempDir {
        pub(crate) fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!("mrmps-io-{}-{name}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).expect("create temp dir");
            TempDir(dir)
        }

        pub(crate) fn file(&self, name: &str) -> PathBuf {
            self.0.join(name)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attr_scanning() {
        let tag = r#"DataArray type="Float64" Name="a&amp;b" NumberOfComponents='3'"#;
        assert_eq!(xml_attr(tag, "type").as_deref(), Some("Float64"));
        assert_eq!(xml_attr(tag, "Name").as_deref(), Some("a&b"));
        assert_eq!(xml_attr(tag, "NumberOfComponents").as_deref(), Some("3"));
        assert_eq!(xml_attr(tag, "Components"), None);
        assert_eq!(xml_attr(tag, "format"), None);
    }

    #[test]
    fn escape_round_trip() {
        let s = r#"a<b>&"c'"#;
        assert_eq!(xml_unescape(&xml_escape(s)), s);
    }

    #[test]
    fn tmp_is_sibling() {
        let p = Path::new("/x/y/frame.vtu");
        assert_eq!(tmp_path(p), Path::new("/x/y/frame.vtu.tmp"));
    }
}
