//! The standard point fields of LAS point formats 0–10 as named per-point properties, decoded
//! from and encoded to the raw record (`las::raw::Point`) bit for bit.
//!
//! Names follow laspy's. Formats 0–5 pack `return_number`, `number_of_returns` (3 bits each),
//! `scan_direction_flag`, `edge_of_flight_line` into one byte and `classification` (5 bits),
//! `synthetic`, `key_point`, `withheld` into another; formats 6–10 use 4-bit return numbers, a
//! byte of flags (`synthetic`, `key_point`, `withheld`, `overlap`, `scanner_channel` (2 bits),
//! `scan_direction_flag`, `edge_of_flight_line`) and a whole byte of `classification`. The scan
//! angle is `scan_angle_rank` (`i8`, degrees) in 0–5 and `scan_angle` (`i16`, 0.006° units, as
//! stored) in 6–10. The wave packet's 64-bit byte offset is held as `f64` (exact below 2⁵³).

use ::las::point::Format;
use ::las::raw::point::{Flags, ScanAngle, Waveform};
use ::las::{Color, raw};

use crate::cloud::{Property, PropertyValues, Scalar};

/// The standard fields of `format` (besides X, Y, Z), in record order, with their scalar types.
pub(super) fn fields(format: &Format) -> Vec<(&'static str, Scalar)> {
    use Scalar::*;
    let mut f = vec![
        ("intensity", U16),
        ("return_number", U8),
        ("number_of_returns", U8),
        ("scan_direction_flag", U8),
        ("edge_of_flight_line", U8),
        ("classification", U8),
        ("synthetic", U8),
        ("key_point", U8),
        ("withheld", U8),
    ];
    if format.is_extended {
        f.extend([
            ("overlap", U8),
            ("scanner_channel", U8),
            ("scan_angle", I16),
        ]);
    } else {
        f.push(("scan_angle_rank", I8));
    }
    f.extend([("user_data", U8), ("point_source_id", U16)]);
    if format.has_gps_time {
        f.push(("gps_time", F64));
    }
    if format.has_color {
        f.extend([("red", U16), ("green", U16), ("blue", U16)]);
    }
    if format.has_nir {
        f.push(("nir", U16));
    }
    if format.has_waveform {
        f.extend([
            ("wavepacket_index", U8),
            ("wavepacket_offset", F64),
            ("wavepacket_size", U32),
            ("return_point_wave_location", F32),
            ("x_t", F32),
            ("y_t", F32),
            ("z_t", F32),
        ]);
    }
    f
}

/// Field `name` of a raw point, widened to `f64` (exact for every field).
pub(super) fn get(p: &raw::Point, name: &str) -> f64 {
    let bit = |byte: u8, shift: u8, mask: u8| f64::from((byte >> shift) & mask);
    let wave = p.waveform.unwrap_or_default();
    let colour = p.color.unwrap_or_default();
    match (name, p.flags) {
        ("intensity", _) => p.intensity.into(),
        ("return_number", Flags::TwoByte(a, _)) => bit(a, 0, 7),
        ("number_of_returns", Flags::TwoByte(a, _)) => bit(a, 3, 7),
        ("scan_direction_flag", Flags::TwoByte(a, _)) => bit(a, 6, 1),
        ("edge_of_flight_line", Flags::TwoByte(a, _)) => bit(a, 7, 1),
        ("classification", Flags::TwoByte(_, b)) => bit(b, 0, 31),
        ("synthetic", Flags::TwoByte(_, b)) => bit(b, 5, 1),
        ("key_point", Flags::TwoByte(_, b)) => bit(b, 6, 1),
        ("withheld", Flags::TwoByte(_, b)) => bit(b, 7, 1),
        ("return_number", Flags::ThreeByte(a, _, _)) => bit(a, 0, 15),
        ("number_of_returns", Flags::ThreeByte(a, _, _)) => bit(a, 4, 15),
        ("synthetic", Flags::ThreeByte(_, b, _)) => bit(b, 0, 1),
        ("key_point", Flags::ThreeByte(_, b, _)) => bit(b, 1, 1),
        ("withheld", Flags::ThreeByte(_, b, _)) => bit(b, 2, 1),
        ("overlap", Flags::ThreeByte(_, b, _)) => bit(b, 3, 1),
        ("scanner_channel", Flags::ThreeByte(_, b, _)) => bit(b, 4, 3),
        ("scan_direction_flag", Flags::ThreeByte(_, b, _)) => bit(b, 6, 1),
        ("edge_of_flight_line", Flags::ThreeByte(_, b, _)) => bit(b, 7, 1),
        ("classification", Flags::ThreeByte(_, _, c)) => c.into(),
        ("scan_angle_rank" | "scan_angle", _) => match p.scan_angle {
            ScanAngle::Rank(r) => r.into(),
            ScanAngle::Scaled(s) => s.into(),
        },
        ("user_data", _) => p.user_data.into(),
        ("point_source_id", _) => p.point_source_id.into(),
        ("gps_time", _) => p.gps_time.unwrap_or(0.0),
        ("red", _) => colour.red.into(),
        ("green", _) => colour.green.into(),
        ("blue", _) => colour.blue.into(),
        ("nir", _) => p.nir.unwrap_or(0).into(),
        ("wavepacket_index", _) => wave.wave_packet_descriptor_index.into(),
        ("wavepacket_offset", _) => wave.byte_offset_to_waveform_data as f64,
        ("wavepacket_size", _) => wave.waveform_packet_size_in_bytes.into(),
        ("return_point_wave_location", _) => wave.return_point_waveform_location.into(),
        ("x_t", _) => wave.x_t.into(),
        ("y_t", _) => wave.y_t.into(),
        ("z_t", _) => wave.z_t.into(),
        _ => 0.0,
    }
}

