//! LAS extra bytes: the per-point bytes after the standard fields, described by the "extra
//! bytes" VLR (user `LASF_Spec`, record 4; 192 bytes per dimension, LAS 1.4 R15 §2.5.2).
//!
//! Each described dimension becomes a property with its stored (raw) value: `scale` and `offset`
//! stay in the kept descriptor, so a LAS → LAS write reproduces the bytes. 64-bit integers are
//! held as `f64` (exact below 2⁵³); the deprecated 2- and 3-element types and undocumented
//! bytes (type 0) give one property per element, `NAME[k]`; bytes no descriptor covers become
//! `extra_byte_K` (`u8`). Written anew (no kept descriptor fits), each property gets a
//! descriptor of its own type.

use ::las::Vlr;

use crate::cloud::{Property, Scalar};

/// The user id of the extra bytes VLR.
const USER_ID: &str = "LASF_Spec";
/// The record id of the extra bytes VLR.
const RECORD_ID: u16 = 4;
/// Bytes per descriptor.
const DESCRIPTOR: usize = 192;

/// How one extra-bytes value is stored.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stored {
    /// One of the LAS scalar types 1–10.
    Int { bytes: usize, signed: bool },
    /// `f32` or `f64`.
    Float { bytes: usize },
}

/// One value per point in the extra bytes: the property it becomes and where it is stored.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Slot {
    /// The property's name.
    pub name: String,
    /// The property's type.
    pub scalar: Scalar,
    stored: Stored,
    offset: usize,
}

/// The extra bytes of a point format: its slots, total size and the VLR describing them.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Layout {
    /// The values, in byte order.
    pub slots: Vec<Slot>,
    /// Bytes per point.
    pub size: usize,
    /// The extra bytes VLR, if the layout has one.
    pub vlr: Option<Vlr>,
}

/// True for the extra bytes VLR.
pub(super) fn is_extra_bytes_vlr(vlr: &Vlr) -> bool {
    vlr.user_id == USER_ID && vlr.record_id == RECORD_ID
}

/// The stored form and property type of LAS data type `t` (1–10).
fn stored(t: u8) -> Option<(Stored, Scalar)> {
    use Scalar::*;
    let int = |bytes, signed| Stored::Int { bytes, signed };
    Some(match t {
        1 => (int(1, false), U8),
        2 => (int(1, true), I8),
        3 => (int(2, false), U16),
        4 => (int(2, true), I16),
        5 => (int(4, false), U32),
        6 => (int(4, true), I32),
        7 => (int(8, false), F64),
        8 => (int(8, true), F64),
        9 => (Stored::Float { bytes: 4 }, F32),
        10 => (Stored::Float { bytes: 8 }, F64),
        _ => return None,
    })
}

/// The LAS data type (1–10) that stores a property of type `scalar`.
fn data_type(scalar: Scalar) -> u8 {
    match scalar {
        Scalar::U8 => 1,
        Scalar::I8 => 2,
        Scalar::U16 => 3,
        Scalar::I16 => 4,
        Scalar::U32 => 5,
        Scalar::I32 => 6,
        Scalar::F32 => 9,
        Scalar::F64 => 10,
    }
}

impl Stored {
    fn bytes(self) -> usize {
        match self {
            Stored::Int { bytes, .. } | Stored::Float { bytes } => bytes,
        }
    }
}

/// The name in a descriptor's 32-byte field (up to the first NUL).
fn name_of(field: &[u8]) -> String {
    let end = field.iter().position(|&b| b == 0).unwrap_or(field.len());
    String::from_utf8_lossy(&field[..end]).into_owned()
}

