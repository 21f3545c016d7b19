//! Grid searches on an 8-connected grid: the distance-field A* of Section III-B and
//! Theta* (any-angle A* with line-of-sight parent shortcuts), plus Bresenham lines.

use super::lines::bresenham;
use std::cmp::Ordering;
// A 4-ary heap: with 8-byte entries four children share a cache line, and the searches
// ran 13-16 % faster than on std's binary heap (on the Table I maps).
use dary_heap::QuaternaryHeap;

/// What a search needs: the grid, which cells may be entered, and the field whose
/// closeness to obstacles the heuristic penalises.
pub struct SearchGrid<'a> {
    pub nx: usize,
    pub ny: usize,
    /// Cell size in metres (step costs are in metres).
    pub cell: f64,
    pub passable: &'a [bool],
}

/// The A* heuristic of Section III-B: h(P) = ‖P − P_e‖ + k·(r_F − F(P))^q, with F
/// clamped to [0, r_F]. Deliberately inadmissible: it steers the search away from
/// obstacles.
#[derive(Debug, Clone, Copy)]
pub struct FieldHeuristic<'a> {
    pub field: &'a [f32],
    pub k: f64,
    pub q: f64,
    pub r_f: f64,
}

/// A found path (cell indices from start to goal) and the explored set F_s: every cell
/// the search pushed or popped.
#[derive(Debug, Clone)]
pub struct SearchResult {
    pub path: Vec<usize>,
    pub explored: Vec<bool>,
    pub explored_count: usize,
}

/// An open-list entry in one 64-bit key: f's IEEE bits above the cell index. For
/// non-negative floats the bit patterns order like the values, so one integer comparison
/// orders by f and breaks ties by the smaller cell index, and an entry is 8 bytes (with
/// a separate index, or g as a second tie-break, it would be 16: the heap's sift moves
/// twice the memory, and the searches took 15-17 % longer).
#[derive(Clone, Copy, PartialEq, Eq)]
struct Open {
    key: u64,
}

impl Open {
    #[inline]
    fn new(f: f32, idx: usize) -> Self {
        Self {
            key: ((f.max(0.0).to_bits() as u64) << 32) | (idx as u32) as u64,
        }
    }

    #[inline]
    fn idx(self) -> usize {
        self.key as u32 as usize
    }
}

impl Ord for Open {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        // The heap is a max-heap: reverse for a min-heap on the key.
        other.key.cmp(&self.key)
    }
}
impl PartialOrd for Open {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

const NEIGHBOURS: [(isize, isize); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// Search record of one cell.
#[derive(Clone, Copy)]
struct Node {
    g: f32,
    h: f32,
    parent: u32,
    state: u8,
}

const UNSEEN: u8 = 0;
const OPEN: u8 = 1;
const CLOSED: u8 = 2;

impl SearchGrid<'_> {
    #[inline]
    fn ok(&self, x: isize, y: isize) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.nx
            && (y as usize) < self.ny
            && self
                .passable
                .get(y as usize * self.nx + x as usize)
                .copied()
                .unwrap_or(false)
    }

    #[inline]
    fn euclid(&self, a: usize, b: usize) -> f64 {
        let (dx, dy) = (
            (a % self.nx) as f64 - (b % self.nx) as f64,
            (a / self.nx) as f64 - (b / self.nx) as f64,
        );
        (dx * dx + dy * dy).sqrt() * self.cell
    }

