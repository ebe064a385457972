//! Plain CSV time series: one header line of column names, then one line of
//! numbers per row. Lines starting with `#` are comments.

use super::invalid_data;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Appends rows of numbers to a CSV file. Every row is written with a single
/// `write` call and no user-space buffering, so a killed process leaves at
/// worst the rows written so far (in practice never a half line).
#[derive(Debug)]
pub struct CsvWriter {
    file: File,
    path: PathBuf,
    ncols: usize,
}

impl CsvWriter {
    /// Creates (or truncates) `path` and writes the header line.
    /// Fails with `InvalidInput` if a column name is empty or contains a
    /// comma, a quote or a line break.
    pub fn create(path: &Path, columns: &[String]) -> io::Result<Self> {
        let header = header_line(path, columns)?;
        let mut file = File::create(path)?;
        file.write_all(header.as_bytes())?;
        Ok(CsvWriter {
            file,
            path: path.to_path_buf(),
            ncols: columns.len(),
        })
    }

    /// Opens an existing CSV file for appending (to resume a run). Its header
    /// must list exactly `columns`, else this fails with `InvalidData`.
    /// An unterminated last line (left by a crash) is cut off first.
    pub fn append(path: &Path, columns: &[String]) -> io::Result<Self> {
        header_line(path, columns)?;
        let mut file = OpenOptions::new().read(true).write(true).open(path)?;
        let mut text = String::new();
        file.read_to_string(&mut text)?;
        let found = first_data_line(&text).map(split_header);
        if found.as_deref() != Some(columns) {
            return Err(invalid_data(
                path,
                format!("header is {found:?}, expected {columns:?}"),
            ));
        }
        let complete = text.rfind('\n').map_or(0, |i| i + 1);
        if complete < text.len() {
            file.set_len(complete as u64)?;
        }
        file.seek(SeekFrom::End(0))?;
        Ok(CsvWriter {
            file,
            path: path.to_path_buf(),
            ncols: columns.len(),
        })
    }

    /// Opens an existing CSV file to resume a run from a checkpoint at time
    /// `t_max`: rows whose first value is greater than `t_max` (written after
    /// the checkpoint), rows that do not parse and an unterminated last line
    /// are dropped, the rest is kept as it is, then the file is opened for
    /// appending. The header must list exactly `columns` (else `InvalidData`).
    /// The file is rewritten atomically, and only when something is dropped.
    pub fn resume_at(path: &Path, columns: &[String], t_max: f64) -> io::Result<Self> {
        header_line(path, columns)?;
        let text = fs::read_to_string(path)?;
        let found = first_data_line(&text).map(split_header);
        if found.as_deref() != Some(columns) {
            return Err(invalid_data(
                path,
                format!("header is {found:?}, expected {columns:?}"),
            ));
        }
        let mut kept = String::with_capacity(text.len());
        let mut header_seen = false;
        for line in text.split_inclusive('\n') {
            if !line.ends_with('\n') {
                break; // a line cut short by a crash
            }
            let l = line.trim();
            let keep = if l.is_empty() || l.starts_with('#') {
                true
            } else if !header_seen {
                header_seen = true;
                true
            } else {
                parse_row(l, columns.len()).is_ok_and(|row| row[0] <= t_max)
            };
            if keep {
                kept.push_str(line);
            }
        }
        if kept.len() != text.len() {
            super::write_file_atomic(path, kept.as_bytes())?;
        }
        Self::append(path, columns)
    }

    /// Writes one row and flushes it. Fails with `InvalidInput` if the row
    /// length differs from the number of columns. Values are written in
    /// Rust's shortest round-trip form (`NaN`, `inf` for non-finite values).
    pub fn write_row(&mut self, values: &[f64]) -> io::Result<()> {
        if values.len() != self.ncols {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "{}: row has {} values, expected {}",
                    self.path.display(),
                    values.len(),
                    self.ncols
                ),
            ));
        }
        let mut line = values
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(",");
        line.push('\n');
        self.file.write_all(line.as_bytes())?;
        self.file.flush()
    }

    /// The path of the file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Validates the column names and returns the header line.
fn header_line(path: &Path, columns: &[String]) -> io::Result<String> {
    if let Some(bad) = columns
        .iter()
        .find(|c| c.trim().is_empty() || c.contains([',', '"', '\n', '\r']))
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: invalid column name {bad:?}", path.display()),
        ));
    }
    Ok(columns.join(",") + "\n")
}

/// Lines that are neither blank nor comments, with their 1-based numbers.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

fn first_data_line(text: &str) -> Option<&str> {
    data_lines(text).next().map(|(_, l)| l)
}

fn split_header(line: &str) -> Vec<String> {
    line.split(',').map(|c| c.trim().to_string()).collect()
}

