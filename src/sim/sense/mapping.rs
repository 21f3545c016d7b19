//! The map component: takes the range scans the physics left in the state into the
//! sensed map and brings its F_o up to date, so that every later stage of the tick (the
//! replanner, the safety monitor) sees one consistent map.

use crate::sim::core::State;
use crate::sim::core::Stop;
use crate::sim::core::{Component, Rate};

/// Integrates `State::scans` into `State::sensed` (every tick; nothing to do between
/// scans).
#[derive(Debug, Default)]
pub struct Mapping;

impl Component for Mapping {
    fn name(&self) -> &str {
        "map update"
    }

    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        if state.scans.is_empty() {
            return Ok(());
        }
        let scans = std::mem::take(&mut state.scans);
        if let Some(map) = state.sensed.as_mut() {
            for s in &scans {
                map.integrate(s);
            }
            map.update_field();
        }
        // The last scans stay readable (the recorder shows them) until the next ones.
        state.mapped_scans = scans;
        state.scan_version += 1;
        Ok(())
    }
}
