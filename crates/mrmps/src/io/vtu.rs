//! VTK XML `UnstructuredGrid` files (`.vtu`) holding one vertex cell per
//! particle, in the inline `binary` (base64) encoding with `UInt32` headers.

use super::{invalid_data, write_atomic, xml_attr, xml_escape};
use base64::engine::general_purpose::STANDARD;
use base64::write::EncoderWriter;
use base64::Engine as _;
use std::fs;
use std::io::{self, Write};
use std::path::Path;

/// VTK cell type id of a single vertex.
const VTK_VERTEX: u8 = 1;

/// The values of one point array, borrowed from the caller.
#[derive(Debug, Clone, Copy)]
pub enum ArrayData<'a> {
    /// One scalar per point, written as `Float64`.
    F64(&'a [f64]),
    /// One 2D vector per point, written as 3-component `Float64` (z = 0).
    Vec2(&'a [[f64; 2]]),
    /// One byte per point (e.g. a particle kind), written as `UInt8`.
    U8(&'a [u8]),
    /// One unsigned integer per point (e.g. a particle id), written as `UInt32`.
    U32(&'a [u32]),
}

impl ArrayData<'_> {
    /// Number of points (not components) the array holds.
    pub fn len(&self) -> usize {
        match self {
            ArrayData::F64(v) => v.len(),
            ArrayData::Vec2(v) => v.len(),
            ArrayData::U8(v) => v.len(),
            ArrayData::U32(v) => v.len(),
        }
    }

    /// True when the array holds no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A named point array to write into the `PointData` section.
#[derive(Debug, Clone, Copy)]
pub struct PointArray<'a> {
    /// Array name as shown in ParaView.
    pub name: &'a str,
    /// The values, one entry per point.
    pub data: ArrayData<'a>,
}

/// The values of one point array read back from a file.
#[derive(Debug, Clone, PartialEq)]
pub enum OwnedArray {
    /// One scalar per point (any 1-component numeric type but `UInt8` and `UInt32`).
    F64(Vec<f64>),
    /// One 2D vector per point (2 or 3 components; z is dropped).
    Vec2(Vec<[f64; 2]>),
    /// One byte per point (`UInt8`).
    U8(Vec<u8>),
    /// One unsigned integer per point (`UInt32`).
    U32(Vec<u32>),
}

impl OwnedArray {
    /// The array as one scalar per point, converting bytes to `f64`;
    /// `None` for vector arrays.
    pub fn to_scalars(&self) -> Option<Vec<f64>> {
        match self {
            OwnedArray::F64(v) => Some(v.clone()),
            OwnedArray::U8(v) => Some(v.iter().map(|&b| f64::from(b)).collect()),
            OwnedArray::U32(v) => Some(v.iter().map(|&b| f64::from(b)).collect()),
            OwnedArray::Vec2(_) => None,
        }
    }
}

/// Contents of a `.vtu` file read by [`read_vtu`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VtuData {
    /// Point positions (the z coordinate is dropped).
    pub positions: Vec<[f64; 2]>,
    /// Point arrays in file order, by name.
    pub arrays: Vec<(String, OwnedArray)>,
}

impl VtuData {
    /// The point array called `name`, if present.
    pub fn array(&self, name: &str) -> Option<&OwnedArray> {
        self.arrays.iter().find(|(n, _)| n == name).map(|(_, a)| a)
    }
}

/// Writes `positions` and `arrays` as a VTK XML unstructured grid with one
/// `VTK_VERTEX` cell per point. The file is replaced atomically.
///
/// Fails with `InvalidInput` (naming the array) when an array's length
/// differs from the number of positions.
pub fn write_vtu(path: &Path, positions: &[[f64; 2]], arrays: &[PointArray]) -> io::Result<()> {
    validate(positions.len(), arrays)?;
    write_atomic(path, |out| write_body(out, positions, arrays))
}

fn validate(n: usize, arrays: &[PointArray]) -> io::Result<()> {
    for a in arrays {
        if a.data.len() != n {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "vtu point array `{}` has {} values, expected {n} (one per position)",
                    a.name,
                    a.data.len()
                ),
            ));
        }
    }
    // Largest array is connectivity/offsets at 8 bytes or points at 24 bytes.
    if n.checked_mul(24).is_none_or(|b| b > u32::MAX as usize) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("vtu: {n} points is too many for UInt32 array headers"),
        ));
    }
    Ok(())
}