    /// Neighbours of `i` that can be entered, with their step cost in metres. Diagonal
    /// steps must not cut a blocked corner.
    #[inline]
    fn for_neighbours(&self, i: usize, mut f: impl FnMut(usize, f64)) {
        let nx = self.nx;
        let x = i % nx;
        let y = i / nx;
        let diag = self.cell * std::f64::consts::SQRT_2;
        if x > 0 && y > 0 && x + 1 < nx && y + 1 < self.ny {
            // Interior: no bounds checks needed beyond the slice's own.
            let p = self.passable;
            let at = |k: usize| p.get(k).copied().unwrap_or(false);
            let (e, w, n, s) = (at(i + 1), at(i - 1), at(i + nx), at(i - nx));
            if e {
                f(i + 1, self.cell);
            }
            if w {
                f(i - 1, self.cell);
            }
            if n {
                f(i + nx, self.cell);
            }
            if s {
                f(i - nx, self.cell);
            }
            if n && e && at(i + nx + 1) {
                f(i + nx + 1, diag);
            }
            if n && w && at(i + nx - 1) {
                f(i + nx - 1, diag);
            }
            if s && e && at(i - nx + 1) {
                f(i - nx + 1, diag);
            }
            if s && w && at(i - nx - 1) {
                f(i - nx - 1, diag);
            }
            return;
        }
        let (x, y) = (x as isize, y as isize);
        for (dx, dy) in NEIGHBOURS {
            let (cx, cy) = (x + dx, y + dy);
            if !self.ok(cx, cy) {
                continue;
            }
            if dx != 0 && dy != 0 && !(self.ok(x + dx, y) && self.ok(x, y + dy)) {
                continue;
            }
            let cost = if dx != 0 && dy != 0 { diag } else { self.cell };
            f(cy as usize * nx + cx as usize, cost);
        }
    }

    fn walk_back(parent: &[u32], start: usize, goal: usize) -> Vec<usize> {
        let mut path = vec![goal];
        let mut cur = goal;
        while cur != start {
            cur = parent[cur] as usize;
            path.push(cur);
        }
        path.reverse();
        path
    }

    /// A* from `start` to `goal` with the distance-field heuristic. `None` when the goal
    /// cannot be reached (the open list runs dry: the search always terminates).
    pub fn astar(&self, start: usize, goal: usize, h: FieldHeuristic<'_>) -> Option<SearchResult> {
        astar_on::<_, true>(self, start, goal, h)
    }

    /// Theta* (Nash et al.): A* whose nodes take their grandparent as parent whenever it
    /// is in line of sight; Euclidean heuristic. Returns the any-angle waypoints as cell
    /// indices (start, turning points, goal).
    pub fn theta_star(&self, start: usize, goal: usize) -> Option<SearchResult> {
        let n = self.nx * self.ny;
        if start >= n || goal >= n || !self.passable[start] || !self.passable[goal] {
            return None;
        }
        let mut g = vec![f32::INFINITY; n];
        let mut parent = vec![u32::MAX; n];
        let mut state = vec![UNSEEN; n];
        let mut heap = QuaternaryHeap::with_capacity(4096);
        g[start] = 0.0;
        parent[start] = start as u32;
        state[start] = OPEN;
        heap.push(Open::new(self.euclid(start, goal) as f32, start));
        let mut explored_count = 1usize;
        while let Some(o) = heap.pop() {
            let cur = o.idx();
            if state[cur] == CLOSED {
                continue;
            }
            state[cur] = CLOSED;
            if cur == goal {
                let path = Self::walk_back(&parent, start, goal);
                let explored = state.iter().map(|&s| s != UNSEEN).collect();
                return Some(SearchResult {
                    path,
                    explored,
                    explored_count,
                });
            }
            let pc = parent[cur] as usize;
            let mut updates: [(usize, usize, f32); 8] = [(0, 0, 0.0); 8];
            let mut nu = 0;
            self.for_neighbours(cur, |nb, cost| {
                if state[nb] != CLOSED {
                    updates[nu] = (nb, 0, cost as f32);
                    nu += 1;
                }
            });
            for &(nb, _, cost) in &updates[..nu] {
                let (from, ng) = if pc != cur && self.line_of_sight(pc, nb) {
                    (pc, g[pc] + self.euclid(pc, nb) as f32)
                } else {
                    (cur, g[cur] + cost)
                };
                if ng < g[nb] {
                    if state[nb] == UNSEEN {
                        explored_count += 1;
                        state[nb] = OPEN;
                    }
                    g[nb] = ng;
                    parent[nb] = from as u32;
                    heap.push(Open::new(ng + self.euclid(nb, goal) as f32, nb));
                }
            }
        }
        None
    }

    /// Every Bresenham cell from a to b is passable.
    pub fn line_of_sight(&self, a: usize, b: usize) -> bool {
        bresenham(
            (a % self.nx, a / self.nx),
            (b % self.nx, b / self.nx),
            |c| {
                self.passable
                    .get(c.1 * self.nx + c.0)
                    .copied()
                    .unwrap_or(false)
            },
        )
    }
}

