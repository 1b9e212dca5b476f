//! The body lattice's A*: the `pathfinding` crate's order over flat per-cell blocks of states.
//!
//! States live in blocks, one per lattice point touched, each holding every (axis,
//! configuration) of that point: a lookup is two array reads, no hashing.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// No entry.
pub(crate) const NONE: u32 = u32::MAX;

/// Most lattice points a dense cell index covers; a larger lattice hashes its points.
const MAX_DENSE: usize = 8_000_000;

/// Values of type `T` per (lattice point, slot), a block of `block` slots allocated for
/// each point the first time one of its slots is written.
#[derive(Clone, Debug)]
pub(crate) struct Blocks<T: Copy> {
    i0: i64,
    j0: i64,
    nx: usize,
    ny: usize,
    /// Per point of the dense range: its block's first item plus one, or 0 (zeroed
    /// memory, which the allocator hands out without writing it).
    dense: Vec<u32>,
    /// The dense index's entries that hold a block (to clear them for another search).
    cells: Vec<u32>,
    /// The blocks of points when the range is too large to index densely.
    sparse: HashMap<(i32, i32), u32>,
    block: usize,
    items: Vec<T>,
    empty: T,
}

/// Blocks over no points, holding no memory (to [`Blocks::reset`] over a range).
impl<T: Copy + Default> Default for Blocks<T> {
    fn default() -> Self {
        let (dense, cells, items) = (Vec::new(), Vec::new(), Vec::new());
        Blocks {
            i0: 0,
            j0: 0,
            nx: 0,
            ny: 0,
            dense,
            cells,
            sparse: HashMap::new(),
            block: 1,
            items,
            empty: T::default(),
        }
    }
}

impl<T: Copy> Blocks<T> {
    /// Blocks of `block` slots for the points `i0..=i1` x `j0..=j1`, each slot `empty`
    /// until written.
    #[cfg(test)]
    pub fn new(i0: i64, i1: i64, j0: i64, j1: i64, block: usize, empty: T) -> Self
    where
        T: Default,
    {
        let mut b = Blocks::default();
        b.reset(i0, i1, j0, j1, block, empty);
        b
    }

    /// These blocks emptied and laid over the points `i0..=i1` x `j0..=j1`, `block` slots
    /// a point, each slot `empty` until written. They keep their memory: only the dense
    /// entries that held a block are cleared.
    pub fn reset(&mut self, i0: i64, i1: i64, j0: i64, j1: i64, block: usize, empty: T) {
        let (nx, ny) = ((i1 - i0 + 1).max(0) as usize, (j1 - j0 + 1).max(0) as usize);
        for &c in &self.cells {
            self.dense[c as usize] = 0;
        }
        self.cells.clear();
        let n = nx.saturating_mul(ny);
        if n > MAX_DENSE {
            self.dense = Vec::new();
        } else if n > self.dense.len() {
            self.dense = vec![0; n];
        }
        (self.i0, self.j0, self.nx, self.ny, self.block, self.empty) = (i0, j0, nx, ny, block, empty);
        self.sparse.clear();
        self.items.clear();
    }

    /// The point's place in the dense index (`None`: outside it, or hashed).
    #[inline]
    fn cell(&self, i: i32, j: i32) -> Option<usize> {
        let (x, y) = (i as i64 - self.i0, j as i64 - self.j0);
        (!self.dense.is_empty() && x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny)
            .then(|| y as usize * self.nx + x as usize)
    }

    /// The first item of the point's block, if it has one.
    #[inline]
    fn first(&self, i: i32, j: i32) -> Option<usize> {
        match self.cell(i, j) {
            Some(c) => self.dense[c].checked_sub(1).map(|b| b as usize),
            None => self.sparse.get(&(i, j)).map(|&b| b as usize),
        }
    }

    /// The value at slot `s` of point (`i`, `j`).
    #[cfg(test)]
    pub fn get(&self, i: i32, j: i32, s: usize) -> T {
        match self.first(i, j) {
            Some(b) if s < self.block => self.items[b + s],
            _ => self.empty,
        }
    }

