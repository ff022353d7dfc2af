//! A sum tree over `f32` priorities in caller memory: O(log N) update of
//! one leaf and O(log N) search of the leaf where a prefix sum lands, the
//! structure under proportional prioritised replay (Schaul et al. 2016,
//! §3.3 and appendix B.2.1).
//!
//! The tree is a complete binary tree in heap order over `2·N` floats:
//! slot 0 is unused, internal node `j` (1 ≤ j < N) has children `2j` and
//! `2j + 1`, and the leaves are slots `N .. 2N`, leaf `i` at `N + i`. Every
//! slot from 2 up has exactly one parent, so the root (slot 1) covers every
//! leaf for any `N`, a power of two or not; the leaves' depths differ by at
//! most one. (For `N` not a power of two the search visits the leaves in
//! an order other than their indices; that changes nothing in what it
//! samples, since each leaf still owns an interval of the prefix sums as
//! wide as its priority.)
//!
//! No drift: when a leaf changes, each ancestor is recomputed as the sum of
//! its two children rather than adjusted by the difference, so at every
//! moment each internal node is exactly (bit for bit) `left + right`, and
//! rebuilding the tree from its leaves gives the same bits as the updates
//! that led to them.

use crate::error::check_len;
use crate::Error;

/// A sum tree over `leaves` nonnegative, finite priorities.
///
/// ```
/// use rlcore::sum_tree::SumTree;
/// let mut mem = [0.0f32; SumTree::mem_len(4)];
/// let mut tree = SumTree::new(4, &mut mem)?;
/// tree.set(0, 1.0)?;
/// tree.set(2, 3.0)?;
/// assert_eq!(tree.total(), 4.0);
/// // Prefix sums in [0, 1) land on leaf 0, those in [1, 4) on leaf 2
/// // (leaves 1 and 3, of priority 0, own no interval).
/// assert_eq!(tree.find(0.5), 0);
/// assert_eq!(tree.find(1.0), 2);
/// assert_eq!(tree.find(3.9), 2);
/// assert_eq!(tree.find(4.0), 2); // on the total: the last positive leaf
/// # Ok::<(), rlcore::Error>(())
/// ```
#[derive(Debug)]
pub struct SumTree<'a> {
    leaves: usize,
    // Visible to `crate::persist`, which saves the leaves and rebuilds the
    // internal nodes from them.
    pub(crate) nodes: &'a mut [f32],
}

impl<'a> SumTree<'a> {
    /// Floats of memory a tree over `leaves` priorities needs: `2·leaves`.
    pub const fn mem_len(leaves: usize) -> usize {
        leaves.saturating_mul(2)
    }

    /// A tree with every priority 0 over `mem` ([`SumTree::mem_len`]
    /// floats; overwritten). `leaves` must be at least 1.
    pub fn new(leaves: usize, mem: &'a mut [f32]) -> Result<Self, Error> {
        if leaves == 0 {
            return Err(Error::InvalidConfig {
                field: "leaves",
                reason: "a sum tree needs at least one leaf",
            });
        }
        check_len("sum tree memory", Self::mem_len(leaves), mem.len())?;
        mem.fill(0.0);
        Ok(Self { leaves, nodes: mem })
    }

    /// Number of leaves.
    pub fn len(&self) -> usize {
        self.leaves
    }

    /// Always `false`: a tree has at least one leaf.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The sum of every priority (the root).
    pub fn total(&self) -> f32 {
        self.nodes[1]
    }

    /// The priority of leaf `i`, or `None` past the last leaf.
    pub fn get(&self, i: usize) -> Option<f32> {
        if i < self.leaves {
            self.nodes.get(self.leaves + i).copied()
        } else {
            None
        }
    }

    /// The priorities, leaf 0 first.
    pub fn priorities(&self) -> &[f32] {
        &self.nodes[self.leaves..]
    }

    /// Sets leaf `i` to `priority` and recomputes its ancestors, in
    /// O(log N). Refused, changing nothing: `i` past the last leaf, a
    /// priority that is negative, NaN or infinite, or one that would make
    /// the total infinite.
    pub fn set(&mut self, i: usize, priority: f32) -> Result<(), Error> {
        if i >= self.leaves {
            return Err(Error::InvalidConfig {
                field: "leaf",
                reason: "must be below the number of leaves",
            });
        }
        if !(priority.is_finite() && priority >= 0.0) {
            return Err(Error::NonFinite("priority"));
        }
        let old = self.nodes[self.leaves + i];
        self.set_unchecked(i, priority);
        if !self.total().is_finite() {
            self.set_unchecked(i, old);
            return Err(Error::NonFinite("priority sum"));
        }
        Ok(())
    }

    /// [`SumTree::set`] for a leaf and a priority already known to be
    /// valid (and a total that stays finite).
    pub(crate) fn set_unchecked(&mut self, i: usize, priority: f32) {
        let mut node = self.leaves + i;
        self.nodes[node] = priority;
        while node > 1 {
            node /= 2;
            self.nodes[node] = self.nodes[2 * node] + self.nodes[2 * node + 1];
        }
    }

