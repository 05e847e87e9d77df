//! The eight PLY scalar types as one trait, so decoders and encoders are written once and
//! monomorphised per type and byte order.

use std::fmt::Debug;
use std::str::FromStr;

use crate::cloud::{PropertyValues, Scalar};

/// A PLY scalar type: its byte size, (de)coding in either byte order, ASCII parsing and printing,
/// and the [`PropertyValues`] variant that holds it.
pub(crate) trait Num: Copy + Debug + FromStr + 'static {
    /// Size in bytes.
    const SIZE: usize;
    /// Decodes from exactly `SIZE` bytes, big-endian when `BE`.
    fn read<const BE: bool>(bytes: &[u8]) -> Self;
    /// Encodes into exactly `SIZE` bytes, big-endian when `BE`.
    fn write<const BE: bool>(self, out: &mut [u8]);
    /// Widens to `f64` (exact for every PLY type).
    fn to_f64(self) -> f64;
    /// Narrows from `f64` with Rust's `as` semantics (round to nearest for `f32`, saturate and
    /// truncate for integers).
    fn from_f64(value: f64) -> Self;
    /// Wraps a column of values.
    fn wrap(values: Vec<Self>) -> PropertyValues;
    /// The column, if `values` holds this type.
    fn unwrap(values: &PropertyValues) -> Option<&[Self]>;
}

macro_rules! impl_num {
    ($t:ty, $scalar:ident) => {
        impl Num for $t {
            const SIZE: usize = std::mem::size_of::<$t>();
            #[inline(always)]
            fn read<const BE: bool>(bytes: &[u8]) -> Self {
                let array: [u8; std::mem::size_of::<$t>()] =
                    bytes.try_into().expect("caller passes exactly SIZE bytes");
                if BE {
                    <$t>::from_be_bytes(array)
                } else {
                    <$t>::from_le_bytes(array)
                }
            }
            #[inline(always)]
            fn write<const BE: bool>(self, out: &mut [u8]) {
                out.copy_from_slice(&if BE {
                    self.to_be_bytes()
                } else {
                    self.to_le_bytes()
                });
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn from_f64(value: f64) -> Self {
                value as $t
            }
            fn wrap(values: Vec<Self>) -> PropertyValues {
                PropertyValues::$scalar(values)
            }
            fn unwrap(values: &PropertyValues) -> Option<&[Self]> {
                match values {
                    PropertyValues::$scalar(v) => Some(v),
                    _ => None,
                }
            }
        }
    };
}

impl_num!(i8, I8);
impl_num!(u8, U8);
impl_num!(i16, I16);
impl_num!(u16, U16);
impl_num!(i32, I32);
impl_num!(u32, U32);
impl_num!(f32, F32);
impl_num!(f64, F64);

/// Runs `$body` with the type alias `$T` bound to the Rust type of the runtime [`Scalar`] `$s`.
macro_rules! with_num {
    ($s:expr, $T:ident => $body:expr) => {
        match $s {
            $crate::cloud::Scalar::I8 => {
                type $T = i8;
                $body
            }
            $crate::cloud::Scalar::U8 => {
                type $T = u8;
                $body
            }
            $crate::cloud::Scalar::I16 => {
                type $T = i16;
                $body
            }
            $crate::cloud::Scalar::U16 => {
                type $T = u16;
                $body
            }
            $crate::cloud::Scalar::I32 => {
                type $T = i32;
                $body
            }
            $crate::cloud::Scalar::U32 => {
                type $T = u32;
                $body
            }
            $crate::cloud::Scalar::F32 => {
                type $T = f32;
                $body
            }
            $crate::cloud::Scalar::F64 => {
                type $T = f64;
                $body
            }
        }
    };
}
pub(crate) use with_num;

/// Byte size of a runtime scalar type.
pub(crate) fn size_of(s: Scalar) -> usize {
    with_num!(s, T => T::SIZE)
}

/// Decodes one value of runtime type `s` from `bytes` (exactly its size), widened to `f64`.
pub(crate) fn read_f64(s: Scalar, bytes: &[u8], big: bool) -> f64 {
    if big {
        with_num!(s, T => T::read::<true>(bytes).to_f64())
    } else {
        with_num!(s, T => T::read::<false>(bytes).to_f64())
    }
}

/// The PLY keyword for a scalar type (the original names, which every reader knows).
pub(crate) fn ply_name(s: Scalar) -> &'static str {
    match s {
        Scalar::I8 => "char",
        Scalar::U8 => "uchar",
        Scalar::I16 => "short",
        Scalar::U16 => "ushort",
        Scalar::I32 => "int",
        Scalar::U32 => "uint",
        Scalar::F32 => "float",
        Scalar::F64 => "double",
    }
}

/// The scalar type named by a PLY keyword, original (`uchar`) or sized alias (`uint8`).
pub(crate) fn parse_ply_name(name: &str) -> Option<Scalar> {
    Some(match name {
        "char" | "int8" => Scalar::I8,
        "uchar" | "uint8" => Scalar::U8,
        "short" | "int16" => Scalar::I16,
        "ushort" | "uint16" => Scalar::U16,
        "int" | "int32" => Scalar::I32,
        "uint" | "uint32" => Scalar::U32,
        "float" | "float32" => Scalar::F32,
        "double" | "float64" => Scalar::F64,
        _ => return None,
    })
}

/// The eight scalar types, for tests that cover each.
#[cfg(test)]
pub(crate) const SCALARS: [Scalar; 8] = [
    Scalar::I8,
    Scalar::U8,
    Scalar::I16,
    Scalar::U16,
    Scalar::I32,
    Scalar::U32,
    Scalar::F32,
    Scalar::F64,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_byte_orders_round_trip() {
        let mut buf = [0u8; 4];
        1.5f32.write::<true>(&mut buf);
        assert_eq!(buf, [0x3f, 0xc0, 0, 0]);
        assert_eq!(f32::read::<true>(&buf), 1.5);
        (-2i16).write::<false>(&mut buf[..2]);
        assert_eq!(&buf[..2], &[0xfe, 0xff]);
        assert_eq!(i16::read::<false>(&buf[..2]), -2);
    }

    #[test]
    fn names_and_aliases() {
        for s in SCALARS {
            assert_eq!(parse_ply_name(ply_name(s)), Some(s));
        }
        assert_eq!(parse_ply_name("float32"), Some(Scalar::F32));
        assert_eq!(parse_ply_name("uint8"), Some(Scalar::U8));
        assert_eq!(parse_ply_name("int64"), None);
        assert_eq!(size_of(Scalar::F64), 8);
    }
}