    /// The value at slot `s` of point (`i`, `j`), to write (its block allocated if need be).
    #[inline]
    pub fn get_mut(&mut self, i: i32, j: i32, s: usize) -> &mut T {
        let b = match self.first(i, j) {
            Some(b) => b,
            None => {
                let b = self.items.len();
                self.items.resize(b + self.block, self.empty);
                match self.cell(i, j) {
                    Some(c) => {
                        self.dense[c] = b as u32 + 1;
                        self.cells.push(c as u32);
                    }
                    None => {
                        self.sparse.insert((i, j), b as u32);
                    }
                }
                b
            }
        };
        &mut self.items[b + s.min(self.block - 1)]
    }
}

/// A queued state: pathfinding's `SmallestCostHolder`, the least estimate first and, among
/// equal estimates, the larger cost so far (deeper) first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Holder {
    estimate: u64,
    cost: u64,
    index: u32,
}

impl Holder {
    /// The order as one number, the greater the later: the estimate, then the cost
    /// so far, reversed.
    #[inline]
    fn rank(&self) -> u128 {
        ((self.estimate as u128) << 64) | (u64::MAX - self.cost) as u128
    }
}

impl Ord for Holder {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        other.rank().cmp(&self.rank())
    }
}

impl PartialOrd for Holder {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }

    #[inline]
    fn le(&self, other: &Self) -> bool {
        other.rank() <= self.rank()
    }
}

/// One reached state: the state, its parent's index and its best cost so far.
#[derive(Clone, Copy, Debug)]
struct Reached<N> {
    node: N,
    parent: u32,
    cost: u64,
}

/// An A* over states that [`Astar::run`]'s `locate` places in [`Blocks`], in exactly the
/// order of `pathfinding::directed::astar::astar` (the same heap, the same pushes): the
/// same path for the same closures.
pub(crate) struct Astar<N: Copy> {
    index: Blocks<u32>,
    reached: Vec<Reached<N>>,
}

/// A search over no points, holding no memory (to [`Astar::reset`] over a range).
impl<N: Copy> Default for Astar<N> {
    fn default() -> Self {
        Astar { index: Blocks::default(), reached: Vec::new() }
    }
}

impl<N: Copy> Astar<N> {
    /// A search whose states lie on the points `i0..=i1` x `j0..=j1`, `block` slots a point.
    #[cfg(test)]
    pub fn new(i0: i64, i1: i64, j0: i64, j1: i64, block: usize) -> Self {
        let mut a = Astar::default();
        a.reset(i0, i1, j0, j1, block);
        a
    }

    /// This search emptied for states on the points `i0..=i1` x `j0..=j1`, `block` slots a
    /// point, keeping its memory.
    pub fn reset(&mut self, i0: i64, i1: i64, j0: i64, j1: i64, block: usize) {
        self.index.reset(i0, i1, j0, j1, block, NONE);
        self.reached.clear();
    }

    /// The least-cost path from `start` to a state where `success` holds, and its cost.
    /// `locate(n)` gives a state's point and slot; `successors(n, out)` pushes each move's
    /// end and cost into `out`; `heuristic` never overestimates the cost to go.
    pub fn run(
        &mut self,
        start: N,
        mut locate: impl FnMut(&N) -> (i32, i32, usize),
        mut successors: impl FnMut(&N, &mut Vec<(N, u64)>),
        mut heuristic: impl FnMut(&N) -> u64,
        mut success: impl FnMut(&N) -> bool,
    ) -> Option<(Vec<N>, u64)> {
        let mut heap = BinaryHeap::new();
        heap.push(Holder { estimate: 0, cost: 0, index: 0 });
        let (i, j, s) = locate(&start);
        *self.index.get_mut(i, j, s) = 0;
        self.reached.push(Reached { node: start, parent: NONE, cost: 0 });
        let mut out = Vec::new();
        while let Some(Holder { cost, index, .. }) = heap.pop() {
            let r = self.reached[index as usize];
            if success(&r.node) {
                return Some((self.path(index), cost));
            }
            if cost > r.cost {
                continue;
            }
            out.clear();
            successors(&r.node, &mut out);
            for &(next, step) in &out {
                let new_cost = cost.saturating_add(step);
                let (i, j, s) = locate(&next);
                let slot = self.index.get_mut(i, j, s);
                let n = if *slot == NONE {
                    *slot = self.reached.len() as u32;
                    self.reached.push(Reached { node: next, parent: index, cost: new_cost });
                    *slot
                } else if self.reached[*slot as usize].cost > new_cost {
                    let n = *slot;
                    let e = &mut self.reached[n as usize];
                    (e.parent, e.cost) = (index, new_cost);
                    n
                } else {
                    continue;
                };
                let h = heuristic(&next);
                heap.push(Holder { estimate: new_cost.saturating_add(h), cost: new_cost, index: n });
            }
        }
        None
    }

