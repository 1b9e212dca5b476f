//! One best-first graph search (Dijkstra, A*, resumable) over nodes `0..n`, shared by the library's grid and graph searches.
//!
//! ```
//! use shapeshift::geometry::search::BestFirst;
//! // 0 -> 1 (4), 0 -> 2 (1), 2 -> 1 (2), 1 -> 3 (1), 2 -> 3 (5)
//! let edges: [&[(u32, u64)]; 4] = [&[(1, 4), (2, 1)], &[(3, 1)], &[(1, 2), (3, 5)], &[]];
//! let mut search = BestFirst::with_parents(4);
//! search.push(0, 0, 0);
//! let goal = search.run(
//!     |_| 0,
//!     |u, du, e| {
//!         for &(v, w) in edges[u as usize] {
//!             e.relax(v, du + w);
//!         }
//!     },
//!     |u| u == 3,
//! );
//! assert_eq!(goal, Some(3));
//! assert_eq!(search.cost(3), 4);
//! assert_eq!(search.path(3), vec![0, 2, 1, 3]);
//! ```

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::fmt::Debug;

/// No node: the parent of a start, or of a node not reached.
pub const NONE: u32 = u32::MAX;

/// A cost the search adds and orders.
pub trait Cost: Copy + PartialOrd + Debug {
    /// The cost of a node not reached.
    const INFINITY: Self;
    /// The heap's key, ordered as the costs are.
    type Key: Ord + Copy + Debug;
    /// The key of this cost.
    fn key(self) -> Self::Key;
    /// This cost and `step` (saturating for integers).
    fn plus(self, step: Self) -> Self;
}

impl Cost for f64 {
    const INFINITY: f64 = f64::INFINITY;
    type Key = i64;
    /// `f64::total_cmp`'s order (for costs of zero or more, that of `to_bits`).
    #[inline]
    fn key(self) -> i64 {
        let bits = self.to_bits() as i64;
        bits ^ (((bits >> 63) as u64) >> 1) as i64
    }
    #[inline]
    fn plus(self, step: f64) -> f64 {
        self + step
    }
}

impl Cost for u64 {
    const INFINITY: u64 = u64::MAX;
    type Key = u64;
    #[inline]
    fn key(self) -> u64 {
        self
    }
    #[inline]
    fn plus(self, step: u64) -> u64 {
        self.saturating_add(step)
    }
}

/// The state of a best-first search: each node's cost (and optionally its parent),
/// whether it is closed, and the open heap. Kept between searches by [`BestFirst::reset`].
///
/// In the manner of the `pathfinding` crate's `dijkstra` and `astar` (successors and
/// heuristic as closures), over numbered nodes (flat arrays, no hashing); the successors
/// offer each edge to [`Edges`], where an expensive check can wait until the edge would
/// improve its end; [`BestFirst::pop`] and [`BestFirst::expand`] let a search stop and
/// resume. Nothing is allocated per expansion but the heap's growth.
///
/// The order is fixed: the open node of least `(cost + estimate, index)` comes out first
/// (a min-heap of that pair), a node's edges are relaxed in the order they are offered,
/// and an edge replaces a node's way only when strictly cheaper.
#[derive(Clone, Debug, Default)]
pub struct BestFirst<C: Cost> {
    cost: Vec<C>,
    /// Empty when the search keeps no parents.
    parent: Vec<u32>,
    track: bool,
    closed: Vec<bool>,
    heap: BinaryHeap<Reverse<(C::Key, u32)>>,
}

/// The edges out of the node being expanded: the successors closure offers them here.
pub struct Edges<'a, C: Cost, H> {
    from: u32,
    cost: &'a mut [C],
    parent: &'a mut [u32],
    closed: &'a [bool],
    heap: &'a mut BinaryHeap<Reverse<(C::Key, u32)>>,
    heuristic: &'a mut H,
}

