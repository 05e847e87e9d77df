//! The untwisted centreline of a synthetic plank, by arc length: planar circular arcs (straight,
//! arc, S-curve, exact) or a caller's B-spline curve with a rotation-minimising width.

use ffdkit_geom::Vec3;
use ffdkit_spline::Curve3;

use crate::SynthError;

/// The untwisted centreline: position, unit tangent and untwisted width at arc length `x`.
#[derive(Debug, Clone)]
pub(super) struct Centreline(Line);

/// The two kinds of centreline.
#[derive(Debug, Clone)]
enum Line {
    /// Consecutive planar pieces in the world `xz` plane, width world `+y`.
    Arcs(Vec<ArcPiece>),
    /// A caller's curve with a rotation-minimising width.
    Curve(CurveLine),
}

impl Centreline {
    /// The built-in bends: `pieces` arcs of sagitta `h` (alternating sides, `|h|` checked by the
    /// caller) of total length `len`, chord centred on the origin along `+x`.
    pub(super) fn arcs(h: f64, len: f64, pieces: usize) -> Centreline {
        let mut arcs = arc_pieces(h, len, pieces);
        let last = arcs[arcs.len() - 1];
        let centre = 0.5 * last.at(len - last.start).0;
        for arc in &mut arcs {
            arc.origin -= centre;
        }
        Centreline(Line::Arcs(arcs))
    }

    /// A caller's open curve, at least `len` long, with initial width hint `width`.
    pub(super) fn curve(curve: Curve3, len: f64, width: Vec3) -> Result<Centreline, SynthError> {
        Ok(Centreline(Line::Curve(CurveLine::new(curve, len, width)?)))
    }

    /// Position, unit tangent and untwisted width at arc length `x`.
    pub(super) fn at(&self, x: f64) -> (Vec3, Vec3, Vec3) {
        match &self.0 {
            Line::Arcs(arcs) => {
                let k = arcs.partition_point(|a| a.start <= x).saturating_sub(1);
                let arc = &arcs[k];
                let (origin, psi) = arc.at(x - arc.start);
                (origin, Vec3::new(psi.cos(), 0.0, psi.sin()), Vec3::y())
            }
            Line::Curve(line) => line.at(x),
        }
    }
}

/// One planar circular (or straight) piece of the centreline in the world `xz` plane, starting at
/// arc length `start` at `origin` with heading `heading` (the tangent is
/// `(cos ψ, 0, sin ψ)`) and signed curvature `curvature` (`ψ(s) = heading + curvature · s`).
#[derive(Debug, Clone, Copy)]
struct ArcPiece {
    start: f64,
    origin: Vec3,
    heading: f64,
    curvature: f64,
}

impl ArcPiece {
    /// Position and heading at arc length `s` from the piece's start:
    /// `origin + s · sinc(κs/2) · (cos(ψ₀ + κs/2), 0, sin(ψ₀ + κs/2))`, exact and free of
    /// cancellation for small curvature.
    fn at(&self, s: f64) -> (Vec3, f64) {
        let half = 0.5 * self.curvature * s;
        let sinc = if half.abs() < 1e-8 {
            1.0 - half * half / 6.0
        } else {
            half.sin() / half
        };
        let mid = self.heading + half;
        let p = self.origin + s * sinc * Vec3::new(mid.cos(), 0.0, mid.sin());
        (p, self.heading + self.curvature * s)
    }
}

