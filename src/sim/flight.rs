//! The flight-control component: each UAV's flight controller (velocity → attitude →
//! rotor thrusts, `skyguide-controllers`) on its true body state (an ideal IMU) and its
//! command, every physics tick; the motors and rapier turn the thrusts into motion.

use super::outcome::{Failure, NonFinite, Stop};
use super::scheduler::{Component, Rate};
use super::state::State;
use skyguide_controllers::flight::FlightController;

/// Every UAV's flight controller (one model for all: the world's UAV type).
pub struct FlightControl {
    controller: FlightController,
}

impl FlightControl {
    pub fn new(controller: FlightController) -> Self {
        Self { controller }
    }
}

impl Component for FlightControl {
    fn name(&self) -> &str {
        "flight control"
    }

    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        for (id, u) in state.uavs.iter_mut() {
            if !u.body.position.iter().all(|v| v.is_finite()) {
                return Err(Failure::NonFinite(NonFinite::UavState(id)).into());
            }
            u.rotors = self.controller.rotor_thrusts(&u.body, &u.command);
        }
        Ok(())
    }
}