impl<C: Cost, H: FnMut(u32) -> C> Edges<'_, C, H> {
    /// Whether reaching `v` at `cost` would improve it: `v` is open and `cost` is less
    /// than its best so far.
    #[inline]
    pub fn improves(&self, v: u32, cost: C) -> bool {
        !self.closed[v as usize] && cost < self.cost[v as usize]
    }

    /// Records `v` reached at `cost` from the node being expanded and queues it at
    /// `cost` plus its estimate (call after [`Edges::improves`], with any further check between).
    #[inline]
    pub fn set(&mut self, v: u32, cost: C) {
        self.cost[v as usize] = cost;
        if let Some(p) = self.parent.get_mut(v as usize) {
            *p = self.from;
        }
        let f = cost.plus((self.heuristic)(v));
        self.heap.push(Reverse((f.key(), v)));
    }

    /// [`Edges::set`] when it [`Edges::improves`]; whether it did.
    #[inline]
    pub fn relax(&mut self, v: u32, cost: C) -> bool {
        let better = self.improves(v, cost);
        if better {
            self.set(v, cost);
        }
        better
    }
}

impl<C: Cost> BestFirst<C> {
    /// A search over `n` nodes that keeps only costs.
    pub fn new(n: usize) -> Self {
        let mut s = BestFirst {
            cost: Vec::new(),
            parent: Vec::new(),
            track: false,
            closed: Vec::new(),
            heap: BinaryHeap::new(),
        };
        s.reset(n);
        s
    }

    /// A search over `n` nodes that also keeps each node's parent ([`BestFirst::path`]).
    pub fn with_parents(n: usize) -> Self {
        let mut s = BestFirst { track: true, ..Self::new(0) };
        s.reset(n);
        s
    }

    /// Starts over on `n` nodes, none reached, keeping the buffers.
    pub fn reset(&mut self, n: usize) {
        self.cost.clear();
        self.cost.resize(n, C::INFINITY);
        self.closed.clear();
        self.closed.resize(n, false);
        self.parent.clear();
        if self.track {
            self.parent.resize(n, NONE);
        }
        self.heap.clear();
    }

    /// Offers the start `v` at `cost`, queued at `cost` plus `estimate`: recorded when
    /// `v` is open and `cost` is less than its best so far (whether it was).
    pub fn push(&mut self, v: u32, cost: C, estimate: C) -> bool {
        let i = v as usize;
        let better = !self.closed[i] && cost < self.cost[i];
        if better {
            self.cost[i] = cost;
            if let Some(p) = self.parent.get_mut(i) {
                *p = NONE;
            }
            self.heap.push(Reverse((cost.plus(estimate).key(), v)));
        }
        better
    }

    /// Takes the open node of least key off the heap and closes it (`None` when none is left).
    #[inline]
    pub fn pop(&mut self) -> Option<u32> {
        while let Some(Reverse((_, u))) = self.heap.pop() {
            let closed = &mut self.closed[u as usize];
            if !*closed {
                *closed = true;
                return Some(u);
            }
        }
        None
    }