/// Half the angle `a = L / 2R` of a circular arc of length `len` whose sagitta is `|h|`:
/// solves `|h| / len = (1 − cos a) / (2a)` on `(0, π/2]`, where the right side increases.
fn half_angle(h: f64, len: f64) -> f64 {
    let target = h.abs() / len;
    let f = |a: f64| (1.0 - a.cos()) / (2.0 * a);
    let (mut lo, mut hi) = (0.0_f64, std::f64::consts::FRAC_PI_2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The arc pieces of a bend of length `len`, starting at the origin with `heading` chosen for a
/// sagitta `h` (the first piece bulges towards `sign(h)·z`); `pieces` arcs of length
/// `len / pieces`, alternating sides.
fn arc_pieces(h: f64, len: f64, pieces: usize) -> Vec<ArcPiece> {
    let piece_len = len / pieces as f64;
    let a = if h == 0.0 {
        0.0
    } else {
        half_angle(h, piece_len)
    };
    let sign = if h < 0.0 { -1.0 } else { 1.0 };
    let mut out: Vec<ArcPiece> = Vec::with_capacity(pieces);
    let (mut origin, mut heading) = (Vec3::zeros(), sign * a);
    for k in 0..pieces {
        let side = if k % 2 == 0 { sign } else { -sign };
        let piece = ArcPiece {
            start: k as f64 * piece_len,
            origin,
            heading,
            curvature: -side * 2.0 * a / piece_len,
        };
        (origin, heading) = piece.at(piece_len);
        out.push(piece);
    }
    out
}

/// Number of stations of a [`CurveLine`]: every evaluation starts from the nearest station
/// below (one arc-length solve and one double reflection from there).
const CURVE_STATIONS: usize = 513;

/// A station of a [`CurveLine`]: arc length `x` on the plank, curve parameter `t`, position,
/// unit tangent and untwisted width.
#[derive(Debug, Clone, Copy)]
struct Station {
    x: f64,
    t: f64,
    p: Vec3,
    tangent: Vec3,
    w0: Vec3,
}

/// A caller's curve as the centreline: the plank's `x = 0` lies `(curve length − L)/2` along the
/// curve, and stations every `L / (CURVE_STATIONS − 1)` carry the rotation-minimising width.
#[derive(Debug, Clone)]
struct CurveLine {
    curve: Curve3,
    stations: Vec<Station>,
}

impl CurveLine {
    fn new(curve: Curve3, len: f64, width: Vec3) -> Result<CurveLine, SynthError> {
        let total = curve.arc_length();
        if curve.is_periodic() || total.is_nan() || total < len * (1.0 - 1e-12) {
            let why = if curve.is_periodic() {
                "open (not periodic) and "
            } else {
                ""
            };
            return Err(SynthError::invalid(
                "plank bend curve length",
                total,
                format!("the centreline curve must be {why}at least as long as the plank ({len})"),
            ));
        }
        let (a, _) = curve.domain();
        let t0 = param_at(&curve, a, 0.5 * (total - len).max(0.0));
        let (p, tangent) = point_tangent(&curve, t0);
        let across = width - width.dot(&tangent) * tangent;
        if across.norm().is_nan() || across.norm() <= 1e-9 * width.norm() {
            return Err(SynthError::invalid(
                "plank bend width hint",
                width.norm(),
                "the width direction must be finite and not tangent to the curve at its start",
            ));
        }
        let mut stations = vec![Station {
            x: 0.0,
            t: t0,
            p,
            tangent,
            w0: across.normalize(),
        }];
        let step = len / (CURVE_STATIONS - 1) as f64;
        for k in 1..CURVE_STATIONS {
            let prev = stations[k - 1];
            let t = param_at(&curve, prev.t, step);
            let (p, tangent) = point_tangent(&curve, t);
            let w0 = double_reflection(&prev, p, tangent);
            stations.push(Station {
                x: k as f64 * step,
                t,
                p,
                tangent,
                w0,
            });
        }
        Ok(CurveLine { curve, stations })
    }

    /// Position, tangent and untwisted width at plank arc length `x`; past the curve's ends,
    /// straight along the end tangent.
    fn at(&self, x: f64) -> (Vec3, Vec3, Vec3) {
        let step = self.stations[1].x;
        let k = ((x / step).floor().max(0.0) as usize).min(self.stations.len() - 2);
        let from = &self.stations[k];
        let t = param_at(&self.curve, from.t, x - from.x);
        let (p, tangent) = point_tangent(&self.curve, t);
        let w0 = double_reflection(from, p, tangent);
        let reached = from.x + self.curve.arc_length_between(from.t, t);
        (p + (x - reached) * tangent, tangent, w0)
    }
}

/// Curve point and unit tangent at `t`.
fn point_tangent(curve: &Curve3, t: f64) -> (Vec3, Vec3) {
    let [p, d, _] = curve.derivs(t);
    (p, d.normalize())
}

/// The parameter `t` with `arc_length_between(from, t) = ds`, clamped to the domain: Newton on
/// `s(t)` (`s' = ‖C'(t)‖`) kept inside a bisection bracket.
fn param_at(curve: &Curve3, from: f64, ds: f64) -> f64 {
    let (a, b) = curve.domain();
    let (mut lo, mut hi) = if ds >= 0.0 { (from, b) } else { (a, from) };
    let g = |t: f64| curve.arc_length_between(from, t) - ds;
    if g(hi) <= 0.0 {
        return hi;
    }
    if g(lo) >= 0.0 {
        return lo;
    }
    let mut t = from + ds / curve.derivs(from)[1].norm().max(f64::MIN_POSITIVE);
    for _ in 0..100 {
        if t <= lo || t >= hi || t.is_nan() {
            t = 0.5 * (lo + hi);
        }
        let r = g(t);
        if r.abs() <= 1e-13 * (1.0 + ds.abs()) {
            break;
        }
        if r < 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(1.0) {
            break;
        }
        t -= r / curve.derivs(t)[1].norm();
    }
    t
}

/// The width carried from `from` to the point `p` with unit tangent `tangent` without turning
/// about the curve: two reflections, in the bisector plane of the chord and then of the
/// tangents [Wang et al. 2008, Sect. 4]. Re-orthonormalised against `tangent`.
fn double_reflection(from: &Station, p: Vec3, tangent: Vec3) -> Vec3 {
    let reflect = |v: Vec3, n: Vec3| {
        let c = n.norm_squared();
        if c > 0.0 {
            v - (2.0 / c) * n.dot(&v) * n
        } else {
            v
        }
    };
    let v1 = p - from.p;
    let (r_l, t_l) = (reflect(from.w0, v1), reflect(from.tangent, v1));
    let r = reflect(r_l, tangent - t_l);
    (r - r.dot(&tangent) * tangent).normalize()
}
