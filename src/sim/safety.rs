//! The safety monitor: at its own rate it checks the next seconds of the committed plan —
//! the formation centre and every slot at the planned size and heading — against the
//! sensed map. An obstacle or unknown space met within the length of the stop a command
//! now would give (its real length along the path, and a margin for the check period)
//! asks the reference source for that stop; an obstacle met further ahead, or where the
//! formation already is, asks for a replan (stopping there would not help); unknown space
//! further ahead asks for nothing (the lidars see it before it matters).

use crate::sensing::{Knowledge, SensedMap};
use crate::sim::core::PlanReference;
use crate::sim::core::Stop;
use crate::sim::core::{Component, Rate};
use crate::sim::core::{PlanKind, PlanRequest, State};
use crate::traj::{stop_length, stop_time_bound, stopping_distance, Limits};
use skyguide_controllers::FormationRef;

/// Time step of the check along the plan (s).
const CHECK_DT: f64 = 0.05;
/// A curved stop runs about this share of speed × its time bound (a fifth more than a
/// straight one's half).
const CURVED_STOP_SHARE: f64 = 0.6;

/// What the monitor checks against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyParams {
    /// The check looks this far ahead (s), and at least `reach_stops` stopping distances.
    pub horizon_s: f64,
    pub reach_stops: f64,
    /// Added to each stopping distance beyond the distance covered between checks (m).
    pub margin_m: f64,
    /// The centre keeps this much F_o (the planner's d_min).
    pub centre_clearance: f64,
    /// Every slot keeps this much F_o.
    pub slot_clearance: f64,
    pub limits: Limits,
}

/// The safety monitor component.
pub struct SafetyMonitor {
    rate: Rate,
    params: SafetyParams,
    /// Distance the formation covers between two checks at v_max, added to the stopping
    /// distance (m).
    margin: f64,
}

impl SafetyMonitor {
    pub fn new(rate: Rate, dt: f64, params: SafetyParams) -> Self {
        let margin = params.limits.v * rate.ticks() as f64 * dt + params.margin_m;
        Self {
            rate,
            params,
            margin,
        }
    }

    /// What the formation at reference `r` meets on `map`.
    fn violates(&self, r: &FormationRef, slots: &[[f64; 2]], map: &SensedMap) -> Option<Meets> {
        let meets = |p: [f64; 2], need: f64| {
            if map.f_o.sample(p) < need {
                Some(Meets::Obstacle)
            } else if map
                .grid
                .cell_of(p)
                .is_some_and(|c| map.knowledge_of(c) != Knowledge::Free)
            {
                // Outside the map nothing is sensed and nothing stands (obstacles reaching
                // over the edge count through F_o).
                Some(Meets::Unknown)
            } else {
                None
            }
        };
        let mut worst = meets(r.leader, self.params.centre_clearance);
        let turn = r.heading.sin_cos();
        for c in slots {
            if worst == Some(Meets::Obstacle) {
                break;
            }
            worst = worst.max(meets(r.slot_turned(*c, turn), self.params.slot_clearance));
        }
        worst
    }

    /// About how far a stop commanded now runs at speed `speed`: the stop's own bound
    /// with a fifth more for curvature, and the margin (the checks' reach).
    fn brake_estimate(&self, speed: f64) -> f64 {
        let lim = &self.params.limits;
        let warp = CURVED_STOP_SHARE * speed * stop_time_bound(speed, lim);
        stopping_distance(speed, lim).max(warp) + self.margin
    }

    /// What the committed plan asks for from time t: a stop when the formation meets an
    /// obstacle or unknown space ahead within the brake distance (it must brake now); a
    /// replan when it meets an obstacle further ahead or where it already is (stopping
    /// there would not help). Unknown space beyond the brake distance asks for nothing:
    /// the sensors see it before the formation could need to brake for it, and a new plan
    /// through the same free-optimistic map would cross it too.
    pub fn check(
        &self,
        plan: &PlanReference,
        slots: &[[f64; 2]],
        map: &SensedMap,
        t: f64,
    ) -> Option<PlanRequest> {
        let now = plan.reference(t);
        let reach =
            self.params.reach_stops * self.brake_estimate(now.velocity[0].hypot(now.velocity[1]));
        // The stop's real length, computed when a violation is first met.
        let mut brake: Option<f64> = None;
        let mut brake_at = || {
            *brake.get_or_insert_with(|| {
                let tau = plan.local_time(t);
                stop_length(plan.trajectory(), tau, &self.params.limits) + self.margin
            })
        };
        let end = plan.end_time();
        let mut prev = now.leader;
        let mut s = 0.0;
        for k in 0.. {
            let tk = t + k as f64 * CHECK_DT;
            let r = if k == 0 { now } else { plan.reference(tk) };
            s += (r.leader[0] - prev[0]).hypot(r.leader[1] - prev[1]);
            prev = r.leader;
            match self.violates(&r, slots, map) {
                Some(_) if k > 0 && s <= brake_at() => return Some(PlanRequest::Stop),
                Some(Meets::Obstacle) => return Some(PlanRequest::Replan),
                _ => {}
            }
            let beyond = tk - t >= self.params.horizon_s && s >= reach;
            if tk >= end || beyond {
                return None;
            }
        }
        None
    }
}

/// What a checked formation meets (ordered: an obstacle is worse).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Meets {
    Unknown,
    Obstacle,
}

impl Component for SafetyMonitor {
    fn name(&self) -> &str {
        "safety monitor"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let (Some(plan), Some(map)) = (state.planning.committed.as_ref(), state.sensed.as_ref())
        else {
            return Ok(());
        };
        let t = state.time();
        if state.planning.kind == PlanKind::Stop || t < plan.start_time() {
            return Ok(());
        }
        let slots = state.formation.template.slots.get(1..).unwrap_or(&[]);
        let Some(request) = self.check(plan, slots, map, t) else {
            return Ok(());
        };
        state.planning.ask(request);
        Ok(())
    }
}