    /// Relaxes the edges out of `u`: `successors(u, cost of u, edges)` offers each.
    #[inline]
    pub fn expand<H, S>(&mut self, u: u32, heuristic: &mut H, mut successors: S)
    where
        H: FnMut(u32) -> C,
        S: FnMut(u32, C, &mut Edges<'_, C, H>),
    {
        let du = self.cost[u as usize];
        let mut edges = Edges {
            from: u,
            cost: &mut self.cost,
            parent: &mut self.parent,
            closed: &self.closed,
            heap: &mut self.heap,
            heuristic,
        };
        successors(u, du, &mut edges);
    }

    /// Runs the search from its starts until `success` holds for a node taken off the
    /// heap (that node, not expanded) or nothing is left open (`None`). `heuristic(v)`
    /// estimates the cost from `v` on (zero for Dijkstra; A* finds a cheapest way when it
    /// never overestimates).
    pub fn run<H, S, G>(&mut self, mut heuristic: H, mut successors: S, mut success: G) -> Option<u32>
    where
        H: FnMut(u32) -> C,
        S: FnMut(u32, C, &mut Edges<'_, C, H>),
        G: FnMut(u32) -> bool,
    {
        while let Some(u) = self.pop() {
            if success(u) {
                return Some(u);
            }
            self.expand(u, &mut heuristic, &mut successors);
        }
        None
    }

    /// The best cost of `v` so far ([`Cost::INFINITY`] when not reached); final once closed.
    #[inline]
    pub fn cost(&self, v: u32) -> C {
        self.cost[v as usize]
    }

    /// The best cost of every node so far.
    #[inline]
    pub fn costs(&self) -> &[C] {
        &self.cost
    }

    /// The costs, taken out.
    pub fn into_costs(self) -> Vec<C> {
        self.cost
    }

    /// Whether `v` is closed (its cost final).
    #[inline]
    pub fn is_closed(&self, v: u32) -> bool {
        self.closed[v as usize]
    }

    /// The parent of `v` on its best way ([`NONE`] for a start, a node not reached, or
    /// when the search keeps no parents).
    pub fn parent(&self, v: u32) -> u32 {
        self.parent.get(v as usize).copied().unwrap_or(NONE)
    }

    /// The nodes from a start to `v` along the parents (`v` alone without parents).
    pub fn path(&self, v: u32) -> Vec<u32> {
        let mut chain = Vec::new();
        let mut x = v;
        while x != NONE {
            chain.push(x);
            x = self.parent(x);
        }
        chain.reverse();
        chain
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A random directed graph of `n` nodes, about `deg` edges out of each, weights 1..=20.
    fn graph(seed: u64, n: usize, deg: usize) -> Vec<Vec<(u32, u64)>> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                (0..rng.gen_range(0..=2 * deg)).map(|_| (rng.gen_range(0..n as u32), rng.gen_range(1..=20))).collect()
            })
            .collect()
    }

    #[test]
    fn dijkstra_costs_match_the_pathfinding_crate() {
        for seed in 0..30 {
            let g = graph(seed, 60, 3);
            let mut s = BestFirst::with_parents(g.len());
            s.push(0, 0u64, 0);
            assert_eq!(
                s.run(
                    |_| 0,
                    |u, du, e| {
                        for &(v, w) in &g[u as usize] {
                            e.relax(v, du + w);
                        }
                    },
                    |_| false,
                ),
                None
            );
            let theirs = pathfinding::directed::dijkstra::dijkstra_all(&0u32, |&u| g[u as usize].clone());
            for v in 0..g.len() as u32 {
                let want = if v == 0 { Some(0) } else { theirs.get(&v).map(|&(_, c)| c) };
                let got = s.is_closed(v).then(|| s.cost(v));
                assert_eq!(got, want, "seed {seed} node {v}");
                if let Some(c) = got {
                    // the parents give a way of that cost
                    let p = s.path(v);
                    assert_eq!(p[0], 0);
                    let along: u64 = p
                        .windows(2)
                        .map(|w| g[w[0] as usize].iter().filter(|e| e.0 == w[1]).map(|e| e.1).min().unwrap())
                        .sum();
                    assert_eq!(along, c);
                }
            }
        }
    }

