//! Path planners behind one [`Planner`] interface: the proposed safe-corridor pipeline
//! (genAStar → optRecon → genCorridor → W_fin), plain distance-field A*, and Theta*.

mod bitrows;
mod boundary_field;
mod corridor;
mod corridor_grid;
mod grid_search;
mod layers;
mod lines;
mod proposed;
mod recon;
mod stats;

pub use corridor::{gen_corridor, prune_in_corridor, Corridor};
pub use corridor_grid::CorridorGrid;
pub use grid_search::{widest_path, FieldHeuristic, SearchGrid, SearchResult};
pub use lines::{bresenham, supercover};
pub use proposed::{Proposed, ProposedPlan};
pub use recon::{explored_ratio, opt_recon, turning_points, ReconParams};
pub use stats::{path_stats, PathStats};

use crate::map::{DistanceField, GridMap};
use crate::world::{PlannerSpec, World};
use grid_search::Layout;
use std::time::{Duration, Instant};

/// The three methods compared in Section IV-A.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    Proposed,
    AStar,
    ThetaStar,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::Proposed, Method::AStar, Method::ThetaStar];

    pub fn name(self) -> &'static str {
        match self {
            Method::Proposed => "proposed",
            Method::AStar => "astar",
            Method::ThetaStar => "theta_star",
        }
    }

    pub fn planner(self) -> &'static dyn Planner {
        match self {
            Method::Proposed => &Proposed,
            Method::AStar => &AStar,
            Method::ThetaStar => &ThetaStar,
        }
    }
}

/// Why no plan came out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("{what} at ({x:.2}, {y:.2}) is outside the map")]
    OutsideMap { what: &'static str, x: f64, y: f64 },
    #[error("{what} at ({x:.2}, {y:.2}) is {clearance:.2} m from an obstacle; {method} needs at least {needed:.2} m")]
    TooClose {
        method: &'static str,
        what: &'static str,
        x: f64,
        y: f64,
        clearance: f64,
        needed: f64,
    },
    #[error("{method}: no path from start to goal keeps {clearance:.2} m from obstacles ({explored} cells explored)")]
    NoPath {
        method: &'static str,
        clearance: f64,
        explored: usize,
    },
    #[error("no route leaves room for the formation: the widest route from start to goal narrows to {room:.2} m beyond d_min at ({x:.1}, {y:.1}), and the smallest formation the safety distance allows needs {needed:.2} m there (a corridor half-width of {width:.2} m, plus the grid's margin)")]
    TooNarrow {
        /// F_o − d_min at the narrowest place of the widest route.
        room: f64,
        /// d_min + this is the clearance the proposed searches require.
        needed: f64,
        /// F_u the smallest formation needs (`Problem::formation_width`).
        width: f64,
        x: f64,
        y: f64,
    },
}

/// One planning problem: the map, its obstacle distance field F_o, the parameters.
#[derive(Debug, Clone)]
pub struct Problem {
    pub map: GridMap,
    pub f_o: DistanceField,
    pub params: PlannerSpec,
    pub start: [f64; 2],
    pub goal: [f64; 2],
    /// Time spent rasterizing and in the distance transform.
    pub build_time: Duration,
    /// Formation radius at full size (for F_r of the baselines' corridors).
    pub r_max: f64,
    /// The corridor half-width F_u the smallest formation needs: at its smallest scale
    /// (the UAVs' safety distance over the closest pair at full size) its radius is
    /// scale·r_max, and genFormation's F_r = c·F_u/r_max reaches that scale at
    /// F_u = scale·r_max/c. The proposed method only returns routes that leave it.
    pub formation_width: f64,
    /// F_o as genAStar's cost reads it, when it differs from `f_o` (on a sensed map:
    /// unknown cells at the clearance the known free cells have on average, so that
    /// unseen ground is not cheaper than seen ground of the same forest).
    pub search_field: Option<DistanceField>,
    /// Where the grid's margins leave W_fin no room, make a last attempt that counts the
    /// corridor's room as F_o − d_min (see `proposed.rs`, decision 075). On for a map
    /// known in advance and for the replanner's searches on the sensed map (decision
    /// 084: one rule for room, in flight too); off for the first plan across a map not
    /// yet seen, which has no obstacle to leave room from.
    pub exact_room_fallback: bool,
}