    /// The states from the start to the one at `index`.
    fn path(&self, mut index: u32) -> Vec<N> {
        let mut path = Vec::new();
        while index != NONE {
            let r = &self.reached[index as usize];
            path.push(r.node);
            index = r.parent;
        }
        path.reverse();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of 4-connected points with walls, searched by this A* and by pathfinding's.
    #[test]
    fn the_same_paths_as_pathfinding_on_a_grid_with_walls() {
        let wall = |i: i32, j: i32| (i == 5 && j != 7) || (j == 3 && (2..9).contains(&i)) || !(0..12).contains(&i);
        let wall = move |i: i32, j: i32| wall(i, j) || !(0..12).contains(&j);
        let succ = |&(i, j): &(i32, i32)| {
            [(1, 0, 10), (-1, 0, 10), (0, 1, 10), (0, -1, 10), (1, 1, 14), (-1, 1, 14), (1, -1, 14), (-1, -1, 14)]
                .into_iter()
                .map(move |(di, dj, c)| ((i + di, j + dj), c))
                .filter(|&((a, b), _)| !wall(a, b))
                .collect::<Vec<_>>()
        };
        let h = |&(i, j): &(i32, i32)| 10 * ((i - 10).abs().max((j - 1).abs()) as u64);
        let theirs = pathfinding::directed::astar::astar(&(1, 1), succ, h, |&n| n == (10, 1)).unwrap();
        let mut a = Astar::new(0, 11, 0, 11, 1);
        let ours = a.run((1, 1), |&(i, j)| (i, j, 0), |n, out| out.extend(succ(n)), h, |&n| n == (10, 1)).unwrap();
        assert_eq!(ours, theirs);
    }

    #[test]
    fn blocks_keep_their_values_densely_and_sparsely() {
        for (lo, hi) in [(0, 10), (0, 4_000)] {
            let mut b = Blocks::new(lo, hi, lo, hi, 3, 0u32);
            *b.get_mut(2, 3, 1) = 7;
            *b.get_mut(hi as i32, hi as i32, 2) = 9;
            assert_eq!((b.get(2, 3, 1), b.get(2, 3, 0), b.get(hi as i32, hi as i32, 2)), (7, 0, 9));
            assert_eq!(b.get(-5, 2, 0), 0);
            // emptied over another range: nothing written before is left, and the
            // blocks work there as new ones do
            b.reset(lo - 3, hi + 5, lo - 1, hi, 2, 4);
            assert_eq!((b.get(2, 3, 1), b.get(hi as i32, hi as i32, 1)), (4, 4));
            *b.get_mut(hi as i32 + 5, lo as i32 - 1, 1) = 8;
            *b.get_mut(2, 3, 0) = 6;
            assert_eq!((b.get(hi as i32 + 5, lo as i32 - 1, 1), b.get(2, 3, 0), b.get(2, 3, 1)), (8, 6, 4));
        }
    }

    /// A search run again after a reset finds what a new one finds.
    #[test]
    fn a_reset_search_finds_what_a_new_one_does() {
        let succ = |&(i, j): &(i32, i32), out: &mut Vec<((i32, i32), u64)>| {
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (a, b) = (i + di, j + dj);
                if (0..10).contains(&a) && (0..10).contains(&b) && !(a == 4 && b < 8) {
                    out.push(((a, b), 1));
                }
            }
        };
        let mut a = Astar::new(0, 9, 0, 9, 1);
        let first = a.run((0, 0), |&(i, j)| (i, j, 0), succ, |_| 0, |&n| n == (9, 0));
        a.reset(-2, 9, 0, 12, 1);
        let again = a.run((0, 0), |&(i, j)| (i, j, 0), succ, |_| 0, |&n| n == (9, 0));
        let fresh = Astar::new(-2, 9, 0, 12, 1).run((0, 0), |&(i, j)| (i, j, 0), succ, |_| 0, |&n| n == (9, 0));
        assert_eq!(first.as_ref().map(|p| p.1), Some(25));
        assert_eq!(again, fresh);
        assert_eq!(again, first);
    }
}
