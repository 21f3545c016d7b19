//! Rerun recordings of a mission: the static scene (obstacles, corridor, waypoints of each
//! planning stage, fitting nodes, T_r) and, at the log rate, every UAV's pose and body,
//! the formation polygon and its ground projection, the UGV, desired slots, noisy
//! measurements, and scalar series (per-UAV errors, formation sizes, UGV clearance,
//! speed) on the `sim_time` timeline, Z up. The file is complete once the recorder is
//! dropped.

use crate::plan::{PlanOutput, Problem};
use crate::sim::{Mission, MissionLog};
use crate::traj::Trajectory;
use crate::world::{Obstacle, World};
use std::path::Path;

/// Failure to open or write a recording.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{path}: cannot create the recording: {msg}")]
    Create { path: String, msg: String },
    #[error("recording: {0}")]
    Write(String),
}

/// A rerun recording written while a mission flies.
pub struct Recorder {
    rec: rerun::RecordingStream,
    altitude: f32,
    arm: f32,
    errors: Option<String>,
}

fn err(e: impl std::fmt::Display) -> LogError {
    LogError::Write(e.to_string())
}

fn yaw_quat(yaw: f64) -> [f32; 4] {
    let h = (yaw / 2.0) as f32;
    [0.0, 0.0, h.sin(), h.cos()]
}

fn rot(q: [f32; 4]) -> rerun::components::RotationQuat {
    rerun::components::RotationQuat(rerun::Quaternion::from_xyzw(q))
}