    /// Recomputes every internal node from the leaves, deepest first (after
    /// the leaves were written directly, as a checkpoint's load does). The
    /// result is bit for bit what updates of the leaves one by one give.
    pub(crate) fn rebuild(&mut self) {
        self.nodes[0] = 0.0;
        for node in (1..self.leaves).rev() {
            self.nodes[node] = self.nodes[2 * node] + self.nodes[2 * node + 1];
        }
    }

    /// The leaf whose interval of prefix sums holds `x`: descending from
    /// the root, go left if `x` is below the left child's sum, else
    /// subtract that sum and go right. With a positive total the leaf found
    /// has a positive priority: a subtree of sum 0 is never entered (when
    /// rounding leaves `x` at or beyond a node's sum, as a draw landing on
    /// the total does, the search ends on the last positive leaf of that
    /// node instead). A negative or NaN `x` lands on the first positive leaf. With
    /// a total of 0 every priority is 0 and the result is the search's last
    /// leaf, which callers treat as nothing to sample (see
    /// [`SumTree::total`]).
    pub fn find(&self, mut x: f32) -> usize {
        let mut node = 1;
        while node < self.leaves {
            self.descend(&mut node, &mut x);
        }
        node - self.leaves
    }

    /// [`SumTree::find`] of each of `xs`, into `leaves` (as long as `xs`).
    /// The searches run side by side, a level at a time, so that their
    /// memory loads overlap instead of each waiting for the last. Refused
    /// if a leaf's index may not fit `u32`.
    pub fn find_each(&self, xs: &[f32], leaves: &mut [u32]) -> Result<(), Error> {
        check_len("leaves", xs.len(), leaves.len())?;
        if u32::try_from(self.leaves).is_err() {
            return Err(Error::InvalidConfig {
                field: "leaves",
                reason: "at most 2^32 - 1 for find_each",
            });
        }
        const LANES: usize = 16;
        for (xs, leaves) in xs.chunks(LANES).zip(leaves.chunks_mut(LANES)) {
            let mut node = [1usize; LANES];
            let mut x = [0.0f32; LANES];
            x[..xs.len()].copy_from_slice(xs);
            let (node, x) = (&mut node[..xs.len()], &mut x[..xs.len()]);
            // Leaves are at most one level apart: the lanes finish together.
            while node.iter().any(|&n| n < self.leaves) {
                for (n, x) in node.iter_mut().zip(x.iter_mut()) {
                    if *n < self.leaves {
                        self.descend(n, x);
                    }
                }
            }
            for (leaf, &n) in leaves.iter_mut().zip(node.iter()) {
                *leaf = (n - self.leaves) as u32;
            }
        }
        Ok(())
    }

