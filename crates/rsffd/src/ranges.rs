//! The accepted range of every numeric command-line option and project key, in one table: the
//! command line's value parsers ([`IntRange::parse`], [`RealRange::parse`]) and the project
//! file's [`Parameters`](crate::project::Parameters) check both read these constants, so a flag
//! and its key can never disagree.
//!
//! The bounds keep memory and time bounded on a laptop-class machine: the directrix has at most
//! [`CONTROL_POINTS`]`.max` control points, the constraints at most [`DISCRETE_POINTS`]`.max`
//! discrete points, a synthetic boat at most [`PLANKS`]`.max` planks of at most
//! [`POINTS_PER_PLANK`]`.max` points, and at most [`MAX_PAIRS`] pairs in all.

use crate::assembly::component::MIN_COMPONENT_POINTS;

/// A value outside its range: prints as `KEY = VALUE is out of range: expected EXPECTED`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value} is out of range: expected {expected}")]
pub struct OutOfRange {
    /// The option or key, e.g. `control_points`.
    pub key: &'static str,
    /// The offending value as given.
    pub value: String,
    /// The accepted range, e.g. `an integer in [2, 64]`.
    pub expected: String,
}

/// A closed range `[min, max]` of whole numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntRange {
    /// The project key (the option is the same name with `-` for `_`).
    pub key: &'static str,
    /// Smallest accepted value.
    pub min: usize,
    /// Largest accepted value.
    pub max: usize,
}

impl IntRange {
    /// The range in words: `an integer in [min, max]`.
    pub fn expected(&self) -> String {
        format!("an integer in [{}, {}]", self.min, self.max)
    }

    /// `v` when it lies in the range.
    ///
    /// # Errors
    /// [`OutOfRange`] naming the key, the value and the range.
    pub fn check(&self, v: usize) -> Result<usize, OutOfRange> {
        if (self.min..=self.max).contains(&v) {
            Ok(v)
        } else {
            Err(self.out_of_range(v.to_string()))
        }
    }

    /// Parses `s` (a command-line value) and checks it; any text that is not a whole number in
    /// the range, however large, is an [`OutOfRange`].
    ///
    /// # Errors
    /// [`OutOfRange`] naming the key, the text and the range.
    pub fn parse(&self, s: &str) -> Result<usize, OutOfRange> {
        s.trim()
            .parse::<usize>()
            .map_err(|_| self.out_of_range(s.to_string()))
            .and_then(|v| self.check(v))
    }

    fn out_of_range(&self, value: String) -> OutOfRange {
        OutOfRange {
            key: self.key,
            value,
            expected: self.expected(),
        }
    }
}

/// A range of finite reals: above `min` (or at it, when `min_inclusive`) and at most `max`
/// (`f64::INFINITY`: any finite value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealRange {
    /// The project key (the option is the same name with `-` for `_`).
    pub key: &'static str,
    /// Lower bound.
    pub min: f64,
    /// Whether `min` itself is accepted.
    pub min_inclusive: bool,
    /// Upper bound (inclusive).
    pub max: f64,
}

impl RealRange {
    /// The range in words, e.g. `a finite number > 0` or `a number in [0.01, 10000]`.
    pub fn expected(&self) -> String {
        let low = if self.min_inclusive { '≥' } else { '>' };
        if self.max.is_finite() {
            let open = if self.min_inclusive { '[' } else { '(' };
            format!("a number in {open}{}, {}]", self.min, self.max)
        } else {
            format!("a finite number {low} {}", self.min)
        }
    }

    /// `v` when it is finite and lies in the range.
    ///
    /// # Errors
    /// [`OutOfRange`] naming the key, the value and the range.
    pub fn check(&self, v: f64) -> Result<f64, OutOfRange> {
        let above = if self.min_inclusive {
            v >= self.min
        } else {
            v > self.min
        };
        if v.is_finite() && above && v <= self.max {
            Ok(v)
        } else {
            Err(self.out_of_range(v.to_string()))
        }
    }

    /// Parses `s` (a command-line value) and checks it.
    ///
    /// # Errors
    /// [`OutOfRange`] naming the key, the text and the range.
    pub fn parse(&self, s: &str) -> Result<f64, OutOfRange> {
        s.trim()
            .parse::<f64>()
            .ok()
            .and_then(|v| self.check(v).ok())
            .ok_or_else(|| self.out_of_range(s.to_string()))
    }

