//! What the faults add to a recording, on the `sim_time` timeline: the rigid graph as it
//! stood just before and just after each rebuild (`world/faults/<version>/before` grey,
//! `.../after` green, drawn where the UAVs were at that moment), and a text log of each
//! fault, its detection and the recovery (`faults`). The graph that follows the UAVs
//! (`world/formation/graph`) and the UAV colours (lost red, sensor out orange) are
//! per-step columns of the recorder itself.

use super::{err, LogError};
use crate::sim::State;

/// The graph's edges between where its nodes are now: node 0 (the virtual leader) at
/// T_r(t), node i + 1 at member i's true position; at the flight altitude.
pub(super) fn graph_edges(st: &State, altitude: f32) -> Vec<[[f32; 3]; 2]> {
    let leader = st.reference.now.leader;
    let node = |k: usize| -> Option<[f32; 3]> {
        let p = if k == 0 {
            leader
        } else {
            let id = *st.formation.members.get(k - 1)?;
            st.uavs.get(id)?.position()
        };
        Some([p[0] as f32, p[1] as f32, altitude])
    };
    st.formation
        .template
        .edges
        .iter()
        .filter_map(|&(a, b)| Some([node(a)?, node(b)?]))
        .collect()
}

/// The colour a UAV is drawn in: lost to the formation red, its position sensor out
/// orange, else blue.
pub(super) fn uav_color(st: &State, id: crate::sim::UavId) -> rerun::Color {
    let member = st.formation.members.contains(&id);
    match st.uavs.get(id) {
        Some(_) if !member => rerun::Color::from_rgb(220, 30, 30),
        Some(u) if u.sensor_dropout => rerun::Color::from_rgb(240, 140, 0),
        _ => rerun::Color::from_rgb(40, 40, 200),
    }
}

/// What has been logged so far.
#[derive(Debug, Default)]
pub(super) struct FaultViews {
    version: u32,
    /// The graph at the previous step (the "before" of a rebuild).
    last_graph: Vec<[[f32; 3]; 2]>,
    /// Per fault record: injected, detected, recovered already told.
    told: Vec<[bool; 3]>,
}

impl FaultViews {
    pub(super) fn log(
        &mut self,
        rec: &rerun::RecordingStream,
        st: &State,
        altitude: f32,
    ) -> Result<(), LogError> {
        if st.faults.is_empty() && st.formation.version == 0 {
            return Ok(());
        }
        let t = st.time();
        rec.set_duration_secs("sim_time", t);
        let graph = graph_edges(st, altitude);
        if st.formation.version != self.version {
            self.version = st.formation.version;
            let base = format!("world/faults/{}", self.version);
            rec.log(
                format!("{base}/before"),
                &rerun::LineStrips3D::new(self.last_graph.clone())
                    .with_colors([rerun::Color::from_rgb(150, 150, 150)]),
            )
            .map_err(err)?;
            rec.log(
                format!("{base}/after"),
                &rerun::LineStrips3D::new(graph.clone())
                    .with_colors([rerun::Color::from_rgb(30, 200, 60)]),
            )
            .map_err(err)?;
            let text = format!(
                "t = {t:.2} s: formation rebuilt on {} UAVs ({} edges, version {})",
                st.formation.members.len(),
                st.formation.template.edges.len(),
                self.version
            );
            rec.log("faults", &rerun::TextLog::new(text)).map_err(err)?;
        }
        self.told.resize(st.faults.len(), [false; 3]);
        for (f, told) in st.faults.iter().zip(self.told.iter_mut()) {
            let what = f.kind.words();
            let lines = [
                Some(format!("t = {:.2} s: UAV {}: {what}", f.at, f.uav)),
                f.detected_at
                    .map(|d| format!("t = {d:.2} s: UAV {} {what} detected", f.uav)),
                f.recovery_s.map(|r| {
                    format!(
                        "UAV {} {what}: formation error recovered in {r:.2} s",
                        f.uav
                    )
                }),
            ];
            for (line, done) in lines.into_iter().zip(told.iter_mut()) {
                if let (Some(line), false) = (line, *done) {
                    *done = true;
                    rec.log("faults", &rerun::TextLog::new(line)).map_err(err)?;
                }
            }
        }
        self.last_graph = graph;
        Ok(())
    }
}