/// What A* needs of the cells it searches: how many there are, which may be entered,
/// their grid coordinates (for the heuristic's distance term), and their neighbours in
/// a fixed order with step costs.
pub(crate) trait Layout {
    fn cells(&self) -> usize;
    fn enterable(&self, i: usize) -> bool;
    fn coords(&self, i: usize) -> (usize, usize);
    fn cell_size(&self) -> f64;
    fn for_neighbours(&self, i: usize, f: impl FnMut(usize, f64));
}

impl Layout for SearchGrid<'_> {
    #[inline]
    fn cells(&self) -> usize {
        self.nx * self.ny
    }
    #[inline]
    fn enterable(&self, i: usize) -> bool {
        self.passable.get(i).copied().unwrap_or(false)
    }
    #[inline]
    fn coords(&self, i: usize) -> (usize, usize) {
        (i % self.nx, i / self.nx)
    }
    #[inline]
    fn cell_size(&self) -> f64 {
        self.cell
    }
    #[inline]
    fn for_neighbours(&self, i: usize, f: impl FnMut(usize, f64)) {
        SearchGrid::for_neighbours(self, i, f)
    }
}

/// The distance-field A* of Section III-B on any [`Layout`]; `h.field` is indexed like
/// the layout's cells. With `EXPLORED` false, `SearchResult::explored` comes back empty
/// (W_fin needs only the path; a compile-time switch, so that the search loop is the
/// same code either way).
pub(crate) fn astar_on<L: Layout, const EXPLORED: bool>(
    grid: &L,
    start: usize,
    goal: usize,
    h: FieldHeuristic<'_>,
) -> Option<SearchResult> {
    let n = grid.cells();
    if start >= n || goal >= n || !grid.enterable(start) || !grid.enterable(goal) {
        return None;
    }
    // One record per cell keeps g, h, parent and state in one cache line; h is
    // computed once per cell, on first use (the penalty's power and the square root
    // dominate otherwise).
    let mut node = vec![
        Node {
            g: f32::INFINITY,
            h: f32::NAN,
            parent: u32::MAX,
            state: UNSEEN
        };
        n
    ];
    let (gx, gy) = grid.coords(goal);
    let (gx, gy) = (gx as f64, gy as f64);
    let cell = grid.cell_size();
    let power = Power::of(h.q);
    let heur = |i: usize| -> f32 {
        let f = h.field.get(i).copied().unwrap_or(0.0) as f64;
        let gap = (h.r_f - f.clamp(0.0, h.r_f)).max(0.0);
        let pen = if h.k == 0.0 || gap == 0.0 {
            0.0
        } else {
            h.k * power.of_gap(gap)
        };
        let (x, y) = grid.coords(i);
        let (dx, dy) = (x as f64 - gx, y as f64 - gy);
        ((dx * dx + dy * dy).sqrt() * cell + pen) as f32
    };
    let mut heap = QuaternaryHeap::with_capacity(4096);
    node[start].g = 0.0;
    node[start].state = OPEN;
    node[start].h = heur(start);
    heap.push(Open::new(node[start].h, start));
    let mut explored_count = 1usize;
    while let Some(o) = heap.pop() {
        let cur = o.idx();
        if node[cur].state == CLOSED {
            continue;
        }
        node[cur].state = CLOSED;
        if cur == goal {
            let mut path = vec![goal];
            let mut c = goal;
            while c != start {
                c = node[c].parent as usize;
                path.push(c);
            }
            path.reverse();
            let explored = if EXPLORED {
                node.iter().map(|s| s.state != UNSEEN).collect()
            } else {
                Vec::new()
            };
            return Some(SearchResult {
                path,
                explored,
                explored_count,
            });
        }
        let gc = node[cur].g;
        grid.for_neighbours(cur, |nb, cost| {
            let rec = &mut node[nb];
            if rec.state == CLOSED {
                return;
            }
            let ng = gc + cost as f32;
            if ng < rec.g {
                if rec.state == UNSEEN {
                    explored_count += 1;
                    rec.state = OPEN;
                    rec.h = heur(nb);
                }
                rec.g = ng;
                rec.parent = cur as u32;
                heap.push(Open::new(ng + rec.h, nb));
            }
        });
    }
    None
}

