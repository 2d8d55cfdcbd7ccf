//! VTK XML files (.vtu particles, .vti grids, .pvd series) as the run writes them, and the
//! decoding of their data blocks (used by the renderer's reader).
//!
//! Format (VTK's "XML file formats", vtk.org, and `vtkXMLWriter`/`vtkZLibDataCompressor`):
//! `<AppendedData encoding="base64">`, `compressor="vtkZLibDataCompressor"`,
//! `header_type="UInt64"`, little endian. Each array is a block header
//! `[nb, nu, np, nc_1 … nc_nb]` (UInt64: number of blocks, uncompressed block size, size of the
//! last partial block or 0, compressed size of each block), base64-encoded on its own, followed
//! by the zlib streams of the blocks, base64-encoded together; a `DataArray`'s `offset` is the
//! position of its header in the base64 text after the `_`. This is what ParaView, VTK, meshio
//! and vtkio (splashsurf's reader) read, and the file is valid XML. Every file carries its
//! simulated time as a `TimeValue` field (s). Integer arrays are written as integers.

use std::fmt::Write as _;
use std::io::{Read, Write};

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as B64;
use rayon::prelude::*;
use thiserror::Error;

/// Uncompressed bytes per zlib block (VTK's default, 32 KiB).
pub const BLOCK_SIZE: usize = 32 * 1024;

/// The zlib level of the frames: level 1 (`Compression::fast()`). Measured on the default
/// run's 228 frame files (docs/speed.md, "Stage B speed (session 6)"): against the default
/// level 6 (serial) the files grow by 0.15 % and the compression's share of stage B falls
/// from 7.7 % to 2.9 % (with the blocks compressed in parallel); any zlib reader (VTK,
/// ParaView, meshio, vtkio) inflates every level alike.
pub const COMPRESSION: flate2::Compression = flate2::Compression::fast();

/// The values of an array, in their file type.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// `Float32`.
    F32(Vec<f32>),
    /// `UInt8` (e.g. a particle class code).
    U8(Vec<u8>),
    /// `UInt64` (e.g. a particle id).
    U64(Vec<u64>),
}

impl Values {
    /// The VTK type name.
    pub fn vtk_type(&self) -> &'static str {
        match self {
            Values::F32(_) => "Float32",
            Values::U8(_) => "UInt8",
            Values::U64(_) => "UInt64",
        }
    }
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::F32(v) => v.len(),
            Values::U8(v) => v.len(),
            Values::U64(v) => v.len(),
        }
    }
    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Value `i` as `f64`.
    pub fn get_f64(&self, i: usize) -> f64 {
        match self {
            Values::F32(v) => v[i] as f64,
            Values::U8(v) => v[i] as f64,
            Values::U64(v) => v[i] as f64,
        }
    }
    /// Little-endian bytes.
    pub fn le_bytes(&self) -> Vec<u8> {
        match self {
            Values::F32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::U8(v) => v.clone(),
            Values::U64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }
}

/// A named point or cell array: 1 or 3 components.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Name in the file.
    pub name: String,
    /// Components per point (1 or 3).
    pub components: usize,
    /// Values, `components` per point.
    pub values: Values,
}

impl Array {
    /// A scalar `Float32` array.
    pub fn scalar(name: &str, values: Vec<f32>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::F32(values),
        }
    }
    /// A 3-vector `Float32` array.
    pub fn vector(name: &str, values: Vec<[f32; 3]>) -> Self {
        Self {
            name: name.into(),
            components: 3,
            values: Values::F32(values.into_iter().flatten().collect()),
        }
    }
    /// A scalar `UInt8` array.
    pub fn u8(name: &str, values: Vec<u8>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::U8(values),
        }
    }
    /// A scalar `UInt64` array.
    pub fn u64(name: &str, values: Vec<u64>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::U64(values),
        }
    }
}

/// The base64 appended section being built.
struct Appended {
    text: String,
}

impl Appended {
    /// Appends `bytes` as a compressed, encoded block; returns its offset.
    fn push(&mut self, bytes: &[u8]) -> usize {
        let off = self.text.len();
        self.text.push_str(&encode_block(bytes));
        off
    }
}