/// Margins (in cells) that keep each stage of the proposed method consistent with the
/// next. The fitted trajectory is checked at points at most a quarter cell apart, so it
/// keeps F_u ≥ formation width + [`FIT_MARGIN_CELLS`] there and no point between dips
/// below the width. W_fin keeps [`W_FIN_MARGIN_CELLS`] on its cells: F_u is sampled
/// bilinearly, and a point between two path cells also weighs the cells beside them (up
/// to a cell lower, half the weight), so the fitting nodes on W_fin's segments keep the
/// fit's floor (the fit drops a sampled node that does not).
/// genAStar and optRecon first keep F_o ≥ d_min + width + W_FIN_MARGIN_CELLS, which
/// usually leaves W_fin its room; since F_u of a cell is more than F_o − d_min − √2
/// cells (the boundary lies next to a cell with F_o < d_min), the second attempt with
/// [`ROUTE_MARGIN_CELLS`] always does.
pub const FIT_MARGIN_CELLS: f64 = 0.2;
const W_FIN_MARGIN_CELLS: f64 = 0.7;
const ROUTE_MARGIN_CELLS: f64 = W_FIN_MARGIN_CELLS + std::f64::consts::SQRT_2;

impl Problem {
    /// Rasterize the world and compute F_o (clamped at r_F).
    pub fn from_world(world: &World) -> Self {
        let t0 = Instant::now();
        let map = GridMap::rasterize(world);
        let f_o = DistanceField::from_seeds(
            map.nx,
            map.ny,
            map.cell,
            world.spec.planner.r_f,
            &map.occupied,
        );
        let m = &world.spec.mission;
        let mut pb = Self::on_map(world, map, f_o, [m.start.0, m.start.1]);
        pb.build_time = t0.elapsed();
        pb
    }

    /// The world's problem on a map with no obstacle in it (a world whose obstacles are
    /// to be sensed: everything unknown counts as free).
    pub fn unknown(world: &World) -> Self {
        let (w, h) = world.spec.map.size;
        let cell = world.spec.map.cell;
        let map = GridMap::empty(
            ((w / cell).ceil() as usize).max(1),
            ((h / cell).ceil() as usize).max(1),
            cell,
        );
        let f_o =
            DistanceField::from_seeds(map.nx, map.ny, cell, world.spec.planner.r_f, &map.occupied);
        let m = &world.spec.mission;
        Self {
            exact_room_fallback: false,
            ..Self::on_map(world, map, f_o, [m.start.0, m.start.1])
        }
    }

    /// The world's planning problem on a given map and F_o (a sensed map), from `start`
    /// to the world's goal.
    pub fn on_map(world: &World, map: GridMap, f_o: DistanceField, start: [f64; 2]) -> Self {
        let m = &world.spec.mission;
        let f = &world.spec.formation;
        let smallest_scale = f.safety_distance / world.formation.min_follower_distance();
        Self {
            map,
            f_o,
            params: world.spec.planner.clone(),
            start,
            goal: [m.goal.0, m.goal.1],
            build_time: Duration::ZERO,
            r_max: f.r_max,
            formation_width: smallest_scale * f.r_max / world.spec.planner.c,
            search_field: None,
            exact_room_fallback: true,
        }
    }

    /// The clearance from obstacles genAStar and optRecon keep when the first corridor
    /// left W_fin no room: d_min, the smallest formation's corridor half-width, and a
    /// margin that guarantees the room.
    pub fn route_clearance(&self) -> f64 {
        self.params.d_min + self.formation_width + ROUTE_MARGIN_CELLS * self.map.cell
    }

    /// The clearance of the first attempt: d_min, the formation's half-width and W_fin's
    /// own margin (F_u is usually within half a cell of F_o − d_min along a route).
    pub fn route_clearance_tight(&self) -> f64 {
        self.params.d_min + self.formation_width + W_FIN_MARGIN_CELLS * self.map.cell
    }

    /// The F_u floor of W_fin.
    pub fn w_fin_floor(&self) -> f64 {
        self.formation_width + W_FIN_MARGIN_CELLS * self.map.cell
    }

    /// The F_u floor of the fitted trajectory's checked points.
    pub fn fit_floor(&self) -> f64 {
        self.formation_width + FIT_MARGIN_CELLS * self.map.cell
    }