    fn out_of_range(&self, value: String) -> OutOfRange {
        OutOfRange {
            key: self.key,
            value,
            expected: self.expected(),
        }
    }
}

const fn int(key: &'static str, min: usize, max: usize) -> IntRange {
    IntRange { key, min, max }
}

const fn positive(key: &'static str, max: f64) -> RealRange {
    RealRange {
        key,
        min: 0.0,
        min_inclusive: false,
        max,
    }
}

const fn at_least(key: &'static str, min: f64, max: f64) -> RealRange {
    RealRange {
        key,
        min,
        min_inclusive: true,
        max,
    }
}

/// Degree of the directrix B-spline (`control_points` must also exceed it).
pub const DEGREE: IntRange = int("degree", 1, 9);
/// Control points of the directrix: each is 3 unknowns per component in the assembly.
pub const CONTROL_POINTS: IntRange = int("control_points", 2, 64);
/// Discrete points `n_d` on the directrix (constraint residuals per component).
pub const DISCRETE_POINTS: IntRange = int("discrete_points", 2, 100_000);
/// Levenberg–Marquardt iterations (each may solve a dense system).
pub const MAX_ITERATIONS: IntRange = int("max_iterations", 0, 1_000_000);
/// Alternatives of a sweep solved at once (`ffdkit sweep --jobs`); each holds its own solver
/// state beside the shared clouds.
pub const JOBS: IntRange = int("jobs", 1, 64);
/// Each anisotropy ratio `r1, r2, r3` [RS-FFD, Eq. 11].
pub const ANISOTROPY: RealRange = positive("anisotropy", 1e6);
/// `λ`, the overlap neighbourhood radius (input units).
pub const LAMBDA: RealRange = positive("lambda", f64::INFINITY);
/// `p`, the overlap distance penalty [RS-FFD, Eq. 12].
pub const PENALTY: RealRange = at_least("penalty", 1.0, f64::INFINITY);
/// `ξ_th` [RS-FFD, Eq. 19].
pub const TOTAL_ELASTICITY: RealRange = at_least("total_elasticity", 0.0, f64::INFINITY);
/// `ζ_th` [RS-FFD, Eq. 20].
pub const UNIFORM_ELASTICITY: RealRange = at_least("uniform_elasticity", 0.0, f64::INFINITY);
/// `θ_th` in radians [RS-FFD, Eq. 21].
pub const BENDING: RealRange = at_least("bending", 0.0, f64::INFINITY);
/// `a`, the sigmoid steepness.
pub const SIGMOID_A: RealRange = positive("sigmoid_a", f64::INFINITY);
/// `a_tel`, the total-elasticity term's steepness.
pub const TOTAL_SIGMOID_A: RealRange = positive("total_sigmoid_a", f64::INFINITY);
/// Each constraint weight `w_tel, w_uel, w_bnd` [RS-FFD, Eq. 18].
pub const WEIGHT: RealRange = at_least("weights", 0.0, f64::INFINITY);
/// Roll damping of the generator carry (0 = plain Kabsch).
pub const ROLL_DAMPING: RealRange = at_least("roll_damping", 0.0, 1e6);

/// `deform --move I:dx,dy,dz`: each component of a control point's displacement (input units; a
/// kilometre in metres, a metre in micrometres).
pub const MOVE: RealRange = at_least("move", -1e6, 1e6);
/// `deform --twist I:radians`: a twist increment, within one half turn [RS-FFD, Eq. 8].
pub const TWIST: RealRange = at_least("twist", -std::f64::consts::PI, std::f64::consts::PI);
/// `deform --scale-length F`: the directrix length factor (a tenth to ten times the rest length).
pub const SCALE_LENGTH: RealRange = at_least("scale_length", 0.1, 10.0);

/// The control point indices of a directrix with `n ≥ 1` control points, `[0, n − 1]`, named
/// `key` in errors (`move index`, `twist index`).
pub fn control_point_index(key: &'static str, n: usize) -> IntRange {
    IntRange {
        key,
        min: 0,
        max: n.saturating_sub(1),
    }
}

