//! The restoration is a property of the physical problem, not of the numbers it is written in
//! (the solver's frame, `assembly::frame`): the same project scaled by 10⁻³ and 10³ (λ scaled
//! with it), moved to a UTM-like origin (5·10⁵, 4.1·10⁶, 50), rotated, or all of these at once,
//! restores the same points once they are mapped back, in as many iterations (±2) and for the
//! same stop reason. Checked on a small synthetic boat and on a bent pipe cut into three 0.3 m
//! pieces, two of them bent and displaced as if scanned loose.
//!
//! Tolerance: 10⁻⁶ of the project's size. The frames of two similar projects agree to rounding
//! (their principal axes up to sign, which the solver's scaling does not see), so the two solves
//! take the same path and differ only by the rounding of the inputs' coordinates (≈ 10⁻¹⁰ of
//! the project at a 4·10⁶ offset), carried through the fits and the iterations.
//!
//! Run in release mode (`cargo test -p ffdkit-rsffd --release --test assembly_invariance`).

use std::ops::ControlFlow;
use std::path::Path;

use ffdkit_geom::{PointCloud, Vec3};
use ffdkit_rsffd::assembly::determined::{Determinacy, UNDETERMINED_RATIO, determinacy};
use ffdkit_rsffd::assembly::{Assembly, ProjectClouds, Solution, read_clouds};
use ffdkit_rsffd::project::Project;
use ffdkit_synth::boat::{BoatOptions, synth_boat};
use ffdkit_synth::cut::{CutOptions, cut_parameters, cut_scan};
use nalgebra::{Rotation3, Unit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A similarity `x ↦ s R x + t` applied to a whole project.
#[derive(Debug, Clone, Copy)]
struct Similarity {
    scale: f64,
    rotation: Rotation3<f64>,
    translation: Vec3,
}

impl Similarity {
    fn new(scale: f64, rotation: Rotation3<f64>, translation: Vec3) -> Self {
        Similarity {
            scale,
            rotation,
            translation,
        }
    }

    fn apply(&self, x: &Vec3) -> Vec3 {
        self.rotation * x * self.scale + self.translation
    }

    fn invert(&self, y: &Vec3) -> Vec3 {
        self.rotation.inverse() * (y - self.translation) / self.scale
    }
}

/// The transformations of the suite, by name.
fn transforms() -> Vec<(&'static str, Similarity)> {
    let none = Rotation3::identity();
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(0.3, -0.5, 0.8)), 2.1);
    let utm = Vec3::new(5e5, 4.1e6, 50.0);
    vec![
        ("x 0.001", Similarity::new(1e-3, none, Vec3::zeros())),
        ("x 1000", Similarity::new(1e3, none, Vec3::zeros())),
        ("UTM offset", Similarity::new(1.0, none, utm)),
        ("rotated", Similarity::new(1.0, rot, Vec3::zeros())),
        ("mm, UTM, rotated", Similarity::new(1e3, rot, utm * 1e3)),
    ]
}

/// The project with every cloud, pair and length mapped by `t`.
fn mapped(project: &Project, clouds: &ProjectClouds, t: &Similarity) -> (Project, ProjectClouds) {
    let mut p = project.clone();
    p.parameters.lambda *= t.scale;
    for c in &mut p.correspondences {
        for (a, b) in &mut c.pairs {
            (*a, *b) = (t.apply(a), t.apply(b));
        }
    }
    let map = |c: &PointCloud| {
        PointCloud::from_positions(c.positions.iter().map(|x| t.apply(x)).collect())
    };
    let clouds = clouds
        .iter()
        .map(|(c, r)| (map(c), r.as_ref().map(map)))
        .collect();
    (p, clouds)
}

/// Solves `project` and returns the solution and every member's restored points.
fn restore(project: &Project, clouds: &ProjectClouds) -> (Solution, Vec<(String, Vec<Vec3>)>) {
    let assembly = Assembly::setup(project, clouds).unwrap();
    let solution = assembly
        .run(
            false,
            &project.parameters,
            &assembly.solve_settings(&project.parameters),
            |_| ControlFlow::Continue(()),
        )
        .unwrap()
        .solution;
    let members = assembly.deformed_members(&solution.params).unwrap();
    (solution, members)
}

