//! The slide along long seams, from what every seam measures across itself.
//!
//! Nothing in two smooth facing edges says where along them a point belongs ([`super::propose`]):
//! a long seam's stations pair the two edges at the same place as scanned, so its pairs keep the
//! slide as scanned — how far each timber has moved along the other since it was built (carried
//! to the truth on the full-size synthetic boat: 24 mm RMS over its long seams). A seam does
//! measure the relative displacement of its two timbers *across* itself, and a butt joint runs
//! across the timbers, so it measures their displacement along them, which the long seams beside
//! them do not. Each component `i` is taken as displaced, as scanned, from its place by a
//! translation and a stretch along its principal axis `ℓ̂_i` about its centroid `c_i`:
//!
//! ```text
//! u_i(p) = D_i + ε_i φ_i(p),   φ_i(p) = ((p − c_i)·ℓ̂_i / h_i) ℓ̂_i     (h_i: its half-length)
//! ```
//!
//! (`ε_i` is the stretch's displacement at the component's ends, a length like `D_i`). Every seam
//! `s` between `a` and `b` — axis `τ_s`, surface normal `n_s`, across it `w_s = n_s × τ_s`, mean
//! pair end `p_s` on `a` and mean pair offset `ḡ_s` (the mean of its pairs' `x_b − x_a`, which
//! coincide once built) — says `w_sᵀ (u_b(p_s) − u_a(p_s)) = w_sᵀ ḡ_s`. With the prior
//! `μ Σ_i (‖D_i‖² + ε_i²)` ([`RIDGE`]; what nothing measures stays as scanned on average; the
//! fixed components do not move: `D_i = 0, ε_i = 0`). A whole strake's slide along the hull is
//! measured by no seam across it, but where two timbers end together (a long seam's one shared
//! end, [`super::propose::SharedEnd`], such as every strake's at the bow and the stern), `b`'s
//! end lies `o_e` past `a`'s along the seam as scanned and at `a`'s once built:
//! `τ_sᵀ (u_b(p_e) − u_a(p_e)) = o_e`, weighted by [`END_WEIGHT`] (an end is found to about
//! three times a gap's error). The least-squares displacements give each long seam's slide at
//! its station `k` (edge point `p_k` on `a`)
//!
//! ```text
//! δ_k = τ_sᵀ (u_b(p_k) − u_a(p_k))
//! ```
//!
//! and `b`'s ends there move by `δ_k` along `b`'s edge: the station at `t` on `a` meets `b` at
//! `t + δ_k`. Seams whose ends are aligned keep their pairs (the ends set their slide). On the
//! synthetic boat this chains a strake's planks through its butt joints, which measure the
//! displacement at the joint to 3–5 mm (the stretch of a plank moves its end by up to 24 mm more
//! than its centroid), the strakes to each other through their ends, and the strake of the fixed
//! plank to that plank. Carried to the truth, the full-size boat's long seams' slide falls from
//! 24.0 to 13.7 mm RMS (were the translations known exactly, and no stretch, it would be 6.1 mm;
//! with the translations exact but each strake's mean slide unknown, 20.0 mm). The normal
//! equations, a graph Laplacian with 4 × 4 blocks (`4 n` unknowns for `n` components, the prior making them
//! definite), are solved by conjugate gradients ([`ffdkit_geom::cg`]).

use ffdkit_geom::Vec3;
use ffdkit_geom::cg::conjugate_gradients;
use ffdkit_geom::pca::Pca;

use super::propose::{Seam, median};

/// Slides of more than this fraction of a seam's length are not applied (the stations would
/// leave the other cloud's band).
pub const MAX_SLIDE_FRACTION: f64 = 0.25;

/// Weight `μ` of the prior `μ Σ (‖D_i‖² + ε_i²)` against one seam's measurement across it: a
/// displacement is expected to be about twice a seam's error (`1/√μ`), and a direction the seams
/// see only at a few degrees off their axes (the differences of their tilts) counts as unseen.
/// Chosen on the synthetic boats (README, "Pairs without hand-writing"): 0.01 to 1 gave twelve
/// small boats' median 1.15–1.24 × the true pairs' RMS to the truth.
pub const RIDGE: f64 = 0.3;

/// Weight of a shared end's offset along the seam against a seam's offset across it. On the
/// full-size synthetic boat a shared end's offset is found to 12 mm RMS (2–4 mm near the keel,
/// 22–27 mm at the sheer) and a gap across a seam to about 4 mm, a variance ratio of about 0.1;
/// 0.1–1 measured alike (README, "Pairs without hand-writing").
pub const END_WEIGHT: f64 = 0.3;

