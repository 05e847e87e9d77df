//! Checks a LAS/LAZ file's records against its size before the `las` reader sees them.
//!
//! The reader allocates each EVLR's claimed length, so every EVLR must end inside the file.
//! The `laz` decoder trusts the file: a chunk table claiming 2³² chunks makes it reserve 64 GiB,
//! an item list that disagrees with the point record length makes it read out of step. So
//! before decoding: the header's point-data offset and VLR count must fit the file; the LASzip
//! VLR's item list must parse and its item sizes add up to the point record length; the chunk
//! table (found as LASzip finds it) must lie inside the file and hold no more chunks than
//! there are bytes of compressed data, or points (one per chunk at least); and the point
//! records must not exceed [`MAX_RATIO`] times the compressed bytes. A file that passes
//! is decoded in bounded memory (batches of points, at most the checked counts).

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use crate::error::GeomError;

/// The largest ratio of decoded point records to compressed bytes accepted. LASzip reaches 5–10
/// on real scans and a few dozen on constant data; 256 leaves a wide margin and bounds what a
/// small file can make the decoder produce.
pub const MAX_RATIO: u64 = 256;

/// Decoded bytes always accepted, however small the compressed data (1 MiB).
const MIN_BUDGET: u64 = 1 << 20;

/// Bytes of a VLR header.
const VLR_HEADER: u64 = 54;

/// Bytes of an EVLR header.
const EVLR_HEADER: u64 = 60;

/// Checks every EVLR of `path` (LAS or LAZ) lies inside the file, and when it is
/// LASzip-compressed (point format id with bit 7 or 6 set), its LASzip records; uncompressed
/// points are read by batch and need no check.
pub(super) fn check(path: &Path) -> Result<(), GeomError> {
    let bad = |message: String| GeomError::parse(path, format!("LAS: {message}"));
    let file = File::open(path).map_err(|e| GeomError::io(path, e))?;
    let size = file.metadata().map_err(|e| GeomError::io(path, e))?.len();
    let mut r = BufReader::new(file);
    let header = ::las::raw::Header::read_from(&mut r).map_err(|e| bad(e.to_string()))?;
    if let Some(evlr) = header.evlr {
        let mut at = evlr.start_of_first_evlr;
        for k in 0..evlr.number_of_evlrs {
            let mut b = [0u8; EVLR_HEADER as usize];
            r.seek(SeekFrom::Start(at))
                .and_then(|_| r.read_exact(&mut b))
                .map_err(|e| bad(format!("EVLR {k} at byte {at}: {e}")))?;
            let length = u64::from_le_bytes(b[20..28].try_into().expect("8 bytes"));
            at = at
                .saturating_add(EVLR_HEADER)
                .saturating_add(length)
                .min(u64::MAX - 1);
            if at > size {
                return Err(bad(format!(
                    "EVLR {k} claims {length} bytes, past the end of the file ({size} bytes)"
                )));
            }
        }
    }
    if header.point_data_record_format & 0xC0 == 0 {
        return Ok(());
    }
    let bad = |message: String| GeomError::parse(path, format!("LAZ: {message}"));
    let data_start = u64::from(header.offset_to_point_data);
    let vlrs = u64::from(header.number_of_variable_length_records);
    if data_start > size || u64::from(header.header_size) + vlrs * VLR_HEADER > data_start {
        return Err(bad(format!(
            "the header puts {vlrs} VLRs and the points at byte {data_start}, but the file has {size} bytes"
        )));
    }
    r.seek(SeekFrom::Start(header.header_size.into()))
        .map_err(|e| GeomError::io(path, e))?;
    let mut laszip = None;
    for _ in 0..vlrs {
        let vlr = ::las::raw::Vlr::read_from(&mut r, false).map_err(|e| bad(e.to_string()))?;
        let id = vlr.user_id.split(|&b| b == 0).next().unwrap_or_default();
        if id == b"laszip encoded" && vlr.record_id == 22204 {
            laszip = Some(vlr.data);
        }
    }
    let data = laszip.ok_or_else(|| bad("compressed, but there is no LASzip VLR".into()))?;
    let vlr = laz::LazVlr::read_from(&data[..]).map_err(|e| bad(format!("LASzip VLR: {e}")))?;
    let items: u64 = vlr.items().iter().map(|i| u64::from(i.size())).sum();
    if items != u64::from(header.point_data_record_length) {
        return Err(bad(format!(
            "the LASzip items hold {items} bytes per point, the header says {}",
            header.point_data_record_length
        )));
    }
    if vlr.chunk_size() == 0 {
        return Err(bad("the LASzip chunk size is 0".into()));
    }
    // The chunk table's offset: first 8 bytes of the point data, or the file's last 8 when the
    // writer could not go back (LASzip's rule).
    let read_u64 = |r: &mut BufReader<File>, at: u64| -> Result<u64, GeomError> {
        let mut b = [0u8; 8];
        r.seek(SeekFrom::Start(at))
            .and_then(|_| r.read_exact(&mut b))
            .map_err(|e| bad(format!("reading byte {at}: {e}")))?;
        Ok(u64::from_le_bytes(b))
    };
    let mut table = read_u64(&mut r, data_start)?;
    if table <= data_start && size >= 8 {
        table = read_u64(&mut r, size - 8)?;
    }
    if table <= data_start || table.saturating_add(8) > size {
        return Err(bad(format!(
            "the chunk table offset {table} lies outside the compressed data (bytes {data_start}..{size})"
        )));
    }
    let chunks = read_u64(&mut r, table)? >> 32;
    let compressed = table - data_start - 8;
    let points = if header.number_of_point_records > 0 {
        u64::from(header.number_of_point_records)
    } else {
        header.large_file.map_or(0, |l| l.number_of_point_records)
    };
    if chunks > compressed.max(1) || chunks > points.max(1) {
        return Err(bad(format!(
            "the chunk table claims {chunks} chunks for {points} points in {compressed} bytes"
        )));
    }
    let decoded = points.saturating_mul(u64::from(header.point_data_record_length));
    if decoded > compressed.saturating_mul(MAX_RATIO).max(MIN_BUDGET) {
        return Err(bad(format!(
            "the header claims {points} points of {} bytes, more than {compressed} compressed bytes can hold",
            header.point_data_record_length
        )));
    }
    Ok(())
}