impl Layout {
    /// The layout of `extra` bytes per point described by `vlrs` (the descriptors that fit in
    /// `extra`; bytes beyond them are `extra_byte_K`).
    pub fn read(vlrs: &[Vlr], extra: usize) -> Layout {
        let vlr = vlrs.iter().find(|v| is_extra_bytes_vlr(v)).cloned();
        let mut slots = Vec::new();
        let mut offset = 0;
        let descriptors = vlr.as_ref().map_or(&[][..], |v| &v.data[..]);
        'descriptors: for d in descriptors.chunks_exact(DESCRIPTOR) {
            let (t, options, name) = (d[2], d[3], name_of(&d[4..36]));
            let elements: Vec<(Stored, Scalar)> = match t {
                0 => vec![
                    (
                        Stored::Int {
                            bytes: 1,
                            signed: false
                        },
                        Scalar::U8
                    );
                    options as usize
                ],
                1..=10 => vec![stored(t).expect("1..=10")],
                11..=30 => {
                    let base = stored((t - 11) % 10 + 1).expect("1..=10");
                    vec![base; if t <= 20 { 2 } else { 3 }]
                }
                _ => break,
            };
            let total: usize = elements.iter().map(|(s, _)| s.bytes()).sum();
            if offset + total > extra {
                break 'descriptors;
            }
            let single = elements.len() == 1;
            for (k, (stored, scalar)) in elements.into_iter().enumerate() {
                slots.push(Slot {
                    name: if single {
                        name.clone()
                    } else {
                        format!("{name}[{k}]")
                    },
                    scalar,
                    stored,
                    offset,
                });
                offset += stored.bytes();
            }
        }
        for k in offset..extra {
            slots.push(Slot {
                name: format!("extra_byte_{k}"),
                scalar: Scalar::U8,
                stored: Stored::Int {
                    bytes: 1,
                    signed: false,
                },
                offset: k,
            });
        }
        Layout {
            slots,
            size: extra,
            vlr: vlr.filter(|_| offset > 0),
        }
    }

    /// A new layout storing `properties` in order, one descriptor each, named as they are
    /// (names longer than 32 bytes are the caller's to drop).
    pub fn new(properties: &[&Property]) -> Layout {
        let mut slots = Vec::new();
        let mut data = Vec::new();
        let mut offset = 0;
        for p in properties {
            let scalar = p.values.scalar();
            let t = data_type(scalar);
            let (stored, _) = stored(t).expect("data_type gives 1..=10");
            let mut d = [0u8; DESCRIPTOR];
            d[2] = t;
            d[4..4 + p.name.len()].copy_from_slice(p.name.as_bytes());
            data.extend_from_slice(&d);
            slots.push(Slot {
                name: p.name.clone(),
                scalar,
                stored,
                offset,
            });
            offset += stored.bytes();
        }
        Layout {
            slots,
            size: offset,
            vlr: (!data.is_empty()).then(|| Vlr {
                user_id: USER_ID.into(),
                record_id: RECORD_ID,
                description: "extra bytes".into(),
                data,
            }),
        }
    }

    /// True when this layout stores exactly `properties`, in order, with their types.
    pub fn stores(&self, properties: &[&Property]) -> bool {
        self.slots.len() == properties.len()
            && self
                .slots
                .iter()
                .zip(properties)
                .all(|(s, p)| s.name == p.name && s.scalar == p.values.scalar())
    }
}

impl Slot {
    /// The value in a point's extra bytes, widened to `f64`.
    pub fn get(&self, bytes: &[u8]) -> f64 {
        let b = &bytes[self.offset..self.offset + self.stored.bytes()];
        let mut le = [0u8; 8];
        le[..b.len()].copy_from_slice(b);
        match self.stored {
            Stored::Float { bytes: 4 } => f32::from_le_bytes(le[..4].try_into().expect("4")).into(),
            Stored::Float { .. } => f64::from_le_bytes(le),
            Stored::Int { bytes, signed } => {
                let u = u64::from_le_bytes(le);
                if signed {
                    let shift = 64 - 8 * bytes as u32;
                    (((u << shift) as i64) >> shift) as f64
                } else {
                    u as f64
                }
            }
        }
    }

    /// Writes `v` (a value of the slot's property type) into a point's extra bytes.
    pub fn put(&self, bytes: &mut [u8], v: f64) {
        let n = self.stored.bytes();
        let le = match self.stored {
            Stored::Float { bytes: 4 } => (v as f32).to_le_bytes().to_vec(),
            Stored::Float { .. } => v.to_le_bytes().to_vec(),
            Stored::Int { signed: true, .. } => (v as i64).to_le_bytes()[..n].to_vec(),
            Stored::Int { .. } => (v as u64).to_le_bytes()[..n].to_vec(),
        };
        bytes[self.offset..self.offset + n].copy_from_slice(&le);
    }
}
