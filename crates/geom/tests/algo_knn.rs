//! kd-tree queries against a brute-force linear scan over seeded random queries.

use ffdkit_geom::knn::{KdTree2, KdTree3};
use ffdkit_geom::{Vec2, Vec3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `(index, distance)` of every point sorted by distance then index: the oracle.
fn brute_sorted(dist: impl Iterator<Item = f64>) -> Vec<(usize, f64)> {
    let mut all: Vec<(usize, f64)> = dist.enumerate().collect();
    all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    all
}

fn random_points3(rng: &mut ChaCha8Rng, n: usize) -> Vec<Vec3> {
    (0..n)
        .map(|_| Vec3::new(rng.random(), rng.random(), rng.random()) * 10.0)
        .collect()
}

fn random_points2(rng: &mut ChaCha8Rng, n: usize) -> Vec<Vec2> {
    (0..n)
        .map(|_| Vec2::new(rng.random(), rng.random()) * 10.0)
        .collect()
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

/// Points with many exact duplicates (ties at every distance) plus a random part.
fn with_duplicates3(rng: &mut ChaCha8Rng) -> Vec<Vec3> {
    let base = random_points3(rng, 300);
    let mut pts = base.clone();
    for i in 0..600 {
        pts.push(base[(i * 7) % 50]);
    }
    pts
}

#[test]
fn kdtree3_knn_nearest_within_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for pts in [random_points3(&mut rng, 2000), with_duplicates3(&mut rng)] {
        let tree = KdTree3::new(&pts);
        assert_eq!(tree.len(), pts.len());
        for q in 0..1200 {
            // Half the queries sit exactly on a data point (distance 0, duplicates tie).
            let p = if q % 2 == 0 {
                pts[rng.random_range(0..pts.len())]
            } else {
                random_points3(&mut rng, 1)[0]
            };
            let want = brute_sorted(pts.iter().map(|x| (x - p).norm()));
            let k = [1, 2, 8, 17][q % 4];
            assert_same(&tree.knn(&p, k), &want[..k]);
            let (i, d) = tree.nearest(&p);
            assert_same(&[(i, d)], &want[..1]);
            let r = [0.0, 0.5, 1.5][q % 3];
            let want_r: Vec<_> = want.iter().copied().filter(|w| w.1 <= r).collect();
            assert_same(&tree.within(&p, r), &want_r);
        }
    }
}

#[test]
fn kdtree2_knn_nearest_within_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let base = random_points2(&mut rng, 1500);
    let mut dup = base[..200].to_vec();
    dup.extend_from_slice(&base[..100]);
    for pts in [base, dup] {
        let tree = KdTree2::new(&pts);
        for q in 0..1200 {
            let p = if q % 2 == 0 {
                pts[rng.random_range(0..pts.len())]
            } else {
                random_points2(&mut rng, 1)[0]
            };
            let want = brute_sorted(pts.iter().map(|x| (x - p).norm()));
            let k = [1, 3, 8, 16][q % 4];
            assert_same(&tree.knn(&p, k), &want[..k]);
            assert_same(&[tree.nearest(&p)], &want[..1]);
            let r = [0.0, 0.3, 1.0][q % 3];
            let want_r: Vec<_> = want.iter().copied().filter(|w| w.1 <= r).collect();
            assert_same(&tree.within(&p, r), &want_r);
        }
    }
}

#[test]
fn k_larger_than_n_returns_everything_sorted() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pts = random_points3(&mut rng, 5);
    let tree = KdTree3::new(&pts);
    let p = Vec3::new(1.0, 2.0, 3.0);
    let want = brute_sorted(pts.iter().map(|x| (x - p).norm()));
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
    let got = tree.knn(&Vec2::zeros(), 3);
    assert_eq!(got, vec![(4, 0.0), (0, 1.0), (1, 1.0)]);
    // Radius exactly 1 includes the ring (boundary inclusive); r = 0 only the centre.
    assert_eq!(tree.within(&Vec2::zeros(), 1.0).len(), 5);
    assert_eq!(tree.within(&Vec2::zeros(), 0.0), vec![(4, 0.0)]);
}

#[test]
fn empty_tree_answers_empty() {
    let tree = KdTree3::new(&[]);
    assert!(tree.is_empty());
    assert!(tree.knn(&Vec3::zeros(), 3).is_empty());
    assert!(tree.within(&Vec3::zeros(), 1.0).is_empty());
}