/// `vdm --subdivide N`: edges at most 1/N of the bounding-box diagonal, so about `N²` times the
/// surface's area over its squared diagonal triangles; the output is also held to
/// [`MAX_SUBDIVIDED_TRIANGLES`] ([`check_subdivision`]).
pub const SUBDIVIDE: IntRange = int("subdivide", 1, 1000);
/// Most triangles `vdm --subdivide` may make: a sphere split to 862 208 triangles took 451 MB
/// and a minute through the pipeline.
pub const MAX_SUBDIVIDED_TRIANGLES: usize = 1_000_000;
/// `vdm --max-triangles`: the cut's or the refinement's triangle budget (0: the default), at most
/// [`MAX_SUBDIVIDED_TRIANGLES`] for the same reason.
pub const MAX_TRIANGLES: IntRange = int("max_triangles", 0, MAX_SUBDIVIDED_TRIANGLES);
/// `vdm --samples`: constraint samples along the outlines, at least 8 (the pipeline's
/// `MIN_SAMPLES`) and at most 48² (the fair map's capacity at its largest grid, 48 per side).
pub const SAMPLES: IntRange = int("samples", 8, 48 * 48);
/// `vdm --resolution`: the silhouette raster's pixels per side (the silhouette module's
/// `MIN_RESOLUTION`..`MAX_RESOLUTION`; a 16384² raster is 256 M pixels).
pub const RESOLUTION: IntRange = int("resolution", 64, 16384);
/// `vdm --grid`: the fair map's control points per side (the fair map's `MIN_GRID`..`MAX_GRID`;
/// its KKT system grows as the grid's fourth power).
pub const GRID: IntRange = int("grid", 4, 48);
/// `pairs propose --spacing`: the interval between pairs along a seam, any positive length
/// (a seam asking for more than 100 000 pairs is refused by the proposal itself).
pub const SPACING: RealRange = positive("spacing", f64::INFINITY);
/// `pairs propose --max-gap`: the largest gap between two clouds along a seam, any positive
/// length.
pub const MAX_GAP: RealRange = positive("max_gap", f64::INFINITY);
/// `vdm --builtin-resolution` and `builtin:NAME?res=N`: a built-in shape of resolution `N` has
/// about `N²` triangles (a million at the top).
pub const BUILTIN_RESOLUTION: IntRange = int("builtin_resolution", 3, 1024);

/// Midpoint-splitting rounds before no edge is longer than `max_len`, the longest being
/// `longest`: each round halves it, so `⌈log₂(longest / max_len)⌉` (0 when none is longer),
/// at most 32 (the splitter's own limit).
pub fn subdivision_rounds(longest: f64, max_len: f64) -> u32 {
    if !(longest > max_len && max_len > 0.0) {
        return 0;
    }
    ((longest / max_len).log2().ceil()).clamp(0.0, 32.0) as u32
}

/// Checks that `vdm --subdivide n` of a mesh of `triangles` triangles, longest edge `longest`
/// and bounding-box diagonal `diagonal`, stays within [`MAX_SUBDIVIDED_TRIANGLES`]: each
/// round splits a triangle into at most 4, so `4^rounds × triangles` bounds the output.
///
/// # Errors
/// [`OutOfRange`] naming `subdivide`, the estimate and the budget, before any work.
pub fn check_subdivision(
    n: usize,
    triangles: usize,
    longest: f64,
    diagonal: f64,
) -> Result<usize, OutOfRange> {
    let rounds = subdivision_rounds(longest, diagonal / n as f64);
    let bound = 4f64.powi(rounds as i32) * triangles as f64;
    if bound <= MAX_SUBDIVIDED_TRIANGLES as f64 {
        return Ok(n);
    }
    Err(OutOfRange {
        key: SUBDIVIDE.key,
        value: n.to_string(),
        expected: format!(
            "a value giving at most {MAX_SUBDIVIDED_TRIANGLES} triangles (here {rounds} \
             rounds of splitting, up to 4^{rounds} × {triangles} = {bound:.0} triangles); \
             choose a smaller --subdivide"
        ),
    })
}

