//! Kinematic runner: single-integrator agents ṗ_a = u_a, the "ideal" numerical
//! validation of Section IV-B, used by tests and the Table II bench.

use crate::{ControlError, FormationLaw, FormationRef, V2};

/// The paper's Table II scenarios (leader at the origin at t = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// Formation maneuvering: v_d = [0.3 sin t, 0.3 cos t], constant size.
    Fm,
    /// Dynamic formation: static leader, F_r(t) = 0.5 sin(0.4 t) + 1.
    Df,
    /// Both at once.
    Dfm,
}

impl Scenario {
    pub const ALL: [Scenario; 3] = [Scenario::Fm, Scenario::Df, Scenario::Dfm];

    pub fn name(self) -> &'static str {
        match self {
            Scenario::Fm => "FM",
            Scenario::Df => "DF",
            Scenario::Dfm => "DFM",
        }
    }

    /// The reference at time t (heading fixed at 0: the template does not turn).
    pub fn reference(self, t: f64) -> FormationRef {
        let moving = matches!(self, Scenario::Fm | Scenario::Dfm);
        let sizing = matches!(self, Scenario::Df | Scenario::Dfm);
        let (leader, velocity) = if moving {
            (
                [0.3 * (1.0 - t.cos()), 0.3 * t.sin()],
                [0.3 * t.sin(), 0.3 * t.cos()],
            )
        } else {
            ([0.0, 0.0], [0.0, 0.0])
        };
        let (scale, scale_rate) = if sizing {
            (0.5 * (0.4 * t).sin() + 1.0, 0.2 * (0.4 * t).cos())
        } else {
            (1.0, 0.0)
        };
        FormationRef {
            leader,
            velocity,
            omega: 0.0,
            heading: 0.0,
            scale,
            scale_rate,
        }
    }
}

/// What a run recorded at every step.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    pub t: Vec<f64>,
    /// Largest |‖p_a − p_b‖ − d_ab(t)| over the edges.
    pub max_distance_error: Vec<f64>,
    /// Largest distance of a follower from its desired slot.
    pub max_slot_error: Vec<f64>,
    /// Final follower positions.
    pub final_positions: Vec<V2>,
}

/// Integrate ṗ = u with explicit Euler for `steps` steps of `dt`, the reference from
/// `reference(t)`. With `record = false` only the final positions are kept (bench).
pub fn run<L: FormationLaw>(
    law: &mut L,
    formation: &crate::graph::Formation,
    init: &[V2],
    reference: impl Fn(f64) -> FormationRef,
    dt: f64,
    steps: usize,
    record: bool,
) -> Result<Trace, ControlError> {
    let mut p = init.to_vec();
    let mut u = vec![[0.0; 2]; p.len()];
    let mut trace = Trace::default();
    let d_star = formation.distances();
    let mut nodes = vec![[0.0; 2]; p.len() + 1];
    for k in 0..=steps {
        let t = k as f64 * dt;
        let r = reference(t);
        if record {
            nodes[0] = r.leader;
            nodes[1..].copy_from_slice(&p);
            let de = formation
                .edges
                .iter()
                .zip(&d_star)
                .map(|(&(a, b), &ds)| {
                    (crate::norm(crate::sub(nodes[a], nodes[b])) - ds * r.scale).abs()
                })
                .fold(0.0, f64::max);
            let se = (0..p.len())
                .map(|i| crate::norm(crate::sub(p[i], r.slot(formation.slots[i + 1]))))
                .fold(0.0, f64::max);
            trace.t.push(t);
            trace.max_distance_error.push(de);
            trace.max_slot_error.push(se);
        }
        if k == steps {
            break;
        }
        law.step(&p, &r, &mut u)?;
        for (pi, ui) in p.iter_mut().zip(&u) {
            pi[0] += ui[0] * dt;
            pi[1] += ui[1] * dt;
        }
    }
    trace.final_positions = p;
    Ok(trace)
}