/// The diagonal of the bounding box of `points`.
fn size<'a>(points: impl Iterator<Item = &'a Vec3>) -> f64 {
    let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (hi - lo).norm()
}

/// The suite (module documentation) on one project; returns the reference run's relative fall
/// of ε_reg.
fn assert_invariant(project: &Project, clouds: &ProjectClouds) -> f64 {
    let (base, base_points) = restore(project, clouds);
    let tolerance = 1e-6 * size(clouds.iter().flat_map(|(c, _)| &c.positions));
    for (name, t) in transforms() {
        let (p, c) = mapped(project, clouds, &t);
        let (sol, points) = restore(&p, &c);
        let mut worst: f64 = 0.0;
        for ((n0, a), (n1, b)) in base_points.iter().zip(&points) {
            assert_eq!(n0, n1);
            for (x, y) in a.iter().zip(b) {
                worst = worst.max((x - t.invert(y)).norm());
            }
        }
        assert!(
            worst <= tolerance,
            "{name}: restored points differ by {worst:e} after mapping back (tolerance {tolerance:e})"
        );
        assert!(
            sol.iterations.abs_diff(base.iterations) <= 2,
            "{name}: {} iterations against {}",
            sol.iterations,
            base.iterations
        );
        assert_eq!(sol.stop_reason, base.stop_reason, "{name}");
        assert!(
            (sol.last.mean_distance / t.scale - base.last.mean_distance).abs() <= tolerance,
            "{name}: eps_reg {} against {} (scaled back)",
            sol.last.mean_distance / t.scale,
            base.last.mean_distance
        );
    }
    1.0 - base.last.mean_distance / base.initial.mean_distance
}

#[test]
fn a_small_boat_restores_the_same_in_any_units_origin_and_orientation() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = synth_boat(&BoatOptions {
        planks: 6,
        points_per_plank: 1500,
        seed: 3,
        ..BoatOptions::default()
    })
    .unwrap();
    boat.write(tmp.path()).unwrap();
    let project = Project::load(tmp.path().join("project.toml")).unwrap();
    let clouds = read_clouds(&project).unwrap();
    let fall = assert_invariant(&project, &clouds);
    assert!(fall >= 0.8, "eps_reg fell by {:.1} %", 100.0 * fall);
}