    #[test]
    fn astar_on_a_grid_matches_the_pathfinding_crate() {
        // a 12 x 12 grid with random walls, 8 moves (10 straight, 14 diagonal), octile heuristic
        let n = 12i32;
        for seed in 0..20 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let wall: Vec<bool> = (0..n * n).map(|k| k != 0 && k != n * n - 1 && rng.gen_bool(0.25)).collect();
            let succ = |k: i32| {
                let (i, j) = (k % n, k / n);
                let mut out = Vec::new();
                for (di, dj) in [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)] {
                    let (a, c) = (i + di, j + dj);
                    if a >= 0 && c >= 0 && a < n && c < n && !wall[(c * n + a) as usize] {
                        out.push((c * n + a, if di != 0 && dj != 0 { 14u64 } else { 10 }));
                    }
                }
                out
            };
            let goal = n * n - 1;
            let h = |k: i32| {
                let (dx, dy) = ((goal % n - k % n).unsigned_abs() as u64, (goal / n - k / n).unsigned_abs() as u64);
                10 * dx.max(dy) + 4 * dx.min(dy)
            };
            let theirs = pathfinding::directed::astar::astar(&0, |&k| succ(k), |&k| h(k), |&k| k == goal);
            let mut s = BestFirst::with_parents((n * n) as usize);
            s.push(0, 0u64, h(0));
            let found = s.run(
                |v| h(v as i32),
                |u, du, e| {
                    for (v, w) in succ(u as i32) {
                        e.relax(v as u32, du + w);
                    }
                },
                |u| u as i32 == goal,
            );
            assert_eq!(found.map(|g| s.cost(g)), theirs.as_ref().map(|t| t.1), "seed {seed}");
            if found.is_some() {
                // the parents give a way of that cost
                let p = s.path(goal as u32);
                let along: u64 =
                    p.windows(2).map(|w| succ(w[0] as i32).into_iter().find(|e| e.0 == w[1] as i32).unwrap().1).sum();
                assert_eq!((p[0], along), (0, s.cost(goal as u32)));
            }
        }
    }

    #[test]
    fn a_resumed_search_settles_as_one_run_does() {
        let g = graph(7, 80, 3);
        let zero: fn(u32) -> u64 = |_| 0;
        let succ = |u: u32, du: u64, e: &mut Edges<'_, u64, fn(u32) -> u64>| {
            for &(v, w) in &g[u as usize] {
                e.relax(v, du + w);
            }
        };
        let mut whole = BestFirst::new(g.len());
        whole.push(0, 0u64, 0);
        let mut order = Vec::new();
        whole.run(zero, succ, |u| {
            order.push(u);
            false
        });
        // resumed: asked for one node at a time, each query running until it is closed
        let mut part = BestFirst::new(g.len());
        part.push(0, 0u64, 0);
        let mut zero = zero;
        let mut popped = Vec::new();
        for target in [5u32, 3, 70, 5, 0, 41] {
            while !part.is_closed(target) {
                let Some(u) = part.pop() else { break };
                popped.push(u);
                part.expand(u, &mut zero, succ);
            }
        }
        assert_eq!(popped[..], order[..popped.len()]);
        for v in 0..g.len() as u32 {
            if part.is_closed(v) {
                assert_eq!(part.cost(v), whole.cost(v));
            }
        }
        // without parents the path is the node alone, and the costs come out
        assert_eq!(part.path(3), vec![3]);
        assert_eq!(part.into_costs().len(), g.len());
    }

    #[test]
    fn ties_come_out_by_index_and_a_lazy_check_runs_only_on_improvement() {
        // 0 -> 3, 2, 1 all at cost 1: taken off as 1, 2, 3 whatever the order offered
        let mut s = BestFirst::new(4);
        s.push(0, 0.0f64, 0.0);
        let mut checks = 0;
        let mut order = Vec::new();
        s.run(
            |_| 0.0,
            |u, du, e| {
                for v in [3u32, 2, 1, 0, 2] {
                    if u == 0 && e.improves(v, du + 1.0) {
                        checks += 1;
                        e.set(v, du + 1.0);
                    }
                }
            },
            |u| {
                order.push(u);
                false
            },
        );
        assert_eq!(order, vec![0, 1, 2, 3]);
        // 0 is closed and the second offer of 2 is no cheaper: three checks
        assert_eq!(checks, 3);
        assert_eq!(s.costs(), &[0.0, 1.0, 1.0, 1.0]);
        // a start offered again at no less cost is refused; reset clears everything
        assert!(!s.push(1, 1.0, 0.0));
        s.reset(2);
        assert_eq!(s.costs(), &[f64::INFINITY, f64::INFINITY]);
        assert!(s.push(1, 1.0, 0.0));
    }

    #[test]
    fn the_float_key_orders_as_total_cmp() {
        let xs = [-f64::INFINITY, -2.5, -0.0, 0.0, 1e-300, 0.1, 2.5, 1e300, f64::INFINITY];
        for a in xs {
            for b in xs {
                assert_eq!(a.key().cmp(&b.key()), a.total_cmp(&b), "{a} {b}");
                if a >= 0.0 && b >= 0.0 && a.is_sign_positive() && b.is_sign_positive() {
                    assert_eq!(a.key().cmp(&b.key()), a.to_bits().cmp(&b.to_bits()));
                }
            }
        }
        assert_eq!(u64::MAX.plus(3), u64::MAX);
    }
}