/// How a component is displaced as scanned: its centroid, principal axis and half-length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    /// Centroid `c`.
    pub centre: Vec3,
    /// Principal axis `ℓ̂` (unit).
    pub axis: Vec3,
    /// Largest `|(p − c)·ℓ̂|` over the cloud, `h`.
    pub half_length: f64,
}

impl Stretch {
    /// The stretch frame of a cloud (at least 3 finite points; fewer: [`Stretch::NONE`]).
    pub fn of(points: &[Vec3]) -> Self {
        match Pca::of(points) {
            Ok(pca) => {
                let axis = pca.axes[0];
                let half_length = points
                    .iter()
                    .map(|p| (p - pca.centroid).dot(&axis).abs())
                    .fold(0.0, f64::max);
                Stretch {
                    centre: pca.centroid,
                    axis,
                    half_length,
                }
            }
            Err(_) => Stretch::NONE,
        }
    }

    /// No stretch: a component displaced by a translation alone.
    pub const NONE: Stretch = Stretch {
        centre: Vec3::new(0.0, 0.0, 0.0),
        axis: Vec3::new(1.0, 0.0, 0.0),
        half_length: f64::INFINITY,
    };

    /// `φ(p)`, the displacement at `p` of a unit stretch displacement at the ends.
    fn at(&self, p: &Vec3) -> Vec3 {
        if self.half_length > 0.0 && self.half_length.is_finite() {
            self.axis * ((p - self.centre).dot(&self.axis) / self.half_length)
        } else {
            Vec3::zeros()
        }
    }
}

/// Estimates every long seam's slide as scanned from what the seams measure across themselves
/// and moves its `b` ends by it (module documentation); `frames[i]` is component `i`'s
/// [`Stretch`], `fixed[i]` whether it stays put. Sets each seam's [`Seam::slide`] (the mean of
/// its stations' slides; 0 where the ends are aligned or a slide is too large to apply,
/// [`MAX_SLIDE_FRACTION`]).
pub fn align_slides(seams: &mut [(usize, usize, Seam)], frames: &[Stretch], fixed: &[bool]) {
    let mut slot = vec![usize::MAX; fixed.len()];
    let mut free = 0;
    for (i, f) in fixed.iter().enumerate() {
        if !f {
            slot[i] = free;
            free += 1;
        }
    }
    // Per seam: its point p_s on a, the direction w_s across it and w_sᵀ ḡ_s.
    let measured: Vec<(Vec3, Vec3, f64)> = seams
        .iter()
        .map(|(_, _, s)| {
            let n: Vec3 = s.pairs.chunks_exact(2).map(|c| c[0].0 - c[1].0).sum();
            let w = n
                .cross(&s.axis)
                .try_normalize(1e-300)
                .unwrap_or_else(Vec3::zeros);
            let count = s.pairs.len().max(1) as f64;
            let p = s.pairs.iter().map(|(a, _)| a).sum::<Vec3>() / count;
            let g = s.pairs.iter().map(|(a, b)| b - a).sum::<Vec3>() / count;
            (p, w, w.dot(&g))
        })
        .collect();
    // Every measurement: (a, b, p, direction d, value, weight): d·(u_b(p) − u_a(p)) = value.
    let mut rows: Vec<(usize, usize, Vec3, Vec3, f64, f64)> = seams
        .iter()
        .zip(&measured)
        .map(|((a, b, _), (p, w, g))| (*a, *b, *p, *w, *g, 1.0))
        .collect();
    for (a, b, s) in seams.iter() {
        for e in &s.shared_ends {
            rows.push((*a, *b, e.point, s.axis, e.offset, END_WEIGHT));
        }
    }
    // The displacement u_i(p) of the unknowns x, and its adjoint: x_i += v·(∂u_i(p)/∂x_i).
    let u = |x: &[f64], i: usize, p: &Vec3| {
        let k = slot[i];
        if k == usize::MAX {
            return Vec3::zeros();
        }
        Vec3::new(x[4 * k], x[4 * k + 1], x[4 * k + 2]) + frames[i].at(p) * x[4 * k + 3]
    };
    let add = |out: &mut [f64], i: usize, p: &Vec3, v: Vec3| {
        let k = slot[i];
        if k != usize::MAX {
            for c in 0..3 {
                out[4 * k + c] += v[c];
            }
            out[4 * k + 3] += v.dot(&frames[i].at(p));
        }
    };
    let apply = |x: &[f64], out: &mut [f64]| {
        for (o, x) in out.iter_mut().zip(x) {
            *o = RIDGE * x;
        }
        for (a, b, p, d, _, weight) in &rows {
            let r = d * (weight * d.dot(&(u(x, *b, p) - u(x, *a, p))));
            add(out, *b, p, r);
            add(out, *a, p, -r);
        }
    };
    let mut rhs = vec![0.0; 4 * free];
    for (a, b, p, d, value, weight) in &rows {
        add(&mut rhs, *b, p, d * (weight * value));
        add(&mut rhs, *a, p, -d * (weight * value));
    }
    let mut x = vec![0.0; 4 * free];
    conjugate_gradients(&apply, &rhs, &vec![1.0; 4 * free], &mut x, 8 * free + 10);
    for (a, b, s) in seams.iter_mut() {
        s.slide = 0.0;
        if s.ends_aligned {
            continue;
        }
        let slides: Vec<f64> = s
            .pairs
            .iter()
            .step_by(2)
            .map(|(p, _)| s.axis.dot(&(u(&x, *b, p) - u(&x, *a, p))))
            .collect();
        let limit = MAX_SLIDE_FRACTION * s.length;
        if slides.is_empty() || !slides.iter().all(|d| d.abs() <= limit) {
            continue;
        }
        slide_b(s, &slides);
        s.slide = slides.iter().sum::<f64>() / slides.len() as f64;
    }
}