/// Planks of a synthetic boat.
pub const PLANKS: IntRange = int("planks", 2, 10_000);
/// Points per synthetic plank: at least what the assembly accepts per component once the rope
/// holes are cut out (1.5 × [`MIN_COMPONENT_POINTS`]), at most a million.
pub const POINTS_PER_PLANK: IntRange = int(
    "points_per_plank",
    MIN_COMPONENT_POINTS + MIN_COMPONENT_POINTS / 2,
    1_000_000,
);
/// Points of a synthetic boat in all (`planks × points_per_plank`).
pub const MAX_BOAT_POINTS: usize = 20_000_000;
/// Synthetic boat length (m).
pub const LENGTH: RealRange = positive("length", 10_000.0);
/// Hole spacing along a synthetic boat's seams (m): bounded below so the pairs stay few.
pub const PAIR_SPACING: RealRange = at_least("pair_spacing", 0.001, 1_000.0);
/// Gaussian noise on synthetic points (m).
pub const NOISE: RealRange = at_least("noise", 0.0, 10.0);
/// The pair-picking noise of a synthetic boat (m).
pub const PAIR_NOISE: RealRange = at_least("pair_noise", 0.0, 10.0);
/// Scale of a synthetic boat's distortion.
pub const DISTORTION: RealRange = at_least("distortion", 0.0, 100.0);
/// Section half-angle of a synthetic hull at midships (rad).
pub const FLARE: RealRange = at_least("flare", 0.3, 1.5);
/// Rise of a synthetic hull's keel line at the ends, as a fraction of its length.
pub const ROCKER: RealRange = at_least("rocker", 0.0, 0.1);
/// Hogging of a whole synthetic hull amidships (m).
pub const SAG: RealRange = at_least("sag", 0.0, 10.0);
/// Scale of a synthetic boat's plank bends or twists on top of its distortion.
pub const DISTORTION_SCALE: RealRange = at_least("distortion_scale", 0.0, 20.0);
/// Pairs of a project or synthetic boat in all (correspondence residuals).
pub const MAX_PAIRS: usize = 1_000_000;
/// Pieces a scan is cut into (`synth cut`).
pub const PIECES: IntRange = int("pieces", 2, 64);
/// `synth cut`'s bend: sagitta over piece length.
pub const BEND: RealRange = at_least("bend", 0.0, 0.5);
/// `synth cut`'s rigid displacement: translation over piece length, and rotation in radians.
pub const DISPLACEMENT: RealRange = at_least("displacement", 0.0, 0.5);
/// `synth cut`'s pair band: half-width of the slab about each cut, over piece length.
pub const BAND: RealRange = positive("band", 0.5);
/// `synth cut`'s picking error: σ per axis over piece length.
pub const PICK_NOISE: RealRange = at_least("pick_noise", 0.0, 0.5);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_outside_or_unparsable_name_the_range() {
        assert_eq!(CONTROL_POINTS.parse("64"), Ok(64));
        for bad in [
            "65",
            "1",
            "9223372036854775807",
            "1e3",
            "-4",
            "99999999999999999999999",
        ] {
            let e = CONTROL_POINTS.parse(bad).unwrap_err().to_string();
            assert_eq!(
                e,
                format!("control_points = {bad} is out of range: expected an integer in [2, 64]")
            );
        }
    }

    #[test]
    fn subdivision_rounds_halve_the_longest_edge_down_to_the_limit() {
        assert_eq!(subdivision_rounds(1.0, 2.0), 0);
        assert_eq!(subdivision_rounds(1.0, 1.0), 0);
        assert_eq!(subdivision_rounds(1.0, 0.5), 1);
        assert_eq!(subdivision_rounds(1.0, 0.3), 2);
        assert_eq!(subdivision_rounds(1.0, 1e-30), 32);
        // 1000 triangles, longest edge a tenth (an eighth) of the diagonal: N = 10 (8) needs
        // no split, N = 64 three rounds (64 000 triangles at most), N = 1000 seven (16.4 M,
        // over the budget).
        assert_eq!(check_subdivision(10, 1000, 0.1, 1.0), Ok(10));
        assert_eq!(check_subdivision(8, 1000, 0.125, 1.0), Ok(8));
        assert_eq!(subdivision_rounds(0.125, 1.0 / 64.0), 3);
        assert_eq!(check_subdivision(64, 1000, 0.125, 1.0), Ok(64));
        let e = check_subdivision(1000, 1000, 0.1, 1.0).unwrap_err();
        assert_eq!(e.key, "subdivide");
        assert!(
            e.expected.contains("4^7 × 1000 = 16384000"),
            "{}",
            e.expected
        );
    }

    #[test]
    fn reals_reject_non_finite_and_the_open_bound() {
        assert_eq!(ANISOTROPY.parse("5"), Ok(5.0));
        for bad in ["0", "-1", "nan", "inf", "1e7", "x"] {
            let e = ANISOTROPY.parse(bad).unwrap_err();
            assert_eq!(e.expected, "a number in (0, 1000000]", "{bad}");
        }
        assert_eq!(PENALTY.check(1.0), Ok(1.0));
        assert!(PENALTY.check(0.999).is_err());
        assert_eq!(PENALTY.expected(), "a finite number ≥ 1");
    }
}