/// One array's bytes as VTK writes them with zlib compression and base64: the encoded block
/// header, then the encoded compressed blocks.
pub fn encode_block(bytes: &[u8]) -> String {
    // The blocks are independent zlib streams: compressed in parallel, kept in order (the
    // file does not depend on the thread count).
    let blocks: Vec<Vec<u8>> = bytes
        .par_chunks(BLOCK_SIZE)
        .map(|c| {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), COMPRESSION);
            z.write_all(c).expect("writing to a Vec cannot fail");
            z.finish().expect("writing to a Vec cannot fail")
        })
        .collect();
    let mut header = Vec::with_capacity(8 * (3 + blocks.len()));
    header.extend_from_slice(&(blocks.len() as u64).to_le_bytes());
    header.extend_from_slice(&(BLOCK_SIZE as u64).to_le_bytes());
    // The size of the last block, also when it is full: VTK reads 0 and `nu` alike as a full
    // last block, vtkio 0.7 (splashsurf) needs the size (it computes `nu·(nb−1) + np`).
    let last = match bytes.len() % BLOCK_SIZE {
        0 if !bytes.is_empty() => BLOCK_SIZE,
        r => r,
    };
    header.extend_from_slice(&(last as u64).to_le_bytes());
    for b in &blocks {
        header.extend_from_slice(&(b.len() as u64).to_le_bytes());
    }
    let mut out = B64.encode(&header);
    out.push_str(&B64.encode(blocks.concat()));
    out
}

/// Why a data block could not be decoded.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum DecodeError {
    /// The base64 text ends before the block does.
    #[error("truncated appended data at offset {offset}")]
    Truncated {
        /// Offset of the block in the appended text.
        offset: usize,
    },
    /// The text is not base64.
    #[error("bad base64 at offset {offset}: {message}")]
    Base64 {
        /// Offset of the block.
        offset: usize,
        /// The decoder's message.
        message: String,
    },
    /// A zlib stream is damaged or inflates to the wrong size.
    #[error("bad zlib block {block} at offset {offset}")]
    Zlib {
        /// Offset of the array.
        offset: usize,
        /// Block number.
        block: usize,
    },
    /// The header's numbers are impossible.
    #[error("bad block header at offset {offset}")]
    Header {
        /// Offset of the array.
        offset: usize,
    },
}

fn b64_len(bytes: usize) -> usize {
    bytes.div_ceil(3) * 4
}

/// Decodes the array whose block starts at `offset` of the appended base64 text `data`
/// (the inverse of [`encode_block`]; blocks written by VTK itself read the same way).
///
/// # Errors
/// A truncated or damaged block.
pub fn decode_block(data: &[u8], offset: usize) -> Result<Vec<u8>, DecodeError> {
    let trunc = DecodeError::Truncated { offset };
    let dec = |s: &[u8]| {
        B64.decode(s).map_err(|e| DecodeError::Base64 {
            offset,
            message: e.to_string(),
        })
    };
    let u64_at =
        |h: &[u8], i: usize| u64::from_le_bytes(h[8 * i..8 * i + 8].try_into().expect("8"));
    // The first 24 bytes of any header are its first 32 base64 characters (no padding).
    let h0 = dec(data
        .get(offset..offset + b64_len(24))
        .ok_or(trunc.clone())?)?;
    let nb = u64_at(&h0, 0) as usize;
    let nu = u64_at(&h0, 1) as usize;
    let np = u64_at(&h0, 2) as usize;
    if nb > data.len() || nu == 0 || np > nu {
        return Err(DecodeError::Header { offset });
    }
    let hlen = b64_len(8 * (3 + nb));
    let header = dec(data.get(offset..offset + hlen).ok_or(trunc.clone())?)?;
    let sizes: Vec<usize> = (0..nb).map(|i| u64_at(&header, 3 + i) as usize).collect();
    let total: usize = sizes.iter().sum();
    let start = offset + hlen;
    let body = dec(data.get(start..start + b64_len(total)).ok_or(trunc)?)?;
    let mut out = Vec::with_capacity(nb * nu);
    let mut at = 0;
    for (k, &n) in sizes.iter().enumerate() {
        let want = if k + 1 == nb && np > 0 { np } else { nu };
        let zerr = DecodeError::Zlib { offset, block: k };
        let chunk = body.get(at..at + n).ok_or(zerr.clone())?;
        let before = out.len();
        flate2::read::ZlibDecoder::new(chunk)
            .read_to_end(&mut out)
            .map_err(|_| zerr.clone())?;
        if out.len() - before != want {
            return Err(zerr);
        }
        at += n;
    }
    Ok(out)
}

fn field_data(x: &mut String, time: f64) {
    let _ = writeln!(
        x,
        "<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time}</DataArray>\n</FieldData>"
    );
}

const HEAD: &str = "version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"";