fn write_body<W: Write>(out: &mut W, pos: &[[f64; 2]], arrays: &[PointArray]) -> io::Result<()> {
    let n = pos.len();
    writeln!(out, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        out,
        r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">"#
    )?;
    writeln!(out, "  <UnstructuredGrid>")?;
    writeln!(
        out,
        r#"    <Piece NumberOfPoints="{n}" NumberOfCells="{n}">"#
    )?;
    writeln!(out, "      <PointData>")?;
    for a in arrays {
        write_point_array(out, a)?;
    }
    writeln!(out, "      </PointData>")?;
    writeln!(out, "      <Points>")?;
    write_array(out, "Float64", "Points", 3, |w| write_vec3(w, pos))?;
    writeln!(out, "      </Points>")?;
    write_cells(out, n)?;
    writeln!(out, "    </Piece>")?;
    writeln!(out, "  </UnstructuredGrid>")?;
    writeln!(out, "</VTKFile>")
}

fn write_point_array<W: Write>(out: &mut W, a: &PointArray) -> io::Result<()> {
    match a.data {
        ArrayData::F64(v) => write_array(out, "Float64", a.name, 1, |w| write_f64s(w, v)),
        ArrayData::Vec2(v) => write_array(out, "Float64", a.name, 3, |w| write_vec3(w, v)),
        ArrayData::U8(v) => write_array(out, "UInt8", a.name, 1, |w| w.write_all(v)),
        ArrayData::U32(v) => write_array(out, "UInt32", a.name, 1, |w| {
            v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes()))
        }),
    }
}

fn write_cells<W: Write>(out: &mut W, n: usize) -> io::Result<()> {
    let ids = |w: &mut dyn Write, start: i64| -> io::Result<()> {
        (start..start + n as i64).try_for_each(|i| w.write_all(&i.to_le_bytes()))
    };
    writeln!(out, "      <Cells>")?;
    write_array(out, "Int64", "connectivity", 1, |w| ids(w, 0))?;
    write_array(out, "Int64", "offsets", 1, |w| ids(w, 1))?;
    write_array(out, "UInt8", "types", 1, |w| {
        w.write_all(&vec![VTK_VERTEX; n])
    })?;
    writeln!(out, "      </Cells>")
}

/// Writes one `<DataArray>` element; `data` writes the raw little-endian
/// bytes, which are counted and base64-encoded behind a `UInt32` byte count.
fn write_array<W, F>(out: &mut W, ty: &str, name: &str, ncomp: usize, data: F) -> io::Result<()>
where
    W: Write,
    F: Fn(&mut dyn Write) -> io::Result<()>,
{
    let mut counter = ByteCounter(0);
    data(&mut counter)?;
    let nbytes = u32::try_from(counter.0)
        .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "vtu: array larger than 4 GiB"))?;
    write!(
        out,
        r#"        <DataArray type="{ty}" Name="{}" NumberOfComponents="{ncomp}" format="binary">"#,
        xml_escape(name)
    )?;
    {
        let mut enc = EncoderWriter::new(&mut *out, &STANDARD);
        enc.write_all(&nbytes.to_le_bytes())?;
        data(&mut enc)?;
        enc.finish()?;
    }
    writeln!(out, "</DataArray>")
}

fn write_f64s(w: &mut dyn Write, v: &[f64]) -> io::Result<()> {
    v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes()))
}

fn write_vec3(w: &mut dyn Write, v: &[[f64; 2]]) -> io::Result<()> {
    v.iter().try_for_each(|p| {
        let mut buf = [0u8; 24];
        buf[..8].copy_from_slice(&p[0].to_le_bytes());
        buf[8..16].copy_from_slice(&p[1].to_le_bytes());
        w.write_all(&buf)
    })
}

/// A writer that only counts bytes (to compute the array header up front).
struct ByteCounter(usize);