    /// One level of the search from internal node `*node`.
    #[inline(always)]
    fn descend(&self, node: &mut usize, x: &mut f32) {
        let left = self.nodes[2 * *node];
        let right = self.nodes[2 * *node + 1];
        // Never into a subtree of sum 0; otherwise by the prefix sum (NaN
        // goes left). Without branches: which way a random draw goes is
        // unpredictable, and mispredictions cost more than the search.
        // `left·0 = 0` as `left` is finite, so `x` stays exact.
        let go_right = left == 0.0 || (right != 0.0 && *x >= left);
        *x -= left * f32::from(u8::from(go_right));
        *node = 2 * *node + usize::from(go_right);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;
    use std::vec;
    use std::vec::Vec;

    /// Every internal node equals the sum of its children bit for bit, and
    /// a tree rebuilt from the leaves alone has the same bits.
    fn assert_consistent(tree: &SumTree<'_>) {
        let n = tree.len();
        for node in 1..n {
            let sum = tree.nodes[2 * node] + tree.nodes[2 * node + 1];
            assert_eq!(tree.nodes[node].to_bits(), sum.to_bits(), "node {node}");
        }
        let mut mem = vec![0.0; SumTree::mem_len(n)];
        let mut fresh = SumTree::new(n, &mut mem).unwrap();
        fresh.nodes[n..].copy_from_slice(tree.priorities());
        fresh.rebuild();
        let bits = |t: &SumTree<'_>| t.nodes[1..].iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fresh), bits(tree));
    }

    /// After thousands of random updates (priorities spanning 12 orders of
    /// magnitude, zeros included) the root equals the sum of the leaves as
    /// the tree's order recomputes it, exactly, for sizes that are and are
    /// not powers of two; and it stays close to an f64 sum of the leaves.
    #[test]
    fn invariants_hold_after_random_updates() {
        let mut rng = Rng::new(11);
        for n in [1usize, 2, 3, 5, 7, 8, 13, 64, 100, 1000] {
            let mut mem = vec![0.0; SumTree::mem_len(n)];
            let mut tree = SumTree::new(n, &mut mem).unwrap();
            for step in 0..5000 {
                let i = rng.index(n);
                let p = if rng.bernoulli(0.1) {
                    0.0
                } else {
                    libm::powf(10.0, rng.uniform_in(-6.0, 6.0))
                };
                tree.set(i, p).unwrap();
                assert_eq!(tree.get(i), Some(p));
                if step % 997 == 0 {
                    assert_consistent(&tree);
                }
            }
            assert_consistent(&tree);
            let exact: f64 = tree.priorities().iter().map(|&p| f64::from(p)).sum();
            let err = (f64::from(tree.total()) - exact).abs();
            assert!(
                err <= 1e-5 * exact,
                "n {n}: total {} exact {exact}",
                tree.total()
            );
        }
    }

    /// Each prefix sum lands on the leaf whose interval holds it: the
    /// search agrees with a linear scan in the tree's leaf order (checked
    /// at every interval's start and just before its end).
    #[test]
    fn find_agrees_with_the_intervals() {
        for n in [1usize, 3, 6, 8, 11] {
            let mut mem = vec![0.0; SumTree::mem_len(n)];
            let mut tree = SumTree::new(n, &mut mem).unwrap();
            for i in 0..n {
                // Small integers: every prefix sum is exact.
                tree.set(i, ((i * 7) % 5) as f32).unwrap();
            }
            // The search's leaf order: an in-order walk of the heap.
            let mut order = Vec::new();
            fn walk(node: usize, n: usize, out: &mut Vec<usize>) {
                if node >= n {
                    out.push(node - n);
                } else {
                    walk(2 * node, n, out);
                    walk(2 * node + 1, n, out);
                }
            }
            walk(1, n, &mut order);
            assert_eq!(order.len(), n);
            let mut start = 0.0f32;
            for &leaf in &order {
                let p = tree.get(leaf).unwrap();
                if p > 0.0 {
                    assert_eq!(tree.find(start), leaf, "n {n}");
                    assert_eq!(tree.find(start + p - 0.25), leaf, "n {n}");
                }
                start += p;
            }
            assert_eq!(start, tree.total());
        }
    }

    /// Side-by-side searches find what one search finds, for every lane
    /// count (a batch longer than the lanes, a last chunk shorter).
    #[test]
    fn find_each_agrees_with_find() {
        let mut rng = Rng::new(12);
        for n in [1usize, 2, 5, 64, 77, 1000] {
            let mut mem = vec![0.0; SumTree::mem_len(n)];
            let mut tree = SumTree::new(n, &mut mem).unwrap();
            for i in 0..n {
                let p = if rng.bernoulli(0.2) {
                    0.0
                } else {
                    rng.uniform()
                };
                tree.set(i, p).unwrap();
            }
            let xs: Vec<f32> = (0..37)
                .map(|_| rng.uniform_in(-0.1, 1.1) * tree.total())
                .collect();
            let mut leaves = vec![0u32; xs.len()];
            tree.find_each(&xs, &mut leaves).unwrap();
            for (&x, &leaf) in xs.iter().zip(&leaves) {
                assert_eq!(leaf as usize, tree.find(x), "n {n}, x {x}");
            }
            assert!(tree.find_each(&xs, &mut leaves[1..]).is_err());
        }
    }

    /// Edge cases: a draw exactly on the total (or beyond it, by rounding)
    /// lands on the last positive leaf, never on a leaf of priority 0 past
    /// it; a negative draw on the first; one leaf; all zero; refused
    /// values change nothing.
    #[test]
    fn edge_cases() {
        let mut mem = vec![0.0; SumTree::mem_len(5)];
        let mut tree = SumTree::new(5, &mut mem).unwrap();
        assert_eq!(tree.total(), 0.0);
        // Leaves 3 and 4 hold nothing yet (a ring that is not full).
        for (i, p) in [(0, 2.0), (1, 1.0), (2, 4.0)] {
            tree.set(i, p).unwrap();
        }
        assert_eq!(tree.total(), 7.0);
        let last = tree.find(7.0);
        assert!(tree.get(last).unwrap() > 0.0, "leaf {last}");
        assert_eq!(tree.find(1e30), last);
        assert_eq!(tree.find(f32::INFINITY), last);
        assert!(tree.get(tree.find(-1.0)).unwrap() > 0.0);
        assert!(tree.get(tree.find(f32::NAN)).unwrap() > 0.0);
        assert!(tree.find(6.999_999_5) < 3);

        tree.set(4, f32::MAX / 2.0).unwrap();
        let before: Vec<f32> = tree.nodes.to_vec();
        assert!(tree.set(5, 1.0).is_err());
        assert!(tree.set(0, -1.0).is_err());
        assert!(tree.set(0, f32::NAN).is_err());
        assert!(tree.set(0, f32::INFINITY).is_err());
        assert_eq!(tree.set(1, f32::MAX), Err(Error::NonFinite("priority sum")));
        assert_eq!(tree.nodes, &before[..]);

        let mut one = [0.0; 2];
        let mut tree = SumTree::new(1, &mut one).unwrap();
        tree.set(0, 3.0).unwrap();
        assert_eq!((tree.total(), tree.find(10.0)), (3.0, 0));

        assert!(SumTree::new(0, &mut []).is_err());
        assert!(SumTree::new(4, &mut [0.0; 7]).is_err());
    }
}
