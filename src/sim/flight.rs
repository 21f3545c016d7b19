//! The flight-control component: each UAV's flight controller (velocity → attitude →
//! rotor thrusts, `skyguide-controllers`) on its true body state (an ideal IMU) and its
//! command less the external acceleration its disturbance observer sees (wind rejection),
//! every physics tick; the motors and rapier turn the thrusts into motion.

use crate::sim::core::State;
use crate::sim::core::{Component, Rate};
use crate::sim::core::{Failure, NonFinite, Stop};
use skyguide_controllers::flight::{DisturbanceObserver, FlightController};

/// Every UAV's flight controller (one model for all: the world's UAV type).
pub struct FlightControl {
    controller: FlightController,
    /// Per UAV, in id order (grown as UAVs appear).
    observers: Vec<DisturbanceObserver>,
    /// Physics step (s).
    dt: f64,
}

impl FlightControl {
    pub fn new(controller: FlightController, dt: f64) -> Self {
        Self {
            controller,
            observers: Vec::new(),
            dt,
        }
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
        for (k, (id, u)) in state.uavs.iter_mut().enumerate() {
            if !u.body.position.iter().all(|v| v.is_finite()) {
                return Err(Failure::NonFinite(NonFinite::UavState(id)).into());
            }
            if self.observers.len() <= k {
                self.observers.resize(k + 1, DisturbanceObserver::default());
            }
            let mut observer = self.observers.get_mut(k);
            let d = observer.as_mut().map_or([0.0; 2], |o| {
                o.update(&self.controller.gains, &u.body, self.dt)
            });
            let mut c = u.command;
            c.acceleration = [c.acceleration[0] - d[0], c.acceleration[1] - d[1]];
            u.rotors = self.controller.rotor_thrusts(&u.body, &c);
            if let Some(o) = observer {
                o.record(&self.controller.params, &u.body, u.rotors);
            }
        }
        Ok(())
    }
}