    /// Why no route clears `need`: the widest route's narrowest place (or plain `NoPath`
    /// when not even d_min can be kept).
    fn too_narrow(&self, s: usize, g: usize, need: f64) -> PlanError {
        let no_path = PlanError::NoPath {
            method: "proposed",
            clearance: self.params.d_min,
            explored: 0,
        };
        let Some((room, at)) = grid_search::widest_path(&self.map.occupied, &self.f_o, s, g) else {
            return no_path;
        };
        let room = room - self.params.d_min;
        if room < 0.0 {
            return no_path;
        }
        let [x, y] = self.map.center(self.map.cell_at(at));
        PlanError::TooNarrow {
            room,
            needed: need - self.params.d_min,
            width: self.formation_width,
            x,
            y,
        }
    }

    fn endpoint(
        &self,
        method: Method,
        what: &'static str,
        p: [f64; 2],
        needed: f64,
    ) -> Result<usize, PlanError> {
        let c = self.map.cell_of(p).ok_or(PlanError::OutsideMap {
            what,
            x: p[0],
            y: p[1],
        })?;
        let i = self.map.index(c);
        let clearance = self.f_o.values.get(i).copied().unwrap_or(0.0) as f64;
        if clearance < needed || self.map.occupied.get(i).copied().unwrap_or(true) {
            return Err(PlanError::TooClose {
                method: method.name(),
                what,
                x: p[0],
                y: p[1],
                clearance,
                needed,
            });
        }
        Ok(i)
    }

    /// Cells with F_o ≥ `clearance` (and never an occupied cell).
    pub fn passable(&self, clearance: f64) -> Vec<bool> {
        let c = (clearance.min(self.params.r_f)) as f32;
        self.f_o
            .values
            .iter()
            .zip(&self.map.occupied)
            .map(|(&f, &o)| !o && f >= c)
            .collect()
    }

    fn grid<'a>(&self, passable: &'a [bool]) -> SearchGrid<'a> {
        SearchGrid {
            nx: self.map.nx,
            ny: self.map.ny,
            cell: self.map.cell,
            passable,
        }
    }

    /// A* from `s` to `goal` inside R_s with F_u in the heuristic (W_fin), run on the
    /// corridor's compact layout ([`CorridorGrid`]): the search's per-cell arrays then
    /// cover the corridor's row spans, not the map. The same search as on the whole map
    /// (distances are translation invariant, neighbour order is unchanged); the path is
    /// in map cell indices.
    fn search_in_corridor(&self, c: &Corridor, s: usize, goal: usize) -> Option<Vec<usize>> {
        let nx = self.map.nx;
        let grid = CorridorGrid::new(c, self.w_fin_floor() as f32)?;
        let (ls, lg) = (
            grid.index(s % nx, s / nx)?,
            grid.index(goal % nx, goal / nx)?,
        );
        let h = FieldHeuristic {
            field: &grid.f_u,
            k: self.params.k,
            q: self.params.q,
            r_f: c.f_u.clamp as f64,
        };
        let found = grid_search::astar_on::<_, false>(&grid, ls, lg, h)?;
        Some(
            found
                .path
                .iter()
                .map(|&i| {
                    let (x, y) = grid.coords(i);
                    y * nx + x
                })
                .collect(),
        )
    }

    fn heuristic<'a>(&self, field: &'a DistanceField, r_f: f64) -> FieldHeuristic<'a> {
        FieldHeuristic {
            field: &field.values,
            k: self.params.k,
            q: self.params.q,
            r_f,
        }
    }

    /// Cell indices to metres (cell centres), with the exact start and goal in place of
    /// the centres of the first and last cell.
    fn to_points(&self, cells: &[usize]) -> Vec<[f64; 2]> {
        let mut pts: Vec<[f64; 2]> = cells
            .iter()
            .map(|&i| self.map.center(self.map.cell_at(i)))
            .collect();
        if let Some(first) = pts.first_mut() {
            *first = self.start;
        }
        if let Some(last) = pts.last_mut() {
            *last = self.goal;
        }
        pts
    }
}

/// Timing of one named stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    pub name: &'static str,
    pub time: Duration,
}