impl Recorder {
    /// Open `path` and log the static scene.
    pub fn create(
        path: &Path,
        world: &World,
        problem: &Problem,
        plan: &PlanOutput,
        traj: &Trajectory,
        nodes: &[[f64; 2]],
    ) -> Result<Self, LogError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| LogError::Create {
                path: path.display().to_string(),
                msg: e.to_string(),
            })?;
        }
        let rec = rerun::RecordingStreamBuilder::new("skyguide")
            .save(path)
            .map_err(|e| LogError::Create {
                path: path.display().to_string(),
                msg: e.to_string(),
            })?;
        let altitude = world.spec.mission.altitude as f32;
        rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(err)?;
        let (mut cc, mut cl, mut cr) = (Vec::new(), Vec::new(), Vec::new());
        let (mut bc, mut bh, mut bq) = (Vec::new(), Vec::new(), Vec::new());
        for o in &world.obstacles {
            match *o {
                Obstacle::Cylinder {
                    center,
                    radius,
                    height,
                } => {
                    cc.push([center[0] as f32, center[1] as f32, height as f32 / 2.0]);
                    cl.push(height as f32);
                    cr.push(radius as f32);
                }
                Obstacle::Box {
                    center,
                    half,
                    yaw,
                    height,
                } => {
                    bc.push([center[0] as f32, center[1] as f32, height as f32 / 2.0]);
                    bh.push([half[0] as f32, half[1] as f32, height as f32 / 2.0]);
                    bq.push(rot(yaw_quat(yaw)));
                }
            }
        }
        let brown = rerun::Color::from_rgb(120, 90, 60);
        if !cc.is_empty() {
            rec.log_static(
                "world/obstacles/trees",
                &rerun::Cylinders3D::from_lengths_and_radii(cl, cr)
                    .with_centers(cc)
                    .with_colors([brown]),
            )
            .map_err(err)?;
        }
        if !bc.is_empty() {
            rec.log_static(
                "world/obstacles/boxes",
                &rerun::Boxes3D::from_centers_and_half_sizes(bc, bh)
                    .with_quaternions(bq)
                    .with_colors([rerun::Color::from_rgb(110, 110, 110)]),
            )
            .map_err(err)?;
        }
        let cell = |i: usize, z: f32| {
            let c = problem.map.center(problem.map.cell_at(i));
            [c[0] as f32, c[1] as f32, z]
        };
        if let Some(d) = &plan.detail {
            let region: Vec<[f32; 3]> = d
                .corridor
                .mask
                .iter()
                .enumerate()
                .filter(|(_, &m)| m)
                .map(|(i, _)| cell(i, 0.02))
                .collect();
            rec.log_static(
                "world/corridor/region",
                &rerun::Points3D::new(region)
                    .with_radii([0.25 * problem.map.cell as f32])
                    .with_colors([rerun::Color::from_unmultiplied_rgba(120, 200, 120, 120)]),
            )
            .map_err(err)?;
            let boundary: Vec<[f32; 3]> =
                d.corridor.boundary.iter().map(|&i| cell(i, 0.05)).collect();
            rec.log_static(
                "world/corridor/boundary",
                &rerun::Points3D::new(boundary)
                    .with_radii([0.3 * problem.map.cell as f32])
                    .with_colors([rerun::Color::from_rgb(30, 120, 30)]),
            )
            .map_err(err)?;
            for (name, cells, color) in [
                ("w_ini", &d.w_ini, rerun::Color::from_rgb(31, 119, 180)),
                ("w_opt", &d.w_opt, rerun::Color::from_rgb(255, 127, 14)),
            ] {
                let strip: Vec<[f32; 3]> = cells.iter().map(|&i| cell(i, 0.1)).collect();
                rec.log_static(
                    format!("world/plan/{name}"),
                    &rerun::LineStrips3D::new([strip]).with_colors([color]),
                )
                .map_err(err)?;
            }
        }
        let fin: Vec<[f32; 3]> = plan
            .waypoints
            .iter()
            .map(|p| [p[0] as f32, p[1] as f32, 0.15])
            .collect();
        rec.log_static(
            "world/plan/w_fin",
            &rerun::LineStrips3D::new([fin]).with_colors([rerun::Color::from_rgb(214, 39, 40)]),
        )
        .map_err(err)?;
        let pts: Vec<[f32; 3]> = nodes
            .iter()
            .map(|p| [p[0] as f32, p[1] as f32, altitude])
            .collect();
        rec.log_static(
            "world/plan/nodes",
            &rerun::Points3D::new(pts).with_radii([0.3]),
        )
        .map_err(err)?;
        let tr: Vec<[f32; 3]> = traj
            .sample_times(0.5)
            .into_iter()
            .map(|t| {
                let p = traj.position(t);
                [p[0] as f32, p[1] as f32, altitude]
            })
            .collect();
        rec.log_static(
            "world/trajectory",
            &rerun::LineStrips3D::new([tr]).with_colors([rerun::Color::from_rgb(148, 103, 189)]),
        )
        .map_err(err)?;
        let arm = world.spec.vehicles.uav.arm as f32;
        let g = &world.spec.vehicles.ugv;
        rec.log_static(
            "world/ugv/body",
            &rerun::Boxes3D::from_half_sizes([[g.length as f32 / 2.0, g.width as f32 / 2.0, 0.15]])
                .with_colors([rerun::Color::from_rgb(230, 160, 20)]),
        )
        .map_err(err)?;
        Ok(Self {
            rec,
            altitude,
            arm,
            errors: None,
        })
    }

    /// The first error met while logging steps (logging never stops the mission).
    pub fn error(&self) -> Option<&str> {
        self.errors.as_deref()
    }

    fn log_step(&mut self, m: &Mission) -> Result<(), LogError> {
        let rec = &self.rec;
        let t = m.time();
        rec.set_duration_secs("sim_time", t);
        let r = m.reference(t);
        let poses = m.uav_poses();
        // All UAV bodies in one entity: one log call per step instead of one per UAV.
        let centers: Vec<[f32; 3]> = poses.iter().map(|(p, _)| *p).collect();
        let quats: Vec<rerun::components::RotationQuat> =
            poses.iter().map(|(_, q)| rot(*q)).collect();
        rec.log(
            "world/uavs",
            &rerun::Boxes3D::from_centers_and_half_sizes(
                centers.clone(),
                vec![[self.arm, self.arm, 0.05]; centers.len()],
            )
            .with_quaternions(quats)
            .with_colors([rerun::Color::from_rgb(40, 40, 200)]),
        )
        .map_err(err)?;
        let mut ring = centers.clone();
        if let Some(first) = ring.first().copied() {
            ring.push(first);
        }
        let ground: Vec<[f32; 3]> = ring.iter().map(|p| [p[0], p[1], 0.05]).collect();
        rec.log("world/formation/polygon", &rerun::LineStrips3D::new([ring]))
            .map_err(err)?;
        rec.log(
            "world/formation/ground",
            &rerun::LineStrips3D::new([ground]).with_colors([rerun::Color::from_rgb(200, 200, 40)]),
        )
        .map_err(err)?;
        let slots: Vec<[f32; 3]> = m
            .slots()
            .iter()
            .map(|c| {
                let s = r.slot(*c);
                [s[0] as f32, s[1] as f32, self.altitude]
            })
            .collect();
        rec.log(
            "world/formation/slots",
            &rerun::Points3D::new(slots.clone())
                .with_radii([0.2])
                .with_colors([rerun::Color::from_rgb(0, 200, 0)]),
        )
        .map_err(err)?;
        let meas: Vec<[f32; 3]> = m
            .measured()
            .iter()
            .map(|p| [p[0] as f32, p[1] as f32, self.altitude])
            .collect();
        rec.log(
            "world/formation/measured",
            &rerun::Points3D::new(meas)
                .with_radii([0.12])
                .with_colors([rerun::Color::from_rgb(220, 0, 0)]),
        )
        .map_err(err)?;
        let (up, uq) = m.ugv_pose3();
        rec.log(
            "world/ugv",
            &rerun::Transform3D::from_translation_rotation(up, rot(uq)),
        )
        .map_err(err)?;
        // One entity per scalar family, one series per UAV.
        let ex: Vec<f64> = centers
            .iter()
            .zip(&slots)
            .map(|(p, s)| (p[0] - s[0]) as f64)
            .collect();
        let ey: Vec<f64> = centers
            .iter()
            .zip(&slots)
            .map(|(p, s)| (p[1] - s[1]) as f64)
            .collect();
        rec.log("metrics/error_x", &rerun::Scalars::new(ex))
            .map_err(err)?;
        rec.log("metrics/error_y", &rerun::Scalars::new(ey))
            .map_err(err)?;
        let n = centers.len().max(1) as f64;
        let actual = centers
            .iter()
            .map(|p| (p[0] as f64 - r.leader[0]).hypot(p[1] as f64 - r.leader[1]))
            .sum::<f64>()
            / n;
        rec.log(
            "metrics/size",
            &rerun::Scalars::new([r.scale * m.r_max(), actual]),
        )
        .map_err(err)?;
        rec.log(
            "metrics/ugv_clearance",
            &rerun::Scalars::new([m.ugv_clearance()]),
        )
        .map_err(err)?;
        rec.log(
            "metrics/speed",
            &rerun::Scalars::new([r.velocity[0].hypot(r.velocity[1])]),
        )
        .map_err(err)?;
        Ok(())
    }
}

impl MissionLog for Recorder {
    fn log(&mut self, mission: &Mission) {
        if self.errors.is_none() {
            if let Err(e) = self.log_step(mission) {
                self.errors = Some(e.to_string());
            }
        }
    }
}

/// Read a recording back with rerun's own decoder: the entity paths it holds and the
/// total number of rows over all its chunks.
pub fn recorded_entities(
    path: &Path,
) -> Result<(std::collections::BTreeSet<String>, usize), LogError> {
    let file = std::fs::File::open(path).map_err(|e| LogError::Create {
        path: path.display().to_string(),
        msg: e.to_string(),
    })?;
    let mut entities = std::collections::BTreeSet::new();
    let mut rows = 0usize;
    let decoder =
        re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(file)).map_err(err)?;
    for msg in decoder {
        if let rerun::external::re_log_types::LogMsg::ArrowMsg(_, arrow) = msg.map_err(err)? {
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).map_err(err)?;
            rows += chunk.num_rows();
            entities.insert(chunk.entity_path().to_string());
        }
    }
    Ok((entities, rows))
}