/// A bent pipe (bend radius 0.5 m, outer radius 40 mm, 0.9 m long) scanned as three 0.3 m
/// pieces: `n` points per piece with 0.3 mm noise; the second and third piece bent by
/// `sagitta` and displaced by a few millimetres and a degree or two, as loose pieces on a
/// table; pairs: `ring` points around each cut, each as both sides were scanned and picked
/// with a 0.3 mm error. Returns the project written
/// to `dir`, in metres.
fn pipe(dir: &Path, n: usize, sagitta: f64, ring: usize) -> Project {
    let (bend, radius, piece) = (0.5, 0.04, 0.3);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // Truth: the centreline is an arc of radius `bend` in the xy plane; a material point is
    // (arc length σ, angle φ around the tube).
    let truth = |sigma: f64, phi: f64| -> Vec3 {
        let a = sigma / bend;
        let centre = Vec3::new(bend * a.sin(), bend * (1.0 - a.cos()), 0.0);
        let normal = Vec3::new(-a.sin(), a.cos(), 0.0);
        centre + radius * (phi.cos() * normal + phi.sin() * Vec3::z())
    };
    // The scanned distortion of piece k: a bend about its own middle, then a small rigid move.
    let distort = |k: usize, x: Vec3, sigma: f64| -> Vec3 {
        if k == 0 {
            return x;
        }
        let mid = (k as f64 + 0.5) * piece;
        let s = (sigma - mid) / (0.5 * piece);
        let bent = x + Vec3::z() * (sagitta * (1.0 - s * s));
        let rot = Rotation3::from_euler_angles(0.01 * k as f64, -0.02, 0.015 * k as f64);
        let centre = truth(mid, 0.0);
        rot * (bent - centre) + centre + Vec3::new(0.004, -0.003 * k as f64, 0.005)
    };
    std::fs::create_dir_all(dir.join("components")).unwrap();
    std::fs::create_dir_all(dir.join("pairs")).unwrap();
    let mut toml = String::from("[parameters]\nlambda = 0.05\n\n");
    for k in 0..3 {
        let points: Vec<Vec3> = (0..n)
            .map(|_| {
                let sigma = piece * (k as f64 + rng.random_range(0.0..1.0));
                let phi = rng.random_range(0.0..std::f64::consts::TAU);
                let noise = Vec3::new(
                    rng.random_range(-3e-4..3e-4),
                    rng.random_range(-3e-4..3e-4),
                    rng.random_range(-3e-4..3e-4),
                );
                distort(k, truth(sigma, phi), sigma) + noise
            })
            .collect();
        let path = dir.join(format!("components/pipe{k}.ply"));
        ffdkit_geom::io::write_cloud(&path, &PointCloud::from_positions(points)).unwrap();
        toml +=
            &format!("[[component]]\nname = \"pipe{k}\"\npoints = \"components/pipe{k}.ply\"\n\n");
    }
    for k in 0..2 {
        let cut = (k + 1) as f64 * piece;
        let mut csv = String::from("ax,ay,az,bx,by,bz\n");
        for i in 0..ring {
            let phi = std::f64::consts::TAU * i as f64 / ring as f64;
            // The same material point at the cut, as each side was scanned, picked by hand
            // with a 0.3 mm error.
            let mut picked = |x: Vec3| x + Vec3::from_fn(|_, _| rng.random_range(-3e-4..3e-4));
            let a = picked(distort(k, truth(cut, phi), cut));
            let b = picked(distort(k + 1, truth(cut, phi), cut));
            csv += &format!("{},{},{},{},{},{}\n", a.x, a.y, a.z, b.x, b.y, b.z);
        }
        std::fs::write(dir.join(format!("pairs/{k}.csv")), csv).unwrap();
        toml += &format!(
            "[[correspondence]]\na = \"pipe{k}\"\nb = \"pipe{}\"\npairs = \"pairs/{k}.csv\"\n\n",
            k + 1
        );
    }
    std::fs::write(dir.join("project.toml"), toml).unwrap();
    Project::load(dir.join("project.toml")).unwrap()
}

#[test]
fn a_pipe_in_three_short_pieces_restores_the_same_in_any_units_origin_and_orientation() {
    let tmp = tempfile::tempdir().unwrap();
    let project = pipe(tmp.path(), 3000, 0.004, 12);
    let clouds = read_clouds(&project).unwrap();
    let fall = assert_invariant(&project, &clouds);
    assert!(fall >= 0.9, "eps_reg fell by {:.1} %", 100.0 * fall);
}

/// The undetermined directions of `project` after solving it.
fn free_directions(project: &Project, clouds: &ProjectClouds) -> Determinacy {
    let assembly = Assembly::setup(project, clouds).unwrap();
    let (solution, _) = restore(project, clouds);
    determinacy(
        &assembly,
        &solution.params,
        &assembly.solve_settings(&project.parameters),
    )
    .unwrap()
}

#[test]
fn what_the_pairs_leave_free_is_named_the_same_in_any_writing() {
    // Without constraints, the last pipe piece is held by one ring of pairs at its near end
    // only: its far control points are free; the middle piece, held at both ends, is not.
    let tmp = tempfile::tempdir().unwrap();
    let mut project = pipe(tmp.path(), 1500, 0.004, 12);
    project.parameters.constraints = false;
    let clouds = read_clouds(&project).unwrap();
    let free = free_directions(&project, &clouds);
    assert!(free.skipped.is_none());
    assert_eq!(
        free.parameters, 32,
        "two free pieces × 4 control points × 4"
    );
    assert!(!free.undetermined.is_empty(), "{free:?}");
    let top = &free.undetermined[0];
    assert!(top.singular_value_ratio < UNDETERMINED_RATIO);
    assert_eq!(top.parts[0].piece, "pipe2", "{top:?}");
    assert!(top.parts[0].share >= 0.5, "{top:?}");
    assert!(top.description.contains("pipe2"), "{}", top.description);
    // The constraints hold what the pairs leave free.
    let mut held = project.clone();
    held.parameters.constraints = true;
    let with = free_directions(&held, &clouds);
    assert!(
        with.undetermined.len() < free.undetermined.len(),
        "{} directions with constraints against {} without",
        with.undetermined.len(),
        free.undetermined.len()
    );
    // The same directions, named the same, however the project is written.
    let names = |d: &Determinacy| -> Vec<String> {
        d.undetermined
            .iter()
            .map(|x| x.description.clone())
            .collect()
    };
    for (name, t) in transforms() {
        let (p, c) = mapped(&project, &clouds, &t);
        let other = free_directions(&p, &c);
        assert_eq!(names(&other), names(&free), "{name}");
    }
}

