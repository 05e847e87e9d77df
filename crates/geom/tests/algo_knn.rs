//! kd-tree queries against a brute-force linear scan over seeded random queries, in R³ and R².

use ffdkit_geom::knn::{KdTree, KdTree2, KdTree3};
use ffdkit_geom::{Vec2, Vec3};
use nalgebra::SVector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `(index, distance)` of every point sorted by distance then index: the oracle.
fn brute_sorted<const K: usize>(pts: &[SVector<f64, K>], p: &SVector<f64, K>) -> Vec<(usize, f64)> {
    let mut all: Vec<(usize, f64)> = pts.iter().map(|x| (x - p).norm()).enumerate().collect();
    all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    all
}

fn random_points<const K: usize>(rng: &mut ChaCha8Rng, n: usize) -> Vec<SVector<f64, K>> {
    (0..n)
        .map(|_| SVector::from_fn(|_, _| 10.0 * rng.random::<f64>()))
        .collect()
}

/// `base` followed by `copies` repeats of its first `distinct` points: ties at every distance.
fn with_duplicates<const K: usize>(
    base: Vec<SVector<f64, K>>,
    distinct: usize,
    copies: usize,
) -> Vec<SVector<f64, K>> {
    let mut pts = base.clone();
    pts.extend((0..copies).map(|i| base[(i * 7) % distinct]));
    pts
}

/// Same indices in the same order, distances equal to rounding.
fn assert_same(got: &[(usize, f64)], want: &[(usize, f64)]) {
    assert_eq!(
        got.iter().map(|r| r.0).collect::<Vec<_>>(),
        want.iter().map(|r| r.0).collect::<Vec<_>>()
    );
    for (g, w) in got.iter().zip(want) {
        approx::assert_relative_eq!(g.1, w.1, max_relative = 1e-14, epsilon = 1e-300);
    }
}

/// `queries` random queries, half of them exactly on a data point (distance 0, duplicates tie),
/// for knn with several k, nearest, and within with several r (including 0).
fn check_against_brute_force<const K: usize>(
    rng: &mut ChaCha8Rng,
    pts: &[SVector<f64, K>],
    queries: usize,
) {
    let tree = KdTree::new(pts);
    assert_eq!(tree.len(), pts.len());
    for q in 0..queries {
        let p = if q % 2 == 0 {
            pts[rng.random_range(0..pts.len())]
        } else {
            random_points(rng, 1)[0]
        };
        let want = brute_sorted(pts, &p);
        let k = [1, 2, 8, 17][q % 4];
        assert_same(&tree.knn(&p, k), &want[..k]);
        assert_same(&[tree.nearest(&p)], &want[..1]);
        let r = [0.0, 0.3, 1.5][q % 3];
        let want_r: Vec<_> = want.iter().copied().filter(|w| w.1 <= r).collect();
        assert_same(&tree.within(&p, r), &want_r);
    }
}

#[test]
fn kdtree3_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let pts = random_points::<3>(&mut rng, 2000);
    check_against_brute_force(&mut rng, &pts, 1200);
    let dup = with_duplicates(random_points::<3>(&mut rng, 300), 50, 600);
    check_against_brute_force(&mut rng, &dup, 1200);
}

#[test]
fn kdtree2_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let pts = random_points::<2>(&mut rng, 1500);
    check_against_brute_force(&mut rng, &pts, 1200);
    let dup = with_duplicates(random_points::<2>(&mut rng, 200), 100, 100);
    check_against_brute_force(&mut rng, &dup, 1200);
}

#[test]
fn k_larger_than_n_returns_everything_sorted() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pts = random_points::<3>(&mut rng, 5);
    let tree = KdTree3::new(&pts);
    let p = Vec3::new(1.0, 2.0, 3.0);
    let want = brute_sorted(&pts, &p);
    assert_same(&tree.knn(&p, 50), &want);
    assert!(tree.knn(&p, 0).is_empty());
    assert_same(&tree.within(&p, f64::INFINITY), &want);
    assert!(tree.within(&p, -1.0).is_empty());
}

#[test]
fn ties_at_the_kth_distance_keep_lowest_indices() {
    // Four points at distance 1 from the origin and one at the origin: k = 3 must take the
    // origin and then the two lowest indices among the tied ring, whatever the tree's layout.
    let pts = [
        Vec2::new(0.0, 1.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, -1.0),
        Vec2::new(-1.0, 0.0),
        Vec2::new(0.0, 0.0),
    ];
    let tree = KdTree2::new(&pts);
    assert_eq!(
        tree.knn(&Vec2::zeros(), 3),
        vec![(4, 0.0), (0, 1.0), (1, 1.0)]
    );
    // Radius exactly 1 includes the ring (boundary inclusive); r = 0 only the centre.
    assert_eq!(tree.within(&Vec2::zeros(), 1.0).len(), 5);
    assert_eq!(tree.within(&Vec2::zeros(), 0.0), vec![(4, 0.0)]);
    // The nearest of the ring to a point equidistant from two of its members: lowest index.
    assert_eq!(tree.nearest(&Vec2::new(0.5, 0.5)).0, 0);
}

#[test]
fn empty_tree_answers_empty() {
    let tree = KdTree3::new(&[]);
    assert!(tree.is_empty());
    assert!(tree.knn(&Vec3::zeros(), 3).is_empty());
    assert!(tree.within(&Vec3::zeros(), 1.0).is_empty());
}