/// One `DataArray` element; its data appended, or inline and empty for an empty array (an
/// appended block of zero blocks is valid VTK but makes vtkio 0.7 overflow).
fn data_array_of(
    x: &mut String,
    app: &mut Appended,
    ty: &str,
    name: &str,
    comps: usize,
    bytes: &[u8],
) {
    if bytes.is_empty() {
        let _ = writeln!(
            x,
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\"> </DataArray>"
        );
        return;
    }
    let off = app.push(bytes);
    let _ = writeln!(
        x,
        "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{off}\"/>"
    );
}

fn data_array(x: &mut String, app: &mut Appended, a: &Array) {
    data_array_of(
        x,
        app,
        a.values.vtk_type(),
        &a.name,
        a.components,
        &a.values.le_bytes(),
    );
}

fn finish(x: String, app: Appended) -> Vec<u8> {
    let mut out = x;
    out.push_str("<AppendedData encoding=\"base64\">\n_");
    out.push_str(&app.text);
    out.push_str("\n</AppendedData>\n</VTKFile>\n");
    out.into_bytes()
}

/// A VTK XML unstructured grid of points (one vertex cell each) at simulated time `time` (s).
pub fn vtu_bytes(points: &[[f64; 3]], arrays: &[Array], time: f64) -> Vec<u8> {
    let n = points.len();
    let mut app = Appended {
        text: String::new(),
    };
    let mut x = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" {HEAD}>\n<UnstructuredGrid>\n"
    );
    field_data(&mut x, time);
    let _ = writeln!(x, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    x.push_str("<PointData>\n");
    for a in arrays {
        data_array(&mut x, &mut app, a);
    }
    x.push_str("</PointData>\n<Points>\n");
    let pts: Vec<u8> = points
        .iter()
        .flat_map(|p| p.iter().flat_map(|c| c.to_le_bytes()))
        .collect();
    data_array_of(&mut x, &mut app, "Float64", "Points", 3, &pts);
    x.push_str("</Points>\n<Cells>\n");
    let conn: Vec<u8> = (0..n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let offs: Vec<u8> = (1..=n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let types = vec![1u8; n];
    data_array_of(&mut x, &mut app, "Int64", "connectivity", 1, &conn);
    data_array_of(&mut x, &mut app, "Int64", "offsets", 1, &offs);
    data_array_of(&mut x, &mut app, "UInt8", "types", 1, &types);
    x.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n");
    finish(x, app)
}

/// A VTK XML image (regular grid) with cell arrays at simulated time `time` (s). Cells are
/// ordered with x fastest, then y, then z.
pub fn vti_bytes(
    dims: [usize; 3],
    origin: [f64; 3],
    spacing: f64,
    cell_arrays: &[Array],
    time: f64,
) -> Vec<u8> {
    let mut app = Appended {
        text: String::new(),
    };
    let ext = format!("0 {} 0 {} 0 {}", dims[0], dims[1], dims[2]);
    let mut x = format!("<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" {HEAD}>\n");
    let _ = writeln!(
        x,
        "<ImageData WholeExtent=\"{ext}\" Origin=\"{} {} {}\" Spacing=\"{spacing} {spacing} {spacing}\">",
        origin[0], origin[1], origin[2]
    );
    field_data(&mut x, time);
    let _ = writeln!(x, "<Piece Extent=\"{ext}\">\n<CellData>");
    for a in cell_arrays {
        data_array(&mut x, &mut app, a);
    }
    x.push_str("</CellData>\n</Piece>\n</ImageData>\n");
    finish(x, app)
}

/// A ParaView collection (.pvd) of `(time s, relative file name)`.
pub fn pvd_bytes(entries: &[(f64, String)]) -> Vec<u8> {
    let mut x = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, f) in entries {
        let _ = writeln!(x, "<DataSet timestep=\"{t}\" part=\"0\" file=\"{f}\"/>");
    }
    x.push_str("</Collection>\n</VTKFile>\n");
    x.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_round_trip_at_every_size_class() {
        for n in [
            0,
            1,
            7,
            BLOCK_SIZE - 1,
            BLOCK_SIZE,
            BLOCK_SIZE + 1,
            3 * BLOCK_SIZE + 5,
        ] {
            let bytes: Vec<u8> = (0..n).map(|i| (i * 31 % 251) as u8).collect();
            let text = format!("xyz{}", encode_block(&bytes));
            assert_eq!(decode_block(text.as_bytes(), 3).unwrap(), bytes, "n = {n}");
        }
    }

    #[test]
    fn a_damaged_block_is_refused() {
        let text = encode_block(&[5u8; 1000]);
        let mut t = text.into_bytes();
        let n = t.len();
        t.truncate(n - 8);
        assert!(decode_block(&t, 0).is_err());
    }
}
