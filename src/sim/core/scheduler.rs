//! The fixed-timestep scheduler: an integer tick, and an ordered list of components, each
//! run at its own rate (a divisor of the physics rate) on the one [`State`]. A tick runs,
//! in [`Stage`] order, every component whose rate divides it; the physics component comes
//! last and takes the state from t_k to t_{k+1}; then the tick advances. Components of the
//! same stage run in the order they were added. Nothing in the loop knows which
//! components there are.

use super::state::{State, Tick};
use super::stop::Stop;

/// How often a component runs: every `n`-th physics tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rate(u64);

impl Rate {
    /// Every tick (the physics rate).
    pub const EVERY_TICK: Rate = Rate(1);

    /// Every `n`-th tick (`n` ≥ 1; 0 counts as 1).
    pub fn every(n: u64) -> Rate {
        Rate(n.max(1))
    }

    /// `hz` at a physics rate of `physics_hz` (validated worlds have `hz` dividing it;
    /// otherwise the nearest slower divisor step).
    pub fn hz(hz: u32, physics_hz: u32) -> Rate {
        Rate::every(u64::from(physics_hz / hz.max(1)))
    }

    /// Ticks between runs.
    pub fn ticks(self) -> u64 {
        self.0
    }

    /// Whether a component of this rate runs at `tick`.
    pub fn due(self, tick: Tick) -> bool {
        tick.is_multiple_of(self.0)
    }
}

/// Where in a tick a component runs. Stages run in this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// End of the mission, judged on what the last tick left: the collisions its physics
    /// raised, whether its reference had arrived, the vehicles where its step put them.
    Monitor,
    /// The sensed map takes in the range scans the last physics step left.
    Map,
    /// The reference the formation follows now (a fixed plan, or a replanner).
    Reference,
    /// Checks of the committed plan against what is known (the safety monitor).
    Safety,
    /// Sensors: measurements into the state.
    Sense,
    /// Quantities derived from the state once per tick (slot errors, sizes, clearance).
    Derive,
    /// The formation law: velocity commands from measurements and the reference.
    Control,
    /// The flight controllers: rotor thrusts from the commands.
    Flight,
    /// The UGV drivers.
    Drive,
    /// Metrics accumulation.
    Metrics,
    /// Recorders.
    Log,
    /// The physics step (t_k → t_{k+1}) and the copy back of the true state.
    Physics,
}

/// A failure of a component outside the mission's own stops (e.g. writing a recording).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{component}: {message}")]
pub struct ComponentError {
    pub component: String,
    pub message: String,
}

/// One piece of the simulation on the scheduler.
pub trait Component: Send {
    /// A short name for messages.
    fn name(&self) -> &str;

    /// How often [`Component::step`] runs (read once, when the component is added).
    fn rate(&self) -> Rate;

    /// One step on the state. `Err(stop)` ends the mission.
    fn step(&mut self, state: &mut State) -> Result<(), Stop>;

    /// Called once when the mission has ended (a recorder completes its file here).
    fn finish(&mut self, _state: &State) -> Result<(), ComponentError> {
        Ok(())
    }
}

struct Entry {
    stage: Stage,
    rate: Rate,
    component: Box<dyn Component>,
}

/// The ordered components of one mission.
#[derive(Default)]
pub struct Scheduler {
    entries: Vec<Entry>,
}

impl Scheduler {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a component at `stage`, after those already there.
    pub fn add(&mut self, stage: Stage, component: Box<dyn Component>) {
        let at = self.entries.partition_point(|e| e.stage <= stage);
        let rate = component.rate();
        self.entries.insert(
            at,
            Entry {
                stage,
                rate,
                component,
            },
        );
    }

    /// Put `component` in place of every component at `stage`.
    pub fn replace(&mut self, stage: Stage, component: Box<dyn Component>) {
        self.entries.retain(|e| e.stage != stage);
        self.add(stage, component);
    }

    /// The components in run order, with their stages.
    pub fn components(&self) -> impl Iterator<Item = (Stage, &dyn Component)> {
        self.entries.iter().map(|e| (e.stage, e.component.as_ref()))
    }

    /// One tick: every due component in order, then the clock advances.
    pub fn tick(&mut self, state: &mut State) -> Result<(), Stop> {
        for e in &mut self.entries {
            if e.rate.due(state.tick) {
                e.component.step(state)?;
            }
        }
        state.tick += 1;
        Ok(())
    }

    /// The finish hooks of every component, in order; the first error is returned after
    /// all have run.
    pub fn finish(&mut self, state: &State) -> Result<(), ComponentError> {
        let mut first = Ok(());
        for e in &mut self.entries {
            let r = e.component.finish(state);
            if first.is_ok() {
                first = r;
            }
        }
        first
    }
}
