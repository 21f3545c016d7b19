//! genFormation: the dynamic formation plan F_r(t) (Section III-C) from the trajectory and
//! the corridor: d_min(T_r(t)) = F_u at the trajectory point, F_r = min(1, c·d_min/r_max),
//! floored by the UAVs' own safety distance (below it: an error, never a silent squeeze),
//! and rate-limited so that d_ab(t) = d*_ab·F_r(t) has a bounded derivative.

use super::{TrajError, Trajectory};
use crate::plan::Corridor;

/// Sampling step of the plan (s).
pub const PLAN_DT: f64 = 0.1;

/// F_r(t) sampled every [`PLAN_DT`] and linearly interpolated: Ḟ_r is the slope of the
/// current segment, |Ḟ_r| ≤ `rate` by construction.
#[derive(Debug, Clone, PartialEq)]
pub struct FormationPlan {
    pub scale: Vec<f64>,
    /// The unsmoothed min(1, c·d_min/r_max) at the same samples.
    pub raw: Vec<f64>,
    /// Smallest admissible scale (UAV safety distance / closest UAV pair at full size).
    pub floor: f64,
    /// Largest |Ḟ_r| (1/s).
    pub rate: f64,
    /// Largest turn rate of the formation's reference heading (rad/s).
    pub turn_rate: f64,
    /// The reference heading integrates eq. (19)'s ω_0 (see [`FormationParams`]).
    pub rotation_from_curvature: bool,
}

/// Largest turn rate of a formation's reference heading (rad/s), whatever its limits.
pub const TURN_RATE_MAX: f64 = 0.25;

/// The turn rate a formation of radius `r_max` may be asked for within `v_max`:
/// [`TURN_RATE_MAX`], at most the rate that moves the outer slots at v_max
/// (ω·r_max ≤ v_max). At the IV-B limits (0.25 m/s, 5 m) 0.25 rad/s moved the slots at
/// 1.25 m/s, five times v_max.
pub fn turn_rate_max(v_max: f64, r_max: f64) -> f64 {
    if r_max > 0.0 {
        TURN_RATE_MAX.min(v_max / r_max)
    } else {
        TURN_RATE_MAX
    }
}

impl FormationPlan {
    fn at(v: &[f64], t: f64) -> (f64, f64) {
        if v.is_empty() {
            return (1.0, 0.0);
        }
        let u = (t.max(0.0) / PLAN_DT).min((v.len() - 1) as f64);
        // `as usize` floors (it truncates, and takes a negative to 0).
        let i = (u as usize).min(v.len().saturating_sub(2));
        let j = (i + 1).min(v.len() - 1);
        let f = (u - i as f64).clamp(0.0, 1.0);
        (
            v[i] * (1.0 - f) + v[j] * f,
            if j > i { (v[j] - v[i]) / PLAN_DT } else { 0.0 },
        )
    }

    /// F_r(t).
    pub fn scale_at(&self, t: f64) -> f64 {
        Self::at(&self.scale, t).0
    }

    /// Ḟ_r(t) (the slope of the segment containing t).
    pub fn rate_at(&self, t: f64) -> f64 {
        Self::at(&self.scale, t).1
    }

    pub fn min(&self) -> f64 {
        self.scale.iter().copied().fold(f64::INFINITY, f64::min)
    }

    pub fn mean(&self) -> f64 {
        self.scale.iter().sum::<f64>() / self.scale.len().max(1) as f64
    }
}

/// Parameters of genFormation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationParams {
    pub c: f64,
    pub r_max: f64,
    /// Closest distance between two UAVs at full size.
    pub min_pair_full: f64,
    pub safety_distance: f64,
    /// Largest |Ḟ_r| (1/s).
    pub rate: f64,
    /// Largest turn rate of the reference heading (rad/s), see [`turn_rate_max`].
    pub turn_rate: f64,
    /// F_r as the paper writes it (1 while d_min ≥ r_max, else c·d_min/r_max).
    pub paper_rule: bool,
    /// The reference heading integrates eq. (19)'s ω_0 instead of following T_r's heading.
    pub rotation_from_curvature: bool,
}

/// Corridor half-width d_min(T_r(t)) = F_u at the trajectory point.
pub fn corridor_size(traj: &Trajectory, corridor: &Corridor, t: f64) -> f64 {
    corridor.f_u.sample(traj.position(t))
}

/// Build F_r(t). The smoothing is the largest function below the raw plan whose slope is
/// bounded by `rate` (a forward and a backward pass), so the formation starts shrinking
/// early enough and is never larger than the corridor allows.
pub fn gen_formation(
    traj: &Trajectory,
    corridor: &Corridor,
    p: &FormationParams,
) -> Result<FormationPlan, TrajError> {
    gen_formation_along(traj, |q| corridor.f_u.sample(q), p, None)
}

/// genFormation with the corridor half-width d_min(T_r(t)) = `size(T_r(t))` (F_u of the
/// corridor, or any other width the caller trusts), starting from the formation's
/// current scale `initial` when it joins a moving formation. From a given start the plan
/// is continuous at t = 0: it follows the smoothed plan as fast as the rate allows, and
/// where that plan falls faster than the formation can shrink from where it is, it
/// shrinks at the largest rate.
pub fn gen_formation_along(
    traj: &Trajectory,
    size: impl Fn([f64; 2]) -> f64,
    p: &FormationParams,
    initial: Option<f64>,
) -> Result<FormationPlan, TrajError> {
    let floor = p.safety_distance / p.min_pair_full;
    let n = ((traj.duration() / PLAN_DT).ceil() as usize).max(1);
    let mut raw = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = (k as f64 * PLAN_DT).min(traj.duration());
        let q = traj.position(t);
        let d = size(q);
        // The plan: ours is continuous; the paper's steps from 1 to c at r_max.
        let r = if p.paper_rule {
            if d >= p.r_max {
                1.0
            } else {
                p.c * d / p.r_max
            }
        } else {
            (p.c * d / p.r_max).min(1.0)
        };
        if !r.is_finite() {
            return Err(TrajError::NonFinite);
        }
        if r < floor {
            return Err(TrajError::CorridorTooNarrow {
                t,
                x: q[0],
                y: q[1],
                allowed: r,
                needed: floor,
            });
        }
        raw.push(r);
    }
    let step = p.rate * PLAN_DT;
    let mut scale = raw.clone();
    match initial.filter(|s| s.is_finite()) {
        None => {
            for k in 1..scale.len() {
                scale[k] = scale[k].min(scale[k - 1] + step);
            }
            for k in (0..scale.len().saturating_sub(1)).rev() {
                scale[k] = scale[k].min(scale[k + 1] + step);
            }
        }
        Some(s0) => {
            for k in (0..scale.len().saturating_sub(1)).rev() {
                scale[k] = scale[k].min(scale[k + 1] + step);
            }
            let mut prev = s0;
            for (k, v) in scale.iter_mut().enumerate() {
                *v = if k == 0 {
                    s0
                } else {
                    v.clamp(prev - step, prev + step)
                };
                prev = *v;
            }
        }
    }
    Ok(FormationPlan {
        scale,
        raw,
        floor,
        rate: p.rate,
        turn_rate: p.turn_rate,
        rotation_from_curvature: p.rotation_from_curvature,
    })
}
