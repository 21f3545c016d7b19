//! The observing components: [`Derive`] computes the per-tick quantities that
//! `metrics/` defines (slot errors, sizes, UGV clearance) into the state once, and
//! [`Accumulate`] adds them to the mission's metrics.

use crate::metrics::{GuidanceTick, Sample, Snapshot, UgvTick};
use crate::sim::core::State;
use crate::sim::core::Stop;
use crate::sim::core::{Component, Rate};
use crate::world::{KnownObstacles, Obstacle};
use skyguide_controllers::V2;

/// Fills `State::derived` from the true state and the reference.
pub struct Derive {
    rate: Rate,
    obstacles: KnownObstacles,
    positions: Vec<V2>,
    offsets: Vec<V2>,
    ugvs: Vec<V2>,
}

impl Derive {
    /// At `rate`: every rate that reads the derived quantities must be a multiple of it.
    pub fn new(rate: Rate, obstacles: Vec<Obstacle>) -> Self {
        Self {
            rate,
            obstacles: KnownObstacles::new(obstacles),
            positions: Vec::new(),
            offsets: Vec::new(),
            ugvs: Vec::new(),
        }
    }
}

impl Component for Derive {
    fn name(&self) -> &str {
        "derived quantities"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        self.positions.clear();
        self.positions
            .extend(state.members().map(|(_, u)| u.position()));
        self.offsets.clear();
        self.offsets
            .extend(state.formation.template.slots.iter().skip(1).copied());
        self.ugvs.clear();
        self.ugvs.extend(state.ugvs.values().map(|g| g.position));
        let t = state.time();
        state.derived.update(&Snapshot {
            t,
            reference: &state.reference.now,
            r_max: state.formation.r_max,
            positions: &self.positions,
            offsets: &self.offsets,
            ugvs: &self.ugvs,
            obstacles: &self.obstacles,
        });
        Ok(())
    }
}

/// Driven wheels of the UGV (the drive command's force is per wheel).
const WHEELS: f64 = 4.0;

/// Adds each tick's derived quantities to `State::metrics` (and keeps the sample when
/// the metrics keep samples).
pub struct Accumulate {
    rate: Rate,
}

impl Accumulate {
    pub fn new(rate: Rate) -> Self {
        Self { rate }
    }
}

impl Component for Accumulate {
    fn name(&self) -> &str {
        "metrics"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let after = state.reference.acquisition_over;
        let polygon: Vec<V2> = state.members().map(|(_, u)| u.position()).collect();
        let ugvs: Vec<UgvTick> = state
            .ugvs
            .values()
            .map(|g| UgvTick {
                position: g.position,
                steering: g.drive.steering,
                force: WHEELS * g.drive.engine_force,
                speed: g.speed,
            })
            .collect();
        let d = &state.derived;
        let tick = GuidanceTick {
            t: state.time(),
            dt: self.rate.ticks() as f64 * state.dt,
            after_acquisition: after,
            ideal_size: d.ideal_size,
            actual_size: d.actual_size,
            max_error: d
                .errors
                .iter()
                .map(|e| e[0].hypot(e[1]))
                .fold(0.0, f64::max),
            polygon: &polygon,
            ugvs: &ugvs,
        };
        // Guidance first: it sees this tick's errors and marks the acquisition the
        // tracking window starts from.
        state.metrics.guidance.record(&tick);
        let acquired = state.metrics.guidance.acquired();
        state.metrics.record(&state.derived, after, acquired);
        if state.metrics.keep_samples {
            let truth: Vec<V2> = state.members().map(|(_, u)| u.position()).collect();
            let measured: Vec<V2> = state.members().map(|(_, u)| u.measured).collect();
            let ugv = state.ugvs.values().next().map_or([0.0; 2], |g| g.position);
            let mut s = Sample::of(
                &state.derived,
                after,
                state.reference.now.leader,
                &truth,
                &measured,
                ugv,
            );
            s.ugv_steering = state.ugvs.values().next().map_or(0.0, |g| g.drive.steering);
            s.more_ugvs = state.ugvs.values().skip(1).map(|g| g.position).collect();
            state.metrics.samples.push(s);
        }
        Ok(())
    }
}