/// x^q for the heuristic's penalty k·(r_F − F)^q, chosen once per search: when 2q is a
/// whole number up to 32 (the paper's q = 2.5 gives x²·√x) by multiplications and at most
/// one square root, which is several times cheaper than `powf` and equal to it within
/// rounding; any other q by `powf`.
#[derive(Debug, Clone, Copy)]
enum Power {
    Halves { whole: i32, half: bool },
    General(f64),
}

impl Power {
    fn of(q: f64) -> Self {
        let twice = 2.0 * q;
        if (0.0..=32.0).contains(&twice) && twice == twice.round() {
            let twice = twice as i32;
            Power::Halves {
                whole: twice / 2,
                half: twice % 2 == 1,
            }
        } else {
            Power::General(q)
        }
    }

    #[inline]
    fn of_gap(self, x: f64) -> f64 {
        match self {
            Power::Halves { whole, half } => {
                let p = x.powi(whole);
                if half {
                    p * x.sqrt()
                } else {
                    p
                }
            }
            Power::General(q) => x.powf(q),
        }
    }
}

/// The widest route from `start` to `goal` over the free cells (8-connected): the path
/// that maximises its smallest F_o. Returns that bottleneck and the cell where the path
/// attains it (`None` when the goal cannot be reached at all). A maximum-bottleneck
/// Dijkstra: cells leave the heap widest first, each with the best bottleneck of any
/// path to it. Used to say where a planning problem is too narrow.
pub fn widest_path(
    occupied: &[bool],
    f_o: &crate::map::DistanceField,
    start: usize,
    goal: usize,
) -> Option<(f64, usize)> {
    let (nx, ny) = (f_o.nx, f_o.ny);
    let n = nx * ny;
    let free = |i: usize| !occupied.get(i).copied().unwrap_or(true);
    if start >= n || goal >= n || !free(start) || !free(goal) {
        return None;
    }
    let width = |i: usize| f_o.values.get(i).copied().unwrap_or(0.0).max(0.0);
    let mut best = vec![-1.0f32; n];
    let mut parent = vec![u32::MAX; n];
    let mut done = vec![false; n];
    // Max-heap on (bottleneck bits, cell): non-negative f32 bits order as the values.
    let key = |b: f32, i: usize| (u64::from(b.to_bits()) << 32) | i as u64;
    let mut heap = QuaternaryHeap::with_capacity(4096);
    best[start] = width(start);
    parent[start] = start as u32;
    heap.push(key(best[start], start));
    while let Some(k) = heap.pop() {
        let i = (k & 0xffff_ffff) as usize;
        if done[i] {
            continue;
        }
        done[i] = true;
        if i == goal {
            break;
        }
        let (x, y) = ((i % nx) as isize, (i / nx) as isize);
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (-1, 1),
            (1, -1),
            (-1, -1),
        ] {
            let (xn, yn) = (x + dx, y + dy);
            if xn < 0 || yn < 0 || xn >= nx as isize || yn >= ny as isize {
                continue;
            }
            let j = yn as usize * nx + xn as usize;
            if done[j] || !free(j) {
                continue;
            }
            // As the searches: a diagonal step passes both side cells.
            let mut b = best[i].min(width(j));
            if dx != 0 && dy != 0 {
                let (sa, sb) = (y as usize * nx + xn as usize, yn as usize * nx + x as usize);
                if !(free(sa) && free(sb)) {
                    continue;
                }
                b = b.min(width(sa)).min(width(sb));
            }
            if b > best[j] {
                best[j] = b;
                parent[j] = i as u32;
                heap.push(key(b, j));
            }
        }
    }
    if !done[goal] {
        return None;
    }
    // Walk back to the cell where the path is narrowest.
    let (mut at, mut narrowest) = (goal, goal);
    while at != start {
        if width(at) < width(narrowest) {
            narrowest = at;
        }
        at = parent[at] as usize;
    }
    if width(start) < width(narrowest) {
        narrowest = start;
    }
    Some((f64::from(best[goal]), narrowest))
}
