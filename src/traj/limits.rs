//! The kinematic limits v, a, j, s every trajectory keeps (the planner section's
//! v_max … s_max). A leaf: the fit, the speed profile and the stops read it.

/// Kinematic limits v, a, j, s (m/sⁿ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub v: f64,
    pub a: f64,
    pub j: f64,
    pub s: f64,
}

impl Limits {
    /// The planner section's v_max, a_max, j_max, s_max.
    pub fn of(p: &crate::world::PlannerSpec) -> Self {
        Self {
            v: p.v_max,
            a: p.a_max,
            j: p.j_max,
            s: p.s_max,
        }
    }

    /// How far a piece exceeds the limits, as the factor its duration must grow by to
    /// meet them (derivative d scales as k^−d): max(v/v_max, (a/a_max)^½, (j/j_max)^⅓,
    /// (s/s_max)^¼) over its dense samples.
    pub fn excess(&self, peaks: [f64; 4]) -> f64 {
        (peaks[0] / self.v)
            .max((peaks[1] / self.a).sqrt())
            .max((peaks[2] / self.j).cbrt())
            .max((peaks[3] / self.s).powf(0.25))
    }
}
