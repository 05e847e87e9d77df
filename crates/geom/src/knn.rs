//! Nearest-neighbour search in R³ and R² on an immutable kd-tree.
//!
//! [`KdTree`] (aliases [`KdTree3`], [`KdTree2`]) wraps `kiddo`'s immutable kd-tree
//! [Bentley 1975] so callers never see its types. Both answer three queries about a fixed point set `P = {p_0 … p_{n-1}}`:
//!
//! ```text
//! nearest(q)   = argmin_i ‖q − p_i‖                       (one index)
//! knn(q, k)    = the k indices with the smallest ‖q − p_i‖
//! within(q, r) = { i : ‖q − p_i‖ ≤ r }
//! ```
//!
//! Distances are Euclidean (not squared). Results are sorted by increasing distance, equal
//! distances by increasing index, so the answer is a function of the point set and the query
//! only: among points tied at the k-th distance, `knn` keeps the lowest indices. Points must be
//! finite (validate clouds on reading); indices refer to the slice the tree was built from.

use std::num::NonZeroUsize;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::SVector;

/// A kd-tree over points in R³ (see [`KdTree`]).
///
/// ```
/// use ffdkit_geom::{Vec3, knn::KdTree3};
/// let pts = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0)];
/// let tree = KdTree3::new(&pts);
/// assert_eq!(tree.nearest(&Vec3::new(0.9, 0.0, 0.0)).0, 1);
/// let two = tree.knn(&Vec3::new(0.0, 0.0, 0.0), 2);
/// assert_eq!(two, vec![(0, 0.0), (1, 1.0)]);
/// assert_eq!(tree.within(&Vec3::new(2.0, 0.0, 0.0), 1.0).len(), 2);
/// ```
pub type KdTree3 = KdTree<3>;

/// A kd-tree over points in R² (see [`KdTree`]).
///
/// ```
/// use ffdkit_geom::{Vec2, knn::KdTree2};
/// let pts = [Vec2::new(0.0, 0.0), Vec2::new(0.0, 2.0)];
/// let tree = KdTree2::new(&pts);
/// assert_eq!(tree.nearest(&Vec2::new(0.0, 1.5)), (1, 0.5));
/// ```
pub type KdTree2 = KdTree<2>;

/// A kd-tree over points in R^K (`K` = 2 or 3 in practice) for nearest, k-nearest and radius
/// queries.
///
/// Built once from a slice; indices in results refer to that slice. Queries cost
/// O(log n + output) on average. See the [module docs](self) for the exact result order.
pub struct KdTree<const K: usize> {
    /// `None` for an empty point set (kiddo does not query empty trees).
    tree: Option<ImmutableKdTree<f64, K>>,
    len: usize,
}

impl<const K: usize> KdTree<K> {
    /// Builds the tree over `points` (finite coordinates; at most `u32::MAX` points).
    pub fn new(points: &[SVector<f64, K>]) -> Self {
        assert!(
            u32::try_from(points.len()).is_ok(),
            "kd-tree: {} points exceed the u32 index range",
            points.len()
        );
        let raw: Vec<[f64; K]> = points.iter().map(|&p| p.into()).collect();
        let tree = (!raw.is_empty()).then(|| {
            ImmutableKdTree::new_from_slice(&raw)
                .expect("kd-tree: indices fit in u32, checked above")
        });
        KdTree {
            tree,
            len: points.len(),
        }
    }

    /// Number of points in the tree.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the tree holds no points.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The point nearest to `p`: `(index, distance)`, the lowest index among ties.
    ///
    /// # Panics
    /// If the tree is empty (check [`is_empty`](Self::is_empty) first) or `p` has a NaN
    /// coordinate (nothing is at a comparable distance).
    pub fn nearest(&self, p: &SVector<f64, K>) -> (usize, f64) {
        assert!(self.len > 0, "kd-tree: nearest() on an empty tree");
        *self
            .knn(p, 1)
            .first()
            .expect("kd-tree: nearest() of a NaN query point")
    }