impl Write for ByteCounter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0 += buf.len();
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Reads a `.vtu` file as written by [`write_vtu`]: inline `binary`
/// (uncompressed, `UInt32` header) data arrays. Positions and point arrays
/// are returned; cells are ignored. Also accepts `Float32` and integer
/// scalar arrays, converted to `f64`.
pub fn read_vtu(path: &Path) -> io::Result<VtuData> {
    let text = fs::read_to_string(path)?;
    let err = |msg: &str| invalid_data(path, msg);
    if !text.contains(r#"type="UnstructuredGrid""#) {
        return Err(err("not a VTK UnstructuredGrid file"));
    }
    if text.contains("compressor=") {
        return Err(err("compressed vtu files are not supported"));
    }
    let points = section(&text, "<Points>", "</Points>").ok_or_else(|| err("no <Points>"))?;
    let pts = data_arrays(points)
        .next()
        .ok_or_else(|| err("no DataArray in <Points>"))?;
    let positions = match decode_array(&pts).map_err(|m| err(&m))? {
        OwnedArray::Vec2(p) => p,
        _ => return Err(err("<Points> is not a 2- or 3-component array")),
    };
    let mut arrays = Vec::new();
    if let Some(pd) = section(&text, "<PointData", "</PointData>") {
        for raw in data_arrays(pd) {
            let name = xml_attr(raw.tag, "Name").ok_or_else(|| err("unnamed point array"))?;
            let arr = decode_array(&raw).map_err(|m| err(&format!("array `{name}`: {m}")))?;
            arrays.push((name, arr));
        }
    }
    Ok(VtuData { positions, arrays })
}

/// The text between `open` and the following `close`.
fn section<'t>(text: &'t str, open: &str, close: &str) -> Option<&'t str> {
    let start = text.find(open)? + open.len();
    let len = text[start..].find(close)?;
    Some(&text[start..start + len])
}

/// A `<DataArray>` element: the text of its start tag and its contents.
struct RawArray<'t> {
    tag: &'t str,
    body: &'t str,
}

/// Iterates over the `<DataArray ...>body</DataArray>` elements in `text`.
fn data_arrays(text: &str) -> impl Iterator<Item = RawArray<'_>> {
    let mut rest = text;
    std::iter::from_fn(move || {
        let start = rest.find("<DataArray")? + 1;
        let tag_len = rest[start..].find('>')?;
        let tag = &rest[start..start + tag_len];
        let body_start = start + tag_len + 1;
        let body_len = rest[body_start..].find("</DataArray>")?;
        let body = &rest[body_start..body_start + body_len];
        rest = &rest[body_start + body_len..];
        Some(RawArray { tag, body })
    })
}

fn decode_array(raw: &RawArray) -> Result<OwnedArray, String> {
    let ty = xml_attr(raw.tag, "type").ok_or("missing type")?;
    let ncomp: usize = xml_attr(raw.tag, "NumberOfComponents")
        .map_or(Ok(1), |s| s.trim().parse())
        .map_err(|_| "bad NumberOfComponents")?;
    if xml_attr(raw.tag, "format").as_deref() != Some("binary") {
        return Err("only format=\"binary\" is supported".into());
    }
    let bytes = decode_payload(raw.body)?;
    if ty == "UInt8" && ncomp == 1 {
        return Ok(OwnedArray::U8(bytes));
    }
    if ty == "UInt32" && ncomp == 1 && bytes.len().is_multiple_of(4) {
        return Ok(OwnedArray::U32(
            bytes
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        ));
    }
    let values = bytes_to_f64(&ty, &bytes)?;
    match ncomp {
        1 => Ok(OwnedArray::F64(values)),
        2 | 3 if values.len().is_multiple_of(ncomp) => Ok(OwnedArray::Vec2(
            values.chunks_exact(ncomp).map(|c| [c[0], c[1]]).collect(),
        )),
        _ => Err(format!(
            "unsupported {ncomp}-component array of {} values",
            values.len()
        )),
    }
}

/// Base64-decodes an element body and strips the `UInt32` byte-count header.
fn decode_payload(body: &str) -> Result<Vec<u8>, String> {
    let compact: String = body.chars().filter(|c| !c.is_whitespace()).collect();
    let mut bytes = STANDARD
        .decode(compact.as_bytes())
        .map_err(|e| format!("bad base64 data: {e}"))?;
    if bytes.len() < 4 {
        return Err("data shorter than its header".into());
    }
    let declared = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as usize;
    if declared != bytes.len() - 4 {
        return Err(format!(
            "header says {declared} bytes but {} follow",
            bytes.len() - 4
        ));
    }
    bytes.drain(..4);
    Ok(bytes)
}