/// The value range each integer field allows in `format` (bit widths of the packed fields).
pub(super) fn range(name: &str, format: &Format) -> (f64, f64) {
    let ext = format.is_extended;
    match name {
        "return_number" | "number_of_returns" => (0.0, if ext { 15.0 } else { 7.0 }),
        "classification" => (0.0, if ext { 255.0 } else { 31.0 }),
        "scanner_channel" => (0.0, 3.0),
        "scan_direction_flag"
        | "edge_of_flight_line"
        | "synthetic"
        | "key_point"
        | "withheld"
        | "overlap" => (0.0, 1.0),
        "scan_angle_rank" => (-128.0, 127.0),
        "scan_angle" => (-32768.0, 32767.0),
        "user_data" | "wavepacket_index" => (0.0, 255.0),
        "wavepacket_offset" => (0.0, 2f64.powi(53)),
        "wavepacket_size" => (0.0, u32::MAX as f64),
        "intensity" | "point_source_id" | "red" | "green" | "blue" | "nir" => (0.0, 65535.0),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// A raw point of `format` whose standard fields are `value(name)` (already range-checked:
/// integers in [`range`]); X, Y, Z and extra bytes are left for the caller.
pub(super) fn encode(format: &Format, value: impl Fn(&str) -> f64) -> raw::Point {
    let u = |name: &str| value(name) as u8;
    let u16_ = |name: &str| value(name) as u16;
    let flags = if format.is_extended {
        Flags::ThreeByte(
            u("return_number") | u("number_of_returns") << 4,
            u("synthetic")
                | u("key_point") << 1
                | u("withheld") << 2
                | u("overlap") << 3
                | u("scanner_channel") << 4
                | u("scan_direction_flag") << 6
                | u("edge_of_flight_line") << 7,
            u("classification"),
        )
    } else {
        Flags::TwoByte(
            u("return_number")
                | u("number_of_returns") << 3
                | u("scan_direction_flag") << 6
                | u("edge_of_flight_line") << 7,
            u("classification") | u("synthetic") << 5 | u("key_point") << 6 | u("withheld") << 7,
        )
    };
    raw::Point {
        intensity: u16_("intensity"),
        flags,
        scan_angle: if format.is_extended {
            ScanAngle::Scaled(value("scan_angle") as i16)
        } else {
            ScanAngle::Rank(value("scan_angle_rank") as i8)
        },
        user_data: u("user_data"),
        point_source_id: u16_("point_source_id"),
        gps_time: format.has_gps_time.then(|| value("gps_time")),
        color: format
            .has_color
            .then(|| Color::new(u16_("red"), u16_("green"), u16_("blue"))),
        nir: format.has_nir.then(|| u16_("nir")),
        waveform: format.has_waveform.then(|| Waveform {
            wave_packet_descriptor_index: u("wavepacket_index"),
            byte_offset_to_waveform_data: value("wavepacket_offset") as u64,
            waveform_packet_size_in_bytes: value("wavepacket_size") as u32,
            return_point_waveform_location: value("return_point_wave_location") as f32,
            x_t: value("x_t") as f32,
            y_t: value("y_t") as f32,
            z_t: value("z_t") as f32,
        }),
        ..Default::default()
    }
}

/// An empty property of `scalar` type named `name`, with room for `n` values.
pub(super) fn empty(name: &str, scalar: Scalar, n: usize) -> Property {
    let values = match scalar {
        Scalar::I8 => PropertyValues::I8(Vec::with_capacity(n)),
        Scalar::U8 => PropertyValues::U8(Vec::with_capacity(n)),
        Scalar::I16 => PropertyValues::I16(Vec::with_capacity(n)),
        Scalar::U16 => PropertyValues::U16(Vec::with_capacity(n)),
        Scalar::I32 => PropertyValues::I32(Vec::with_capacity(n)),
        Scalar::U32 => PropertyValues::U32(Vec::with_capacity(n)),
        Scalar::F32 => PropertyValues::F32(Vec::with_capacity(n)),
        Scalar::F64 => PropertyValues::F64(Vec::with_capacity(n)),
    };
    Property {
        name: name.into(),
        values,
    }
}

/// Appends `v` (a value of the property's type, widened to `f64`) to `values`.
pub(super) fn push(values: &mut PropertyValues, v: f64) {
    match values {
        PropertyValues::I8(x) => x.push(v as i8),
        PropertyValues::U8(x) => x.push(v as u8),
        PropertyValues::I16(x) => x.push(v as i16),
        PropertyValues::U16(x) => x.push(v as u16),
        PropertyValues::I32(x) => x.push(v as i32),
        PropertyValues::U32(x) => x.push(v as u32),
        PropertyValues::F32(x) => x.push(v as f32),
        PropertyValues::F64(x) => x.push(v),
    }
}