/// The intermediate products of the proposed pipeline.
#[derive(Debug, Clone)]
pub struct ProposedDetail {
    /// W_ini: sparse A* waypoints (cell indices).
    pub w_ini: Vec<usize>,
    /// W_opt: after LOS reconnection.
    pub w_opt: Vec<usize>,
    /// W_fin as A* found it inside R_s, before pruning (dense cells).
    pub w_fin_raw: Vec<usize>,
    pub corridor: Corridor,
    /// The corridor's F_u counts the true clearance beyond d_min: the plan came from the
    /// last attempt, the one a route the smallest formation fits is never refused by
    /// (decision 075).
    pub exact_room: bool,
}

/// A plan: waypoints plus diagnostics.
#[derive(Debug, Clone)]
pub struct PlanOutput {
    pub method: Method,
    /// Final sparse waypoints in metres (start and goal exact).
    pub waypoints: Vec<[f64; 2]>,
    /// The dense path: every grid cell from start to goal, 8-connected.
    pub cells: Vec<usize>,
    /// Explored set F_s of the search (of the first search, for the proposed method).
    pub explored: Vec<bool>,
    pub explored_count: usize,
    pub stages: Vec<Stage>,
    pub detail: Option<ProposedDetail>,
}

impl PlanOutput {
    pub fn total_time(&self) -> Duration {
        self.stages.iter().map(|s| s.time).sum()
    }
}

/// A path planner on a [`Problem`].
pub trait Planner: Sync {
    fn method(&self) -> Method;
    fn plan(&self, problem: &Problem) -> Result<PlanOutput, PlanError>;
}

/// Dense cells of a polyline of cells (Bresenham between consecutive waypoints).
pub fn densify(nx: usize, waypoints: &[usize]) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    if let [only] = waypoints {
        out.push(*only);
    }
    for w in waypoints.windows(2) {
        bresenham((w[0] % nx, w[0] / nx), (w[1] % nx, w[1] / nx), |c| {
            let i = c.1 * nx + c.0;
            if out.last() != Some(&i) {
                out.push(i);
            }
            true
        });
    }
    out
}

/// Plain A* with the distance-field heuristic on cells with F_o ≥ d_min.
pub struct AStar;

impl Planner for AStar {
    fn method(&self) -> Method {
        Method::AStar
    }

    fn plan(&self, pb: &Problem) -> Result<PlanOutput, PlanError> {
        let t0 = Instant::now();
        let need = pb.params.d_min;
        let s = pb.endpoint(Method::AStar, "start", pb.start, need)?;
        let g = pb.endpoint(Method::AStar, "goal", pb.goal, need)?;
        let passable = pb.passable(need);
        let r = pb
            .grid(&passable)
            .astar(s, g, pb.heuristic(&pb.f_o, pb.params.r_f))
            .ok_or(PlanError::NoPath {
                method: "astar",
                clearance: need,
                explored: 0,
            })?;
        let sparse = turning_points(&r.path, pb.map.nx);
        Ok(PlanOutput {
            method: Method::AStar,
            waypoints: pb.to_points(&sparse),
            cells: r.path,
            explored: r.explored,
            explored_count: r.explored_count,
            stages: vec![Stage {
                name: "astar",
                time: t0.elapsed(),
            }],
            detail: None,
        })
    }
}

/// Theta* on the map with obstacles inflated by `theta_inflation`.
pub struct ThetaStar;

impl Planner for ThetaStar {
    fn method(&self) -> Method {
        Method::ThetaStar
    }

    fn plan(&self, pb: &Problem) -> Result<PlanOutput, PlanError> {
        let t0 = Instant::now();
        let need = pb.params.theta_inflation;
        let s = pb.endpoint(Method::ThetaStar, "start", pb.start, need)?;
        let g = pb.endpoint(Method::ThetaStar, "goal", pb.goal, need)?;
        let passable = pb.passable(need);
        let t_inflate = t0.elapsed();
        let r = pb
            .grid(&passable)
            .theta_star(s, g)
            .ok_or(PlanError::NoPath {
                method: "theta_star",
                clearance: need,
                explored: 0,
            })?;
        let cells = densify(pb.map.nx, &r.path);
        Ok(PlanOutput {
            method: Method::ThetaStar,
            waypoints: pb.to_points(&r.path),
            cells,
            explored: r.explored,
            explored_count: r.explored_count,
            stages: vec![
                Stage {
                    name: "inflate",
                    time: t_inflate,
                },
                Stage {
                    name: "theta_star",
                    time: t0.elapsed() - t_inflate,
                },
            ],
            detail: None,
        })
    }
}
