//! Deformation edits without a target file: control points moved by vectors, twist angles added,
//! the directrix stretched along its length (`ffdkit deform --move I:dx,dy,dz --twist I:radians
//! --scale-length F`).
//!
//! The edits apply to base parameters `(q_i, α_i)` — a target's, or the rest surface's — in this
//! order:
//!
//! ```text
//! q_i ← q_0 + F (q_i − q_0)        --scale-length F (about the first control point)
//! q_I ← q_I + δ                    --move I:δx,δy,δz (repeats add up)
//! α_I ← α_I + a                    --twist I:a (repeats add up; the rest's α are 0)
//! ```
//!
//! The stretch is a similarity about `q_0` (the directrix's start point, the directrix being
//! clamped), so by affine invariance every directrix point maps as
//! `d̂(β) = q_0 + F (d(β) − q_0)`: every chord of the discrete polyline scales by `F` and the
//! length of Eq. 14 becomes exactly `F ξ`; the shape (its bend) is kept, scaled. With the default
//! anisotropy this stretch is an `m = F − 1` of Eq. 11 and widens the section too, unless the
//! section is kept ([`crate::ruled::RuledSurface::keeping_section`]).

use std::str::FromStr;

use ffdkit_geom::Vec3;

use crate::deform::Params;
use crate::error::RsffdError;
use crate::ranges::{self, OutOfRange, RealRange};

/// One `--move I:dx,dy,dz`: control point `index` moved by `by` (the cloud's units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// Control point index `I`, from 0.
    pub index: usize,
    /// The displacement `δ`.
    pub by: Vec3,
}

/// One `--twist I:radians`: `angle` added to the twist of control point `index`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Twist {
    /// Control point index `I`, from 0.
    pub index: usize,
    /// The angle `a`, radians.
    pub angle: f64,
}

/// `text` split as `INDEX:VALUE`, the index a whole number (checked against the surface later).
fn split_index<'a>(
    key: &'static str,
    text: &'a str,
    syntax: &str,
) -> Result<(usize, &'a str), OutOfRange> {
    let malformed = || OutOfRange {
        key,
        value: text.to_string(),
        expected: syntax.to_string(),
    };
    let (index, value) = text.split_once(':').ok_or_else(malformed)?;
    let index = index.trim().parse::<usize>().map_err(|_| malformed())?;
    Ok((index, value))
}

/// `value` checked by `range` but reported under the whole `text` and `syntax`.
fn number(range: &RealRange, value: &str, text: &str, syntax: &str) -> Result<f64, OutOfRange> {
    range.parse(value).map_err(|_| OutOfRange {
        key: range.key,
        value: text.to_string(),
        expected: syntax.to_string(),
    })
}

impl Move {
    /// The accepted form, in words.
    pub fn syntax() -> String {
        format!(
            "I:DX,DY,DZ with I a control point index and each D {}",
            ranges::MOVE.expected()
        )
    }
}

impl FromStr for Move {
    type Err = OutOfRange;

    /// Parses `I:dx,dy,dz` (each component within [`ranges::MOVE`]).
    fn from_str(text: &str) -> Result<Move, OutOfRange> {
        let syntax = Move::syntax();
        let (index, rest) = split_index(ranges::MOVE.key, text, &syntax)?;
        let parts: Vec<&str> = rest.split(',').collect();
        let [x, y, z] = parts.as_slice() else {
            return Err(OutOfRange {
                key: ranges::MOVE.key,
                value: text.to_string(),
                expected: syntax,
            });
        };
        let c = |v: &str| number(&ranges::MOVE, v, text, &syntax);
        Ok(Move {
            index,
            by: Vec3::new(c(x)?, c(y)?, c(z)?),
        })
    }
}

impl Twist {
    /// The accepted form, in words.
    pub fn syntax() -> String {
        format!(
            "I:RADIANS with I a control point index and RADIANS {}",
            ranges::TWIST.expected()
        )
    }
}

impl FromStr for Twist {
    type Err = OutOfRange;

    /// Parses `I:radians` (the angle within [`ranges::TWIST`]).
    fn from_str(text: &str) -> Result<Twist, OutOfRange> {
        let syntax = Twist::syntax();
        let (index, value) = split_index(ranges::TWIST.key, text, &syntax)?;
        Ok(Twist {
            index,
            angle: number(&ranges::TWIST, value, text, &syntax)?,
        })
    }
}

/// The edits of one `deform` run, applied by [`Edits::apply`] in the order of the module
/// documentation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Edits {
    /// Length factor `F` (within [`ranges::SCALE_LENGTH`]), if any.
    pub scale_length: Option<f64>,
    /// Control point moves.
    pub moves: Vec<Move>,
    /// Twist increments.
    pub twists: Vec<Twist>,
}

impl Edits {
    /// Whether there is nothing to apply.
    pub fn is_empty(&self) -> bool {
        self.scale_length.is_none() && self.moves.is_empty() && self.twists.is_empty()
    }