/// A real scan cut into three (`ffdkit_synth::cut`): the Stanford dragon
/// (`tests/data/dragon_res4.ply`, 5 205 points of the vrip reconstruction, 0.20 m long, metres)
/// cut across its length at its thirds, the second and third piece bent by 4.5 % of their
/// length and displaced by 3 % and 0.03 rad; pairs: the scan's points within 3 % of each cut,
/// picked with a 0.3 mm error. The pieces are not timbers: slices of a branched body (tail, legs
/// and neck cross the cuts in several places). Returns the project written to `dir` and the
/// truth (every piece's points as scanned before the distortion, in file order).
fn dragon(dir: &Path) -> (Project, Vec<Vec<Vec3>>) {
    let scan = ffdkit_geom::io::read_cloud(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dragon_res4.ply"),
    )
    .unwrap();
    let opts = CutOptions {
        bend: 0.045,
        band: 0.03,
        pick_noise: 0.0045,
        ..CutOptions::default()
    };
    let cut = cut_scan(&scan.positions, &opts).unwrap();
    cut.write_project(dir, &cut_parameters(&cut), "dragon", None)
        .unwrap();
    let truth = cut.planks.into_iter().map(|p| p.truth).collect();
    (Project::load(dir.join("project.toml")).unwrap(), truth)
}

/// RMS over every point of the distance between `restored` and `truth` (same order).
fn rms_to(restored: &[(String, Vec<Vec3>)], truth: &[Vec<Vec3>]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for ((_, r), t) in restored.iter().zip(truth) {
        assert_eq!(r.len(), t.len());
        sum += r
            .iter()
            .zip(t)
            .map(|(a, b)| (a - b).norm_squared())
            .sum::<f64>();
        n += r.len();
    }
    (sum / n as f64).sqrt()
}

#[test]
fn a_real_scan_cut_into_three_restores_the_same_in_any_writing_and_comes_closer_to_the_truth() {
    let tmp = tempfile::tempdir().unwrap();
    let (project, truth) = dragon(tmp.path());
    let clouds = read_clouds(&project).unwrap();
    let scanned: Vec<(String, Vec<Vec3>)> = project
        .components
        .iter()
        .zip(&clouds)
        .map(|(c, (cloud, _))| (c.name.clone(), cloud.positions.clone()))
        .collect();
    let fall = assert_invariant(&project, &clouds);
    assert!(fall >= 0.8, "eps_reg fell by {:.1} %", 100.0 * fall);
    let (_, restored) = restore(&project, &clouds);
    let rms = |points: &[(String, Vec<Vec3>)], k: usize| rms_to(&points[k..=k], &truth[k..=k]);
    // The middle piece, held by pairs at both cuts, comes back towards its true shape (measured:
    // 3.26 → 1.63 mm). The end piece, held at one cut only, keeps the bend it was scanned with:
    // no pair tells its true bend and the constraints hold its shape (measured: 3.51 → 3.47 mm).
    let (before, after) = (rms(&scanned, 1), rms(&restored, 1));
    assert!(
        after < 0.6 * before,
        "middle piece: RMS to the truth {before:e} -> {after:e}"
    );
    let (before, after) = (rms(&scanned, 2), rms(&restored, 2));
    assert!(
        (after - before).abs() < 0.1 * before,
        "end piece: RMS to the truth {before:e} -> {after:e}"
    );
}