fn bytes_to_f64(ty: &str, b: &[u8]) -> Result<Vec<f64>, String> {
    fn conv<const N: usize>(b: &[u8], f: impl Fn([u8; N]) -> f64) -> Result<Vec<f64>, String> {
        if !b.len().is_multiple_of(N) {
            return Err(format!("{} bytes is not a multiple of {N}", b.len()));
        }
        Ok(b.chunks_exact(N)
            .map(|c| f(c.try_into().unwrap_or([0; N])))
            .collect())
    }
    match ty {
        "Float64" => conv(b, f64::from_le_bytes),
        "Float32" => conv(b, |c| f64::from(f32::from_le_bytes(c))),
        "Int64" => conv(b, |c| i64::from_le_bytes(c) as f64),
        "UInt64" => conv(b, |c| u64::from_le_bytes(c) as f64),
        "Int32" => conv(b, |c| f64::from(i32::from_le_bytes(c))),
        "UInt32" => conv(b, |c| f64::from(u32::from_le_bytes(c))),
        "UInt8" => conv(b, |c: [u8; 1]| f64::from(c[0])),
        "Int8" => conv(b, |c: [u8; 1]| f64::from(c[0] as i8)),
        other => Err(format!("unsupported data type {other}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_util::TempDir;

    #[test]
    fn round_trip() {
        let tmp = TempDir::new("rt.vtu");
        let path = tmp.file("rt.vtu");
        let pos = vec![[0.0, 1.0], [0.5, -2.25], [1e-300, 3.0e8]];
        let p = vec![1.5, -0.0, f64::MAX];
        let v = vec![[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]];
        let kind = vec![0u8, 1, 2];
        let arrays = [
            PointArray {
                name: "pressure",
                data: ArrayData::F64(&p),
            },
            PointArray {
                name: "velocity",
                data: ArrayData::Vec2(&v),
            },
            PointArray {
                name: "kind",
                data: ArrayData::U8(&kind),
            },
        ];
        write_vtu(&path, &pos, &arrays).expect("write");
        assert!(!path.with_extension("vtu.tmp").exists());
        let back = read_vtu(&path).expect("read");
        assert_eq!(back.positions, pos);
        assert_eq!(back.array("pressure"), Some(&OwnedArray::F64(p)));
        assert_eq!(back.array("velocity"), Some(&OwnedArray::Vec2(v)));
        assert_eq!(back.array("kind"), Some(&OwnedArray::U8(kind)));
        assert_eq!(back.arrays.len(), 3);
        let text = fs::read_to_string(&path).expect("text");
        assert!(text.contains(r#"header_type="UInt32""#));
        assert!(text.contains(r#"Name="types""#));
    }

    #[test]
    fn empty_grid_round_trips() {
        let tmp = TempDir::new("empty.vtu");
        let path = tmp.file("empty.vtu");
        write_vtu(
            &path,
            &[],
            &[PointArray {
                name: "p",
                data: ArrayData::F64(&[]),
            }],
        )
        .expect("write");
        let back = read_vtu(&path).expect("read");
        assert!(back.positions.is_empty());
        assert_eq!(back.array("p"), Some(&OwnedArray::F64(vec![])));
    }

    #[test]
    fn length_mismatch_names_array() {
        let tmp = TempDir::new("bad.vtu");
        let path = tmp.file("bad.vtu");
        let err = write_vtu(
            &path,
            &[[0.0, 0.0]],
            &[PointArray {
                name: "density",
                data: ArrayData::F64(&[1.0, 2.0]),
            }],
        )
        .expect_err("must fail");
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(err.to_string().contains("density"));
        assert!(!path.exists());
    }

    #[test]
    fn header_counts_bytes() {
        // Decode the first array by hand: 4-byte header = 8 bytes of data.
        let tmp = TempDir::new("hdr.vtu");
        let path = tmp.file("hdr.vtu");
        write_vtu(
            &path,
            &[[1.0, 2.0]],
            &[PointArray {
                name: "a",
                data: ArrayData::F64(&[7.0]),
            }],
        )
        .expect("write");
        let text = fs::read_to_string(&path).expect("text");
        let raw = data_arrays(&text).next().expect("array");
        let bytes = STANDARD.decode(raw.body.trim()).expect("base64");
        assert_eq!(&bytes[..4], &8u32.to_le_bytes());
        assert_eq!(&bytes[4..], &7.0f64.to_le_bytes());
    }
}
