//! The textbook inter-agent potential formation law (`apf_pairwise`), the second kind of
//! \[30\]-style baseline beside the slot-tracking APF: no slots, only neighbour distances.
//!
//! For follower a with graph neighbours N_a (the rigid graph's edges, the virtual leader
//! among them with its exact position p_L = T_r(t)):
//!
//! u_a = v_0 + k_d·Σ_{b∈N_a} (|p_ab| − d_ab(t))·(p_b − p_a)/|p_ab|
//!       + k_c·(p_L − p̄)
//!       + Σ_{b≠a, |p_ab|<ρ} k_rep·(1/|p_ab| − 1/ρ)/|p_ab|²·(p_a − p_b)/|p_ab|
//!       + Σ_obstacles, o<ρ_o k_obs·(1/o − 1/ρ_o)/o²·n_o
//!
//! i.e. the negative gradient of the spring potential ½k_d Σ (|p_ab| − d_ab)² on every
//! edge toward d_ab(t) = d*_ab·F_r(t), an attraction of the followers' centroid p̄ to
//! the reference (the leader sits at the template's centroid), Khatib's FIRAS repulsion
//! between UAVs and from obstacles, and the leader's velocity v_0 as feed-forward. The
//! repulsion has priority in the saturation at u_max (as in APF). Nothing fixes the
//! formation's rotation or reflection: the potential depends on distances only, so the
//! formation keeps the orientation it acquired and GMAE counts any turn as error.

use crate::apf::{with_priority, ObstacleSense, Repulsion};
use crate::graph::Formation;
use crate::{norm, sub, ControlError, FormationLaw, FormationRef, V2};

/// Gains of the pairwise potential law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfPairwiseGains {
    /// Spring gain k_d on each edge's distance error (1/s).
    pub k_d: f64,
    /// Centroid attraction k_c (1/s).
    pub k_c: f64,
    /// Inter-UAV repulsion gain (m³/s) and range (m).
    pub k_rep: f64,
    pub rho: f64,
    /// Obstacle repulsion gain (m³/s) and range (m).
    pub k_obs: f64,
    pub rho_obs: f64,
    /// Saturation of each command (m/s).
    pub u_max: f64,
}

impl Default for ApfPairwiseGains {
    fn default() -> Self {
        Self {
            k_d: 0.5,
            k_c: 0.3,
            k_rep: 1.0,
            rho: 2.0,
            k_obs: 2.0,
            rho_obs: 3.0,
            u_max: 8.0,
        }
    }
}

/// The pairwise potential formation law.
#[derive(Debug, Clone)]
pub struct ApfPairwise {
    pub formation: Formation,
    pub gains: ApfPairwiseGains,
    d_star: Vec<f64>,
    pos: Vec<V2>,
}

impl ApfPairwise {
    pub fn new(formation: Formation, gains: ApfPairwiseGains) -> Result<Self, ControlError> {
        crate::check_gains(
            crate::GainRule::Positive,
            &[
                ("k_d", gains.k_d),
                ("rho", gains.rho),
                ("rho_obs", gains.rho_obs),
                ("u_max", gains.u_max),
            ],
        )?;
        crate::check_gains(
            crate::GainRule::NonNegative,
            &[
                ("k_c", gains.k_c),
                ("k_rep", gains.k_rep),
                ("k_obs", gains.k_obs),
            ],
        )?;
        Ok(Self {
            d_star: formation.distances(),
            pos: vec![[0.0; 2]; formation.nodes()],
            formation,
            gains,
        })
    }

    /// Velocity commands for the followers; `obstacles[i]` lists what follower i senses.
    pub fn control(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        obstacles: &[&[ObstacleSense]],
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        crate::check_inputs(
            "apf_pairwise",
            self.formation.followers(),
            followers,
            r,
            out,
        )?;
        let g = self.gains;
        self.pos[0] = r.leader;
        self.pos[1..].copy_from_slice(followers);
        let n = followers.len() as f64;
        let centroid = [
            followers.iter().map(|p| p[0]).sum::<f64>() / n,
            followers.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        let to_ref = sub(r.leader, centroid);
        for o in out.iter_mut() {
            *o = [
                r.velocity[0] + g.k_c * to_ref[0],
                r.velocity[1] + g.k_c * to_ref[1],
            ];
        }
        // Springs on the graph's edges, toward d_ab(t) = d*_ab·F_r(t).
        for (&(a, b), &ds) in self.formation.edges.iter().zip(&self.d_star) {
            let d = sub(self.pos[b], self.pos[a]);
            let len = norm(d);
            if len < 1e-9 {
                continue;
            }
            let f = g.k_d * (len - ds * r.scale) / len;
            if let Some(o) = a.checked_sub(1).and_then(|i| out.get_mut(i)) {
                o[0] += f * d[0];
                o[1] += f * d[1];
            }
            if let Some(o) = b.checked_sub(1).and_then(|i| out.get_mut(i)) {
                o[0] -= f * d[0];
                o[1] -= f * d[1];
            }
        }
        let repulsion = Repulsion {
            k_rep: g.k_rep,
            rho: g.rho,
            k_obs: g.k_obs,
            rho_obs: g.rho_obs,
        };
        for (a, o) in out.iter_mut().enumerate() {
            let rep = repulsion.of(followers, a, obstacles.get(a).copied().unwrap_or(&[]));
            *o = with_priority(rep, *o, g.u_max);
            if !(o[0].is_finite() && o[1].is_finite()) {
                *o = [0.0, 0.0];
            }
        }
        Ok(())
    }
}

impl FormationLaw for ApfPairwise {
    /// Without obstacle senses (the kinematic runs); the simulator's adapter adds them.
    fn name(&self) -> &str {
        "apf_pairwise"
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
