//! The proposed pipeline of Algorithm 1 (planning part): genAStar → optRecon →
//! genCorridor → W_fin, in up to three attempts that differ in the clearance the route
//! keeps and in how the corridor's room is counted.

use super::{
    densify, gen_corridor, opt_recon, prune_in_corridor, turning_points, Method, PlanError,
    PlanOutput, Planner, Problem, ProposedDetail, ReconParams, Stage,
};
use std::time::Instant;

/// The proposed method's plan with what only it has: its intermediate paths and the
/// safe corridor (not an `Option`, unlike [`PlanOutput::detail`] of the common interface).
#[derive(Debug, Clone)]
pub struct ProposedPlan {
    /// W_fin and the diagnostics every method has (`detail` is `None` here).
    pub output: PlanOutput,
    pub detail: ProposedDetail,
}

/// The proposed pipeline of Algorithm 1 (planning part).
pub struct Proposed;

impl Planner for Proposed {
    fn method(&self) -> Method {
        Method::Proposed
    }

    fn plan(&self, pb: &Problem) -> Result<PlanOutput, PlanError> {
        let p = self.plan_proposed(pb)?;
        Ok(PlanOutput {
            detail: Some(p.detail),
            ..p.output
        })
    }
}

impl Proposed {
    /// genAStar → optRecon → genCorridor → W_fin, with the corridor and the
    /// intermediate paths typed as always present.
    pub fn plan_proposed(&self, pb: &Problem) -> Result<ProposedPlan, PlanError> {
        let mut stages = Vec::with_capacity(8);
        // First with the margin the corridor usually leaves, then, if W_fin finds no
        // room inside that corridor, with the margin that guarantees it (see
        // `Problem::route_clearance`).
        // Where even that finds none, last with the first attempt's clearance in a
        // corridor whose F_u counts the room there is (see `Room::Exact`): a route the
        // smallest formation fits is never refused for the grid's margins.
        let tight = pb.route_clearance_tight();
        match attempt(pb, tight, Room::Cells, &mut stages) {
            Err(Failed::Corridor(_)) => {
                match attempt(pb, pb.route_clearance(), Room::Cells, &mut stages) {
                    Ok(p) => Ok(p),
                    // The second attempt's error says what its clearance needed.
                    Err(Failed::Route(e) | Failed::Corridor(e)) if pb.exact_room_fallback => {
                        attempt(pb, tight, Room::Exact, &mut stages).map_err(|_| e.explain(pb))
                    }
                    Err(Failed::Route(e) | Failed::Corridor(e)) => Err(e.explain(pb)),
                }
            }
            Err(Failed::Route(e)) => Err(e.explain(pb)),
            Ok(p) => Ok(p),
        }
    }
}

/// How an attempt measures the room in its corridor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Room {
    /// F_u as genCorridor builds it: the distance to the corridor's boundary cells,
    /// which lie up to √2 cells inside the d_min contour (on forest_unknown's 1 m grid a
    /// forest whose widest route leaves 3.00 m beyond d_min for a formation 1.42 m wide
    /// was refused: W_fin found F_u 1.41 m where the room was 2.66 m).
    Cells,
    /// F_u raised to the true clearance beyond d_min, F_o − d_min, inside R_s
    /// ([`Corridor::widen_to_clearance`]): the formation's radius c·F_u then still keeps
    /// d_min from every obstacle.
    Exact,
}

/// How an attempt of the proposed pipeline failed: before the corridor, or in it.
enum Failed {
    Route(Refusal),
    Corridor(Refusal),
}

/// Why an attempt failed, explained only if it is the error reported: the widest route's
/// narrowest place ([`Problem::too_narrow`]) is a search of the whole map, and a refused
/// replan made it once per attempt, up to three times, where it reports one.
enum Refusal {
    Error(PlanError),
    /// No route from `s` to `g` keeps `need` from obstacles.
    TooNarrow {
        s: usize,
        g: usize,
        need: f64,
    },
}

impl Refusal {
    fn explain(self, pb: &Problem) -> PlanError {
        match self {
            Refusal::Error(e) => e,
            Refusal::TooNarrow { s, g, need } => pb.too_narrow(s, g, need),
        }
    }
}

/// genAStar → optRecon → genCorridor → W_fin with genAStar and optRecon keeping `need`
/// from obstacles and the corridor's room measured by `room`; stage timings appended
/// to `stages`.
fn attempt(
    pb: &Problem,
    need: f64,
    room: Room,
    stages: &mut Vec<Stage>,
) -> Result<ProposedPlan, Failed> {
    let p = &pb.params;
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, stages: &mut Vec<Stage>| {
        let now = Instant::now();
        stages.push(Stage {
            name,
            time: now - clock,
        });
        clock = now;
    };
    // genAStar: W_ini and the explored region M_k, on the cells that leave room for
    // the smallest formation beyond d_min.
    let s = pb
        .endpoint(Method::Proposed, "start", pb.start, need)
        .map_err(|e| Failed::Route(Refusal::Error(e)))?;
    let g = pb
        .endpoint(Method::Proposed, "goal", pb.goal, need)
        .map_err(|e| Failed::Route(Refusal::Error(e)))?;
    let passable = pb.passable(need);
    let cost_field = pb.search_field.as_ref().unwrap_or(&pb.f_o);
    let Some(first) = pb
        .grid(&passable)
        .astar(s, g, pb.heuristic(cost_field, p.r_f))
    else {
        return Err(Failed::Route(Refusal::TooNarrow { s, g, need }));
    };
    let w_ini = turning_points(&first.path, pb.map.nx);
    lap("gen_astar", stages);
    // optRecon: LOS inside the explored region, as far from obstacles.
    // As the paper writes it: lines of sight clear by d_min, the whole run scanned.
    let recon = ReconParams {
        d_min: if p.paper_opt_recon { p.d_min } else { need },
        explored_ratio: p.explored_ratio,
        window: p.window,
        full_scan: p.paper_opt_recon,
    };
    let w_opt = opt_recon(&w_ini, &first.explored, &pb.f_o, recon);
    lap("opt_recon", stages);
    // genCorridor: layers of eq. (6), boundary and F_u.
    let mut corridor = gen_corridor(&w_opt, &pb.f_o, p.d_min, p.corridor_layers);
    if room == Room::Exact {
        corridor.widen_to_clearance(&pb.f_o, p.d_min);
    }
    lap("gen_corridor", stages);
    // W_fin: A* inside R_s, where F_u leaves room for the formation, with F_u in the
    // heuristic.
    let Some(fin) = pb.search_in_corridor(&corridor, s, g) else {
        return Err(Failed::Corridor(Refusal::TooNarrow { s, g, need }));
    };
    let sparse = prune_in_corridor(&fin, &corridor);
    let cells = densify(pb.map.nx, &sparse);
    lap("w_fin", stages);
    Ok(ProposedPlan {
        output: PlanOutput {
            method: Method::Proposed,
            waypoints: pb.to_points(&sparse),
            cells,
            explored: first.explored,
            explored_count: first.explored_count,
            stages: std::mem::take(stages),
            detail: None,
        },
        detail: ProposedDetail {
            w_ini,
            w_opt,
            w_fin_raw: fin,
            corridor,
            exact_room: room == Room::Exact,
        },
    })
}