    /// `base` with the edits applied. The result is not validated (a sum of twists may leave
    /// `[−π, π]`): the deformation does that.
    ///
    /// # Errors
    /// [`RsffdError::OutOfRange`] for a control point index past the base's, or a length factor
    /// outside [`ranges::SCALE_LENGTH`].
    pub fn apply(&self, base: &Params) -> Result<Params, RsffdError> {
        let mut out = base.clone();
        let n = out.control_points.len();
        if let Some(f) = self.scale_length {
            ranges::SCALE_LENGTH.check(f)?;
            if let Some(&origin) = out.control_points.first() {
                for q in &mut out.control_points {
                    *q = origin + (*q - origin) * f;
                }
            }
        }
        for m in &self.moves {
            ranges::control_point_index("move index", n).check(m.index)?;
            out.control_points[m.index] += m.by;
        }
        for t in &self.twists {
            ranges::control_point_index("twist index", n).check(t.index)?;
            out.twist[t.index] += t.angle;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deform::DeformedModel;
    use crate::ruled::RuledOptions;
    use crate::ruled::fixtures::bent_timber;
    use approx::assert_relative_eq;

    #[test]
    fn moves_and_twists_parse_and_bad_ones_name_the_form() {
        assert_eq!(
            "2:0.1,-0.15,3e-2".parse::<Move>(),
            Ok(Move {
                index: 2,
                by: Vec3::new(0.1, -0.15, 0.03)
            })
        );
        assert_eq!(
            " 0 : -0.5".parse::<Twist>(),
            Ok(Twist {
                index: 0,
                angle: -0.5
            })
        );
        for bad in [
            "1:0,0",
            "1:0,0,0,0",
            "x:0,0,0",
            "-1:0,0,0",
            "1;0,0,0",
            "1:nan,0,0",
            "1:0,inf,0",
            "1:0,0,2e6",
            "1:0,,0",
        ] {
            let e = bad.parse::<Move>().unwrap_err();
            assert_eq!(e.key, "move", "{bad}");
            assert_eq!(e.value, bad);
            assert!(e.expected.contains("[-1000000, 1000000]"), "{}", e.expected);
        }
        for bad in ["1", "1:", "1:3.2", "1:-4", "1:nan", "a:0.1"] {
            let e = bad.parse::<Twist>().unwrap_err().to_string();
            assert!(
                e.starts_with(&format!(
                    "twist = {bad} is out of range: expected I:RADIANS"
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn edits_add_to_the_base_in_order() {
        let r = bent_timber(RuledOptions::default());
        let mut base = r.rest_params();
        base.twist[1] = 0.25;
        let edits = Edits {
            scale_length: Some(2.0),
            moves: vec![
                Move {
                    index: 1,
                    by: Vec3::new(0.0, 0.1, 0.0),
                },
                Move {
                    index: 1,
                    by: Vec3::new(0.0, 0.0, -0.2),
                },
            ],
            twists: vec![Twist {
                index: 1,
                angle: 0.5,
            }],
        };
        let p = edits.apply(&base).unwrap();
        // (2, 0.6, 0) doubled about (0, 0, 0), then moved.
        assert_eq!(p.control_points[1], Vec3::new(4.0, 1.3, -0.2));
        assert_eq!(p.control_points[3], Vec3::new(12.0, 0.0, 0.0));
        assert_eq!(p.twist, vec![0.0, 0.75, 0.0, 0.0]);
        assert_eq!(Edits::default().apply(&base).unwrap(), base);
        assert!(Edits::default().is_empty() && !edits.is_empty());
    }

    #[test]
    fn scale_length_multiplies_the_length_exactly() {
        // The oracle: the deformed length over the discrete points against F times the rest one,
        // and the directrix itself scaled about its start point.
        let r = bent_timber(RuledOptions::default());
        for f in [0.5, 0.97, 1.03, 4.0] {
            let edits = Edits {
                scale_length: Some(f),
                ..Edits::default()
            };
            let model = DeformedModel::new(&r, &edits.apply(&r.rest_params()).unwrap()).unwrap();
            assert_relative_eq!(model.length(), f * r.length(), max_relative = 1e-14);
            let start = r.directrix().eval(0.0);
            for beta in [0.0, 0.31, 0.8, 1.0] {
                let expected = start + (r.directrix().eval(beta) - start) * f;
                assert!((model.directrix().eval(beta) - expected).norm() < 1e-13);
            }
        }
    }

    #[test]
    fn indices_and_factors_out_of_range_name_the_range() {
        let r = bent_timber(RuledOptions::default());
        let base = r.rest_params();
        let e = Edits {
            moves: vec!["4:0,0,0".parse().unwrap()],
            ..Edits::default()
        };
        assert_eq!(
            e.apply(&base).unwrap_err().to_string(),
            "move index = 4 is out of range: expected an integer in [0, 3]"
        );
        let e = Edits {
            twists: vec!["7:0.1".parse().unwrap()],
            ..Edits::default()
        };
        assert!(
            e.apply(&base)
                .unwrap_err()
                .to_string()
                .contains("twist index = 7 is out of range")
        );
        for f in [0.0, -1.0, 11.0, f64::NAN] {
            let e = Edits {
                scale_length: Some(f),
                ..Edits::default()
            };
            assert!(
                matches!(e.apply(&base), Err(RsffdError::OutOfRange(_))),
                "{f}"
            );
        }
    }
}
