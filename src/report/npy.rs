//! Minimal writer for NumPy `.npy` files (format version 1.0, C order).

use super::{io_err, ReportError};
use std::io::Write;
use std::path::Path;

/// Element types we write.
pub trait NpyElem: Copy {
    const DESCR: &'static str;
    fn write_le(self, out: &mut Vec<u8>);
}

impl NpyElem for f32 {
    const DESCR: &'static str = "<f4";
    fn write_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl NpyElem for u8 {
    const DESCR: &'static str = "|u1";
    fn write_le(self, out: &mut Vec<u8>) {
        out.push(self);
    }
}

/// Encode a 2D array of `rows × cols` (row-major) as `.npy` bytes.
pub fn encode<T: NpyElem>(data: &[T], rows: usize, cols: usize) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': ({rows}, {cols}), }}",
        T::DESCR
    );
    // magic(6) + version(2) + header_len(2) + header + '\n' is a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + data.len() * 4);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for &v in data {
        v.write_le(&mut out);
    }
    out
}

/// Write a 2D array to `path`.
pub fn write<T: NpyElem>(
    path: &Path,
    data: &[T],
    rows: usize,
    cols: usize,
) -> Result<(), ReportError> {
    let bytes = encode(data, rows, cols);
    let mut f = std::fs::File::create(path).map_err(io_err(path))?;
    f.write_all(&bytes).map_err(io_err(path))
}
