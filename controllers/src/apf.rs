//! The artificial-potential-field (APF) formation baseline (the paper's \[30\], which it
//! does not define; this is the standard form).
//!
//! For follower a with desired slot s_a(t) = T_r + F_r·Rot(ψ)·c_a and slot velocity ṡ_a:
//!
//! u_a = ṡ_a + k_att·sat(s_a − p_a, e_max)
//!       + Σ_{b≠a, d_ab<ρ} k_rep·(1/d_ab − 1/ρ)/d_ab² · (p_a − p_b)/d_ab
//!       + Σ_obstacles, o<ρ_o k_obs·(1/o − 1/ρ_o)/o² · n_o
//!
//! i.e. the negative gradient of a quadratic attraction to the slot plus Khatib's FIRAS
//! repulsion between UAVs and from obstacles (o = distance, n_o = unit vector away), with
//! the slot velocity as feed-forward. The leader (node 0) is virtual and repels nobody.
//! The command is saturated at u_max with the repulsion first: the attraction and
//! feed-forward get what the repulsion leaves.

use crate::graph::Formation;
use crate::{clamp_norm, norm, sub, ControlError, FormationLaw, FormationRef, V2};

/// APF gains (defaults used in every comparison).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfGains {
    /// Attraction gain k_att (1/s).
    pub k_att: f64,
    /// Saturation of the attraction error e_max (m).
    pub e_max: f64,
    /// Inter-UAV repulsion gain k_rep (m³/s) and range ρ (m).
    pub k_rep: f64,
    pub rho: f64,
    /// Obstacle repulsion gain k_obs (m³/s) and range ρ_o (m).
    pub k_obs: f64,
    pub rho_obs: f64,
    /// Saturation of each commanded velocity (m/s).
    pub u_max: f64,
}

impl Default for ApfGains {
    fn default() -> Self {
        Self {
            k_att: 1.0,
            e_max: 5.0,
            k_rep: 1.0,
            rho: 2.0,
            k_obs: 2.0,
            rho_obs: 3.0,
            u_max: 8.0,
        }
    }
}

pub use crate::ObstacleSense;

/// Khatib's FIRAS repulsion of one follower from the others within ρ and from the
/// obstacles it senses within ρ_o: Σ k·(1/d − 1/ρ)/d² along the direction away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repulsion {
    pub k_rep: f64,
    pub rho: f64,
    pub k_obs: f64,
    pub rho_obs: f64,
}

impl Repulsion {
    /// The repulsion on follower `a` of `followers`.
    pub fn of(&self, followers: &[V2], a: usize, obstacles: &[ObstacleSense]) -> V2 {
        let mut rep = [0.0; 2];
        let Some(&pa) = followers.get(a) else {
            return rep;
        };
        for (b, pb) in followers.iter().enumerate() {
            let d = sub(pa, *pb);
            let dist = norm(d).max(1e-3);
            if b != a && dist < self.rho {
                let mag = self.k_rep * (1.0 / dist - 1.0 / self.rho) / (dist * dist);
                rep[0] += mag * d[0] / dist;
                rep[1] += mag * d[1] / dist;
            }
        }
        for ob in obstacles {
            let dist = ob.distance.max(1e-3);
            if dist < self.rho_obs && dist.is_finite() {
                let mag = self.k_obs * (1.0 / dist - 1.0 / self.rho_obs) / (dist * dist);
                rep[0] += mag * ob.away[0];
                rep[1] += mag * ob.away[1];
            }
        }
        rep
    }
}

/// `rep + u` saturated at `u_max` with the repulsion first: `u` gets what the saturated
/// repulsion leaves (a UAV flying at u_max to a far slot from a scattered start went
/// straight through another).
pub fn with_priority(rep: V2, u: V2, u_max: f64) -> V2 {
    let rep = clamp_norm(rep, u_max);
    let u = clamp_norm(u, (u_max - norm(rep)).max(0.0));
    [u[0] + rep[0], u[1] + rep[1]]
}

/// The APF formation law.
#[derive(Debug, Clone)]
pub struct Apf {
    pub formation: Formation,
    pub gains: ApfGains,
}

impl Apf {
    pub fn new(formation: Formation, gains: ApfGains) -> Result<Self, ControlError> {
        crate::check_gains(
            crate::GainRule::Positive,
            &[
                ("k_att", gains.k_att),
                ("rho", gains.rho),
                ("rho_obs", gains.rho_obs),
                ("u_max", gains.u_max),
                ("e_max", gains.e_max),
            ],
        )?;
        Ok(Self { formation, gains })
    }

    /// Velocity commands for the followers; `obstacles[i]` lists what follower i senses
    /// (may be empty).
    pub fn control(
        &self,
        followers: &[V2],
        r: &FormationRef,
        obstacles: &[&[ObstacleSense]],
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        crate::check_inputs("APF", self.formation.followers(), followers, r, out)?;
        let g = self.gains;
        for (a, o) in out.iter_mut().enumerate() {
            let slot = self.formation.slots[a + 1];
            let target = r.slot(slot);
            let ff = r.slot_velocity(slot);
            let att = clamp_norm(sub(target, followers[a]), g.e_max);
            let u = [ff[0] + g.k_att * att[0], ff[1] + g.k_att * att[1]];
            let rep = Repulsion {
                k_rep: g.k_rep,
                rho: g.rho,
                k_obs: g.k_obs,
                rho_obs: g.rho_obs,
            }
            .of(followers, a, obstacles.get(a).copied().unwrap_or(&[]));
            *o = with_priority(rep, u, g.u_max);
            if !(o[0].is_finite() && o[1].is_finite()) {
                *o = [0.0, 0.0];
            }
        }
        Ok(())
    }
}

impl FormationLaw for Apf {
    /// Without obstacle senses (the kinematic runs); the simulator's adapter adds them.
    fn name(&self) -> &str {
        "apf"
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        self.control(followers, r, &[], out)
    }
}