/// `project` and `clouds` written in another order: every cloud's points shuffled (seeded), the
/// components in reverse order (the first one's group stays the gauge, now by `fixed`), each
/// correspondence's rows reversed. Returns them with each component's
/// permutation (`new point j` = `old point perm[j]`), by old component index.
fn reordered(
    project: &Project,
    clouds: &ProjectClouds,
) -> (Project, ProjectClouds, Vec<Vec<usize>>) {
    use rand::seq::SliceRandom;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let n = project.components.len();
    let new_index = |k: usize| n - 1 - k;
    let mut p = project.clone();
    p.components.reverse();
    for c in &mut p.components {
        c.group = new_index(c.group);
    }
    p.groups.reverse();
    for g in &mut p.groups {
        for m in &mut g.members {
            *m = new_index(*m);
        }
    }
    for c in &mut p.correspondences {
        (c.a, c.b) = (new_index(c.a), new_index(c.b));
        c.pairs.reverse();
    }
    let mut perms = Vec::new();
    let mut shuffled: ProjectClouds = clouds
        .iter()
        .map(|(c, r)| {
            let mut perm: Vec<usize> = (0..c.positions.len()).collect();
            perm.shuffle(&mut rng);
            let pick = |c: &PointCloud| {
                PointCloud::from_positions(perm.iter().map(|&i| c.positions[i]).collect())
            };
            let moved = (pick(c), r.as_ref().map(pick));
            perms.push(perm);
            moved
        })
        .collect();
    shuffled.reverse();
    (p, shuffled, perms)
}

#[test]
fn a_real_scan_written_in_another_order_restores_the_same_points() {
    let tmp = tempfile::tempdir().unwrap();
    let (project, _) = dragon(tmp.path());
    assert!(project.groups[0].fixed && !project.groups[1].fixed);
    let clouds = read_clouds(&project).unwrap();
    let (base, base_points) = restore(&project, &clouds);
    let (p, c, perms) = reordered(&project, &clouds);
    let (sol, points) = restore(&p, &c);
    let tolerance = 1e-6 * size(clouds.iter().flat_map(|(c, _)| &c.positions));
    let mut worst: f64 = 0.0;
    for (k, (name, old)) in base_points.iter().enumerate() {
        let new = &points.iter().find(|(n, _)| n == name).unwrap().1;
        for (j, y) in new.iter().enumerate() {
            worst = worst.max((old[perms[k][j]] - y).norm());
        }
    }
    assert!(
        worst <= tolerance,
        "restored points differ by {worst:e} (tolerance {tolerance:e})"
    );
    assert_eq!(sol.iterations, base.iterations);
    assert_eq!(sol.stop_reason, base.stop_reason);
}

/// Every seam's proposed pairs (`pairs propose`, the slides undone with the first cloud fixed)
/// between the clouds `clouds`: per pair of clouds (i < j), `None` when they are not adjacent,
/// else the pairs.
type Proposal = Vec<Option<Vec<(Vec3, Vec3)>>>;

fn proposed(clouds: &[Vec<Vec3>], lambda: f64) -> Proposal {
    proposed_fixing(clouds, lambda, 0)
}

/// [`proposed`] with cloud `fixed` fixed; each seam's pairs `(x_a, x_b)` with its clouds in the
/// proposal's order (`seam_sides`).
fn proposed_fixing(clouds: &[Vec<Vec3>], lambda: f64, fixed: usize) -> Proposal {
    use ffdkit_rsffd::assembly::pair_check::CloudIndex;
    use ffdkit_rsffd::assembly::propose::{default_max_gap, propose_seam, seam_sides, side_key};
    use ffdkit_rsffd::assembly::slide::{Stretch, align_slides};
    let index: Vec<CloudIndex> = clouds.iter().map(|c| CloudIndex::new(c, lambda)).collect();
    let keys: Vec<(f64, usize)> = clouds.iter().map(|c| side_key(c)).collect();
    let mut found = Vec::new();
    let mut slots = Vec::new();
    for i in 0..clouds.len() {
        for j in i + 1..clouds.len() {
            let (a, b) = seam_sides(i, j, &keys);
            let g = default_max_gap(&clouds[a], &index[a], &clouds[b], &index[b]);
            let seam = propose_seam(&clouds[a], &index[a], &clouds[b], &index[b], g, None).unwrap();
            slots.push(seam.map(|s| {
                found.push((a, b, s));
                found.len() - 1
            }));
        }
    }
    let frames: Vec<Stretch> = clouds.iter().map(|c| Stretch::of(c)).collect();
    let fixed: Vec<bool> = (0..clouds.len()).map(|i| i == fixed).collect();
    align_slides(&mut found, &frames, &fixed);
    slots
        .into_iter()
        .map(|k| k.map(|k| found[k].2.pairs.clone()))
        .collect()
}