    /// The `min(k, len)` points nearest to `p` as `(index, distance)`, sorted by distance, ties by
    /// index. Empty for `k = 0`, an empty tree or a `p` with a NaN coordinate.
    pub fn knn(&self, p: &SVector<f64, K>, k: usize) -> Vec<(usize, f64)> {
        let Some(tree) = &self.tree else {
            return Vec::new();
        };
        let Some(k) = NonZeroUsize::new(k.min(self.len)) else {
            return Vec::new();
        };
        let q: [f64; K] = (*p).into();
        // Ask for one more than needed: if the (k+1)-th is strictly farther than the k-th, the
        // k nearest are unambiguous; otherwise collect every point tied at the k-th distance.
        let asked = NonZeroUsize::new((k.get() + 1).min(self.len)).expect("k + 1 > 0");
        let found = tree
            .query(&q)
            .nearest_n::<SquaredEuclidean<f64>>(asked)
            .execute();
        let k = k.get();
        let tied_at_kth = found.len() > k && found[k].distance <= found[k - 1].distance;
        let mut out: Vec<(usize, f64)> = if tied_at_kth {
            let mut all = self.within_squared(&q, found[k - 1].distance);
            sort_by_distance_then_index(&mut all);
            all.truncate(k);
            all
        } else {
            found
                .iter()
                .take(k)
                .map(|r| (r.item as usize, r.distance))
                .collect()
        };
        sort_by_distance_then_index(&mut out);
        out.iter_mut().for_each(|(_, d)| *d = d.sqrt());
        out
    }

    /// Every point at distance `≤ r` from `p` as `(index, distance)`, sorted by distance, ties by
    /// index. Empty for negative or NaN `r`, or a `p` with a NaN coordinate.
    pub fn within(&self, p: &SVector<f64, K>, r: f64) -> Vec<(usize, f64)> {
        let mut out = self.within_unsorted(p, r);
        sort_by_distance_then_index(&mut out);
        out
    }

    /// The same points as [`within`](Self::within) in no particular order (but the same for the
    /// same tree and query): for callers that need the set or sums over it (sorting thousands of
    /// neighbours costs more than finding them).
    ///
    /// ```
    /// use ffdkit_geom::{Vec2, knn::KdTree2};
    /// let pts = [Vec2::new(0.0, 0.0), Vec2::new(0.0, 2.0), Vec2::new(1.0, 0.0)];
    /// let mut near: Vec<usize> = KdTree2::new(&pts)
    ///     .within_unsorted(&Vec2::zeros(), 1.0)
    ///     .into_iter()
    ///     .map(|(i, _)| i)
    ///     .collect();
    /// near.sort_unstable();
    /// assert_eq!(near, vec![0, 2]);
    /// ```
    pub fn within_unsorted(&self, p: &SVector<f64, K>, r: f64) -> Vec<(usize, f64)> {
        if r.is_nan() || r < 0.0 {
            return Vec::new();
        }
        // Query slightly wider in squared distance (rounding of r² and of the sum of squares),
        // then keep exactly the reported distances ≤ r, so the contract holds for what the
        // caller sees.
        let r2 = r * r * (1.0 + 8.0 * f64::EPSILON);
        let mut out = self.within_squared_unsorted(&(*p).into(), r2);
        out.iter_mut().for_each(|(_, d)| *d = d.sqrt());
        out.retain(|&(_, d)| d <= r);
        out
    }

    /// All points with squared distance ≤ `r2`, unsorted, distances squared.
    fn within_squared(&self, q: &[f64; K], r2: f64) -> Vec<(usize, f64)> {
        let mut out = self.within_squared_unsorted(q, r2);
        sort_by_distance_then_index(&mut out);
        out
    }

    /// All points with squared distance ≤ `r2` in kiddo's order, distances squared.
    fn within_squared_unsorted(&self, q: &[f64; K], r2: f64) -> Vec<(usize, f64)> {
        let Some(tree) = &self.tree else {
            return Vec::new();
        };
        tree.query(q)
            .within::<SquaredEuclidean<f64>>(r2)
            .unsorted()
            .execute()
            .iter()
            .map(|r| (r.item as usize, r.distance))
            .collect()
    }
}

fn sort_by_distance_then_index(v: &mut [(usize, f64)]) {
    v.sort_unstable_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
}
