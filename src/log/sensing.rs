//! What a sensing mission adds to its recording, on the `sim_time` timeline: the sensed
//! map growing on the ground (`world/sensed_map`, unknown grey, seen-free white, occupied
//! dark), the rays of UAV 0's last scan (`world/rays`, hits red), and each plan the
//! replanner commits (`world/replan/trajectory`, `world/replan/corridor`; stops in red).

use super::{err, LogError};
use crate::sensing::{Knowledge, Ray, SensedMap};
use crate::sim::{PlanKind, State};

/// Seconds between two views of the sensed map, and between two views of the rays.
const MAP_PERIOD_S: f64 = 2.0;
const RAYS_PERIOD_S: f64 = 0.5;

/// When each view was last logged.
#[derive(Debug, Default)]
pub(super) struct SensingViews {
    map_at: Option<f64>,
    map_version: Option<u64>,
    rays_at: Option<f64>,
    plan_version: Option<u32>,
}

fn due(last: Option<f64>, t: f64, period: f64) -> bool {
    last.is_none_or(|l| t - l >= period - 1e-9)
}

impl SensingViews {
    /// Log what is due at this step (nothing for a mission without sensing).
    pub(super) fn log(
        &mut self,
        rec: &rerun::RecordingStream,
        st: &State,
        altitude: f32,
    ) -> Result<(), LogError> {
        let Some(map) = st.sensed.as_ref() else {
            return Ok(());
        };
        let t = st.time();
        rec.set_duration_secs("sim_time", t);
        if due(self.map_at, t, MAP_PERIOD_S) && self.map_version != Some(map.version) {
            log_map(rec, map)?;
            self.map_at = Some(t);
            self.map_version = Some(map.version);
        }
        if due(self.rays_at, t, RAYS_PERIOD_S) {
            if let Some(scan) = st.mapped_scans.iter().find(|s| s.uav == 0) {
                let o = scan.origin.map(|v| v as f32);
                let (hits, misses): (Vec<&Ray>, Vec<&Ray>) = scan.rays.iter().partition(|r| r.hit);
                for (name, rays, color) in [
                    ("hits", hits, rerun::Color::from_rgb(220, 40, 40)),
                    (
                        "free",
                        misses,
                        rerun::Color::from_unmultiplied_rgba(90, 160, 255, 90),
                    ),
                ] {
                    let strips: Vec<[[f32; 3]; 2]> =
                        rays.iter().map(|r| [o, r.end.map(|v| v as f32)]).collect();
                    rec.log(
                        format!("world/rays/{name}"),
                        &rerun::LineStrips3D::new(strips).with_colors([color]),
                    )
                    .map_err(err)?;
                }
                self.rays_at = Some(t);
            }
        }
        if self.plan_version != Some(st.planning.version) {
            self.plan_version = Some(st.planning.version);
            log_plan(rec, st, map, altitude)?;
        }
        Ok(())
    }
}

/// The sensed map as a texture on the ground, just above the known map's.
fn log_map(rec: &rerun::RecordingStream, map: &SensedMap) -> Result<(), LogError> {
    let (nx, ny) = (map.grid.nx, map.grid.ny);
    let rgb: Vec<u8> = map
        .knowledge()
        .iter()
        .flat_map(|k| match k {
            Knowledge::Unknown => [150, 150, 150],
            Knowledge::Free => [250, 250, 250],
            Knowledge::Occupied => [40, 40, 40],
        })
        .collect();
    if nx == 0 || ny == 0 || rgb.len() != nx * ny * 3 {
        return Ok(());
    }
    rec.log(
        "world/sensed_map",
        &super::scene::ground_texture(rgb, nx, ny, map.grid.cell, 0.03),
    )
    .map_err(err)
}

/// The committed T_r (at altitude) and the corridor it was fitted in (on the ground).
fn log_plan(
    rec: &rerun::RecordingStream,
    st: &State,
    map: &SensedMap,
    altitude: f32,
) -> Result<(), LogError> {
    let Some(plan) = st.planning.committed.as_ref() else {
        return Ok(());
    };
    let traj = plan.trajectory();
    let line: Vec<[f32; 3]> = traj
        .sample_times(0.25)
        .into_iter()
        .map(|t| {
            let p = traj.position(t);
            [p[0] as f32, p[1] as f32, altitude]
        })
        .collect();
    let color = match st.planning.kind {
        PlanKind::Stop => rerun::Color::from_rgb(230, 30, 30),
        _ => rerun::Color::from_rgb(148, 103, 189),
    };
    rec.log(
        "world/replan/trajectory",
        &rerun::LineStrips3D::new([line]).with_colors([color]),
    )
    .map_err(err)?;
    if let Some(c) = st.planning.corridor.as_ref() {
        let cells: Vec<[f32; 3]> = c
            .boundary
            .iter()
            .map(|&i| {
                let p = map.grid.center(map.grid.cell_at(i));
                [p[0] as f32, p[1] as f32, 0.06]
            })
            .collect();
        rec.log(
            "world/replan/corridor",
            &rerun::Points3D::new(cells)
                .with_radii([0.3 * map.grid.cell as f32])
                .with_colors([rerun::Color::from_rgb(30, 150, 60)]),
        )
        .map_err(err)?;
    }
    Ok(())
}