/// Reads a CSV file of numbers: returns the header (column names) and the
/// rows. Blank lines and lines starting with `#` are skipped. Fails with
/// `InvalidData`, naming the file and line, on a non-numeric field or a row
/// whose length differs from the header's.
pub fn read_csv(path: &Path) -> io::Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = fs::read_to_string(path)?;
    let mut lines = data_lines(&text);
    let header = match lines.next() {
        Some((_, l)) => split_header(l),
        None => return Err(invalid_data(path, "no header line")),
    };
    let rows = lines
        .map(|(n, l)| {
            parse_row(l, header.len()).map_err(|m| invalid_data(path, format!("line {n}: {m}")))
        })
        .collect::<io::Result<Vec<_>>>()?;
    Ok((header, rows))
}

fn parse_row(line: &str, ncols: usize) -> Result<Vec<f64>, String> {
    let row = line
        .split(',')
        .map(|f| {
            f.trim()
                .parse::<f64>()
                .map_err(|_| format!("not a number: {:?}", f.trim()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if row.len() != ncols {
        return Err(format!("{} values, expected {ncols}", row.len()));
    }
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_util::TempDir;

    fn cols(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn write_read_round_trip() {
        let tmp = TempDir::new("ts.csv");
        let path = tmp.file("ts.csv");
        let c = cols(&["t", "dt", "kinetic_energy"]);
        let mut w = CsvWriter::create(&path, &c).expect("create");
        let rows = vec![
            vec![0.0, 1e-4, 0.0],
            vec![0.1, 1.0 / 3.0, 1.234_567_890_123_456_7e-17],
            vec![0.2, f64::INFINITY, -5e300],
        ];
        for r in &rows {
            w.write_row(r).expect("row");
        }
        assert!(w.write_row(&[1.0]).is_err());
        let (h, back) = read_csv(&path).expect("read");
        assert_eq!(h, c);
        assert_eq!(back, rows);
    }

    #[test]
    fn append_checks_header_and_cuts_partial_line() {
        let tmp = TempDir::new("app.csv");
        let path = tmp.file("app.csv");
        let c = cols(&["t", "p"]);
        let mut w = CsvWriter::create(&path, &c).expect("create");
        w.write_row(&[0.0, 1.0]).expect("row");
        drop(w);
        let mut f = OpenOptions::new().append(true).open(&path).expect("open");
        f.write_all(b"# comment\n0.5,2").expect("partial");
        drop(f);
        assert!(CsvWriter::append(&path, &cols(&["t", "q"])).is_err());
        let mut w = CsvWriter::append(&path, &c).expect("append");
        w.write_row(&[1.0, 3.0]).expect("row");
        let (_, rows) = read_csv(&path).expect("read");
        assert_eq!(rows, vec![vec![0.0, 1.0], vec![1.0, 3.0]]);
    }

    #[test]
    fn resume_drops_rows_after_the_checkpoint() {
        let tmp = TempDir::new("resume.csv");
        let path = tmp.file("resume.csv");
        let c = cols(&["t", "p"]);
        let mut w = CsvWriter::create(&path, &c).expect("create");
        for k in 0..6 {
            w.write_row(&[k as f64 * 0.1, k as f64]).expect("row");
        }
        drop(w);
        let mut f = OpenOptions::new().append(true).open(&path).expect("open");
        f.write_all(b"0.6,6").expect("partial");
        drop(f);
        assert!(CsvWriter::resume_at(&path, &cols(&["t"]), 0.3).is_err());
        let mut w = CsvWriter::resume_at(&path, &c, 0.30000000000000004).expect("resume");
        w.write_row(&[0.35, 9.0]).expect("row");
        let (_, rows) = read_csv(&path).expect("read");
        let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        assert_eq!(t, vec![0.0, 0.1, 0.2, 0.30000000000000004, 0.35]);
        // Nothing to drop: the file is kept as it is.
        drop(w);
        let before = fs::read_to_string(&path).expect("text");
        drop(CsvWriter::resume_at(&path, &c, 1.0).expect("resume"));
        assert_eq!(fs::read_to_string(&path).expect("text"), before);
    }

    #[test]
    fn bad_input() {
        let tmp = TempDir::new("bad.csv");
        let path = tmp.file("bad.csv");
        assert!(CsvWriter::create(&path, &cols(&["a,b"])).is_err());
        fs::write(&path, "t,x\n1,2\n3,oops\n").expect("write");
        let err = read_csv(&path).expect_err("bad number");
        assert!(err.to_string().contains("line 3"), "{err}");
        fs::write(&path, "t,x\n1,2,3\n").expect("write");
        assert!(read_csv(&path).is_err());
    }
}