/// Moves the `b` ends of each station (two pairs a station) by its slide `slides[k]` along the
/// seam: along `b`'s row of edge points (the chord of the neighbouring stations, scaled so that
/// its component along the axis is the slide), along the axis on a seam of one station.
fn slide_b(seam: &mut Seam, slides: &[f64]) {
    let edges: Vec<Vec3> = seam.pairs.iter().step_by(2).map(|p| p.1).collect();
    let (n, len) = (edges.len(), seam.pairs.len());
    for (k, delta) in slides.iter().enumerate() {
        let chord = edges[(k + 1).min(n - 1)] - edges[k.saturating_sub(1)];
        let along = chord.dot(&seam.axis);
        let step = if along.abs() > 0.5 * chord.norm() && along != 0.0 {
            chord * (delta / along)
        } else {
            seam.axis * *delta
        };
        for p in seam.pairs[2 * k..(2 * k + 2).min(len)].iter_mut() {
            p.1 += step;
        }
    }
    let mut gaps: Vec<f64> = seam
        .pairs
        .iter()
        .step_by(2)
        .map(|(a, b)| (a - b).norm())
        .collect();
    seam.max_gap = gaps.iter().copied().fold(0.0, f64::max);
    seam.median_gap = median(&mut gaps);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::propose::SharedEnd;

    const H: f64 = 0.01;

    /// A seam with stations at `ts` along `axis` from `start`, `b` offset by `gap` from `a`,
    /// each station's second pair `H` below along `-z`.
    fn seam(start: Vec3, axis: Vec3, ts: &[f64], gap: Vec3, ends_aligned: bool) -> Seam {
        let pairs = ts
            .iter()
            .flat_map(|t| {
                let a = start + *t * axis;
                let down = Vec3::new(0.0, 0.0, -H);
                [(a, a + gap), (a + down, a + gap + down)]
            })
            .collect();
        Seam {
            length: ts[ts.len() - 1] - ts[0],
            spacing: ts[1] - ts[0],
            ends_aligned,
            axis,
            slide: 0.0,
            shared_ends: Vec::new(),
            pairs,
            rejected: 0,
            split: 0,
            median_gap: gap.norm(),
            max_gap: gap.norm(),
        }
    }

    /// Planks a1 (fixed) and a2 end to end at x = 5, b beside both; as scanned a2 is 3 cm
    /// farther along x (the butt joint opens by that) and b is 1 cm off across the seams. The
    /// least-norm displacements with the prior μ: D_a2·x = 0.03 / (1 + μ), D_b·x = 0 (no seam
    /// measures it), so the seam a2–b slides by −0.03 / (1 + μ) and a1–b by 0.
    #[test]
    fn a_butt_joints_opening_slides_the_long_seams_of_its_planks() {
        let (x, y) = (Vec3::x(), Vec3::y());
        let ts: Vec<f64> = (0..9).map(|k| 0.5 * k as f64).collect();
        let butt = seam(Vec3::new(5.0, 0.1, 0.0), y, &[0.0, 0.3], 0.03 * x, true);
        let a1b = seam(Vec3::new(0.5, 0.5, 0.0), x, &ts, 0.01 * y, false);
        let a2b = seam(Vec3::new(5.5, 0.5, 0.0), x, &ts, 0.01 * y, false);
        let mut seams = vec![
            (0, 1, butt.clone()),
            (0, 2, a1b.clone()),
            (1, 2, a2b.clone()),
        ];
        align_slides(&mut seams, &[Stretch::NONE; 3], &[true, false, false]);
        let expected = -0.03 / (1.0 + RIDGE);
        assert_eq!(seams[0].2, butt, "the butt joint's pairs are kept");
        assert!(seams[1].2.slide.abs() < 1e-12, "{}", seams[1].2.slide);
        assert!(
            (seams[2].2.slide - expected).abs() < 1e-12,
            "{}",
            seams[2].2.slide
        );
        // The b ends moved along the seam by the slide, the a ends stayed.
        for ((pa, pb), (qa, qb)) in a2b.pairs.iter().zip(&seams[2].2.pairs) {
            assert_eq!(pa, qa);
            assert!((qb - pb - expected * x).norm() < 1e-12, "{pb} -> {qb}");
        }
        let moved = (0.01f64.powi(2) + expected.powi(2)).sqrt();
        assert!((seams[2].2.median_gap - moved).abs() < 1e-12);
        assert!((seams[2].2.max_gap - moved).abs() < 1e-12);
    }

    /// Planks a (fixed) and b side by side from x = 0 to 10, ending together at x = 0, where b's
    /// end lies 2 cm past a's as scanned. The end says `D_b·x − ε_b = 0.02` (`φ_b = −1` there);
    /// split least-norm between translation and stretch, `v = D_b·x − ε_b = w·0.02 / (w + μ/2)`,
    /// and the slide at x is `v (10 − x) / 10`: all of it at the shared end, none at the other.
    #[test]
    fn a_shared_end_slides_the_seam_by_a_stretch_and_a_translation() {
        let (x, y) = (Vec3::x(), Vec3::y());
        let ts: Vec<f64> = (0..10).map(|k| 0.5 + k as f64).collect();
        let mut s = seam(Vec3::new(0.0, 0.5, 0.0), x, &ts, 0.01 * y, false);
        s.shared_ends = vec![SharedEnd {
            point: Vec3::new(0.0, 0.5, 0.0),
            offset: 0.02,
        }];
        let frame = |y: f64| Stretch {
            centre: Vec3::new(5.0, y, 0.0),
            axis: x,
            half_length: 5.0,
        };
        let mut seams = vec![(0, 1, s.clone())];
        align_slides(&mut seams, &[frame(0.25), frame(0.75)], &[true, false]);
        let v = END_WEIGHT * 0.02 / (END_WEIGHT + RIDGE / 2.0);
        for (k, ((_, pb), (_, qb))) in s.pairs.iter().zip(&seams[0].2.pairs).enumerate() {
            let t = ts[k / 2];
            let expected = v * (10.0 - t) / 10.0;
            assert!((qb - pb - expected * x).norm() < 1e-12, "{t}: {pb} -> {qb}");
        }
        assert!((seams[0].2.slide - v / 2.0).abs() < 1e-12);
    }

    /// Without butt joints no seam measures a slide: every seam keeps its pairs as scanned.
    #[test]
    fn long_seams_alone_keep_their_slide_as_scanned() {
        let ts: Vec<f64> = (0..9).map(|k| 0.5 * k as f64).collect();
        let s = seam(
            Vec3::zeros(),
            Vec3::x(),
            &ts,
            Vec3::new(0.0, 0.02, 0.0),
            false,
        );
        let mut seams = vec![(0, 1, s.clone()), (1, 2, s.clone()), (0, 2, s.clone())];
        align_slides(&mut seams, &[Stretch::NONE; 3], &[true, false, false]);
        for (_, _, t) in &seams {
            assert!(t.slide.abs() < 1e-15, "{}", t.slide);
            for (p, q) in s.pairs.iter().zip(&t.pairs) {
                assert!((p.1 - q.1).norm() < 1e-15);
            }
        }
    }
}