/// The proposal on `clouds` against the same clouds in every writing of [`transforms`] and with
/// every cloud's points shuffled: the same seams (at least `seams` of them) get as many pairs,
/// each the mapped pair to 10⁻⁶ of the clouds' size, in either order along the seam (its axis
/// has no sign).
fn assert_proposal_invariant(clouds: &[Vec<Vec3>], seams: usize) {
    use rand::seq::SliceRandom;
    let lambda = ffdkit_rsffd::project::Parameters::default().lambda;
    let base = proposed(clouds, lambda);
    let found = base.iter().filter(|s| s.is_some()).count();
    assert!(found >= seams, "{found} seams");
    let tolerance = 1e-6 * size(clouds.iter().flatten());
    let compare = |name: &str, other: &Proposal, back: &dyn Fn(&Vec3) -> Vec3| {
        for (k, (x, y)) in base.iter().zip(other).enumerate() {
            match (x, y) {
                (None, None) => {}
                (Some(x), Some(y)) => {
                    assert_eq!(x.len(), y.len(), "{name}: seam {k}");
                    for (a0, b0) in x {
                        let d = y
                            .iter()
                            .map(|(a1, b1)| (a0 - back(a1)).norm().max((b0 - back(b1)).norm()))
                            .fold(f64::INFINITY, f64::min);
                        assert!(
                            d <= tolerance,
                            "{name}: seam {k}: {d:e} (tolerance {tolerance:e})"
                        );
                    }
                }
                _ => panic!("{name}: seam {k} found in one writing only"),
            }
        }
    };
    for (name, t) in transforms() {
        let moved: Vec<Vec<Vec3>> = clouds
            .iter()
            .map(|c| c.iter().map(|x| t.apply(x)).collect())
            .collect();
        compare(name, &proposed(&moved, lambda * t.scale), &|y| t.invert(y));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let shuffled: Vec<Vec<Vec3>> = clouds
        .iter()
        .map(|c| {
            let mut c = c.clone();
            c.shuffle(&mut rng);
            c
        })
        .collect();
    compare("shuffled", &proposed(&shuffled, lambda), &|y| *y);
    // The components listed the other way round (the same cloud fixed): every seam between the
    // same two clouds gets the same pairs, its clouds in the same order.
    let n = clouds.len();
    let reversed: Vec<Vec<Vec3>> = clouds.iter().rev().cloned().collect();
    let other = proposed_fixing(&reversed, lambda, n - 1);
    let slot = |i: usize, j: usize| (0..i).map(|k| n - 1 - k).sum::<usize>() + (j - i - 1);
    let back: Proposal = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .map(|(i, j)| other[slot(n - 1 - j, n - 1 - i)].clone())
        .collect();
    compare("reversed", &back, &|y| *y);
}

/// Proposed pairs are a property of the clouds, not of their writing (a small synthetic boat).
#[test]
fn proposed_pairs_are_the_same_in_any_units_origin_orientation_and_order() {
    let boat = synth_boat(&BoatOptions {
        planks: 6,
        points_per_plank: 2000,
        seed: 3,
        ..BoatOptions::default()
    })
    .unwrap();
    let clouds: Vec<Vec<Vec3>> = boat.planks.iter().map(|p| p.scanned.clone()).collect();
    assert_proposal_invariant(&clouds, 9);
}

/// The same on a real scan: the Stanford dragon cut into three pieces as for the restoration
/// above (two seams, each crossed by the body in several places).
#[test]
fn proposed_pairs_on_a_real_scan_are_the_same_in_any_writing() {
    let tmp = tempfile::tempdir().unwrap();
    let (project, _) = dragon(tmp.path());
    let clouds: Vec<Vec<Vec3>> = read_clouds(&project)
        .unwrap()
        .into_iter()
        .map(|(c, _)| c.positions)
        .collect();
    assert_proposal_invariant(&clouds, 2);
}
