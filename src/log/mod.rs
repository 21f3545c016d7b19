//! Rerun recordings of a mission: the static scene (obstacles, corridor, waypoints of each
//! planning stage, fitting nodes, T_r) and, at the log rate, every UAV's pose and body,
//! the formation polygon and its ground projection, the UGV, desired slots, noisy
//! measurements, and scalar series (per-UAV errors, formation sizes, UGV clearance,
//! speed) on the `sim_time` timeline, Z up. The recorder is a component of the mission's
//! scheduler (stage `Log`) that reads only the mission state; the file is complete once
//! the mission is finished (or the recorder dropped).
//!
//! Per-step data is buffered in plain arrays and sent column-wise (`send_columns`) every
//! [`FLUSH_ROWS`] rows and when the recorder is dropped; what never changes (body sizes,
//! colours, radii) is logged once as static data. Row-wise `log` calls, one per entity
//! and step, cost more than the simulation itself.

use crate::pipeline::MissionSetup;
use crate::plan::Problem;
use crate::sim::{Component, ComponentError, Rate, State, Stop};
use crate::world::Obstacle;
use std::path::Path;

/// Failure to open or write a recording.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{path}: cannot create the recording: {msg}")]
    Create { path: String, msg: String },
    #[error("recording: {0}")]
    Write(String),
}

/// Send one entity's buffered rows (what an archetype's `columns(..)` returned) on the
/// given time column.
fn send_columns<I>(
    rec: &rerun::RecordingStream,
    time: [rerun::TimeColumn; 1],
    path: &str,
    cols: Result<I, rerun::SerializationError>,
) -> Result<(), LogError>
where
    I: IntoIterator<Item = rerun::SerializedComponentColumn>,
{
    rec.send_columns(path, time, cols.map_err(err)?)
        .map_err(err)
}

/// Rows buffered before they are sent as columns.
pub const FLUSH_ROWS: usize = 512;

/// A rerun recording written while a mission flies.
pub struct Recorder {
    /// `None` once the file is complete.
    rec: Option<rerun::RecordingStream>,
    rate: Rate,
    altitude: f32,
    arm: f32,
    errors: Option<String>,
    buf: Columns,
    /// Static per-UAV components are logged with the first step (the UAV count is
    /// known then).
    statics_done: bool,
}

/// Buffered per-step data, one entry (or one entry per UAV) per row.
#[derive(Default)]
struct Columns {
    times: Vec<f64>,
    n: usize,
    uav_centers: Vec<[f32; 3]>,
    uav_quats: Vec<rerun::components::RotationQuat>,
    polygon: Vec<Vec<[f32; 3]>>,
    ground: Vec<Vec<[f32; 3]>>,
    slots: Vec<[f32; 3]>,
    measured: Vec<[f32; 3]>,
    ugv_pos: Vec<[f32; 3]>,
    ugv_quat: Vec<rerun::components::RotationQuat>,
    error_x: Vec<f64>,
    error_y: Vec<f64>,
    size: Vec<f64>,
    clearance: Vec<f64>,
    speed: Vec<f64>,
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

/// The grid map on the ground as a textured quad (`world/map`): obstacles dark, free
/// cells shaded by F_o from orange (at an obstacle) to white (at r_F and beyond). Texture
/// row k is grid row k (y upwards), so no flip is needed.
fn log_ground_map(rec: &rerun::RecordingStream, problem: &Problem) -> Result<(), LogError> {
    let (nx, ny) = (problem.map.nx, problem.map.ny);
    let f = &problem.f_o;
    if nx == 0 || ny == 0 || f.values.len() != nx * ny || problem.map.occupied.len() != nx * ny {
        return Ok(());
    }
    let clamp = f.clamp.max(1e-6);
    let mut rgb = Vec::with_capacity(nx * ny * 3);
    for (v, occ) in f.values.iter().zip(&problem.map.occupied) {
        if *occ {
            rgb.extend_from_slice(&[50, 50, 50]);
        } else {
            let t = (v / clamp).clamp(0.0, 1.0);
            let mix = |a: f32, b: f32| (a + (b - a) * t) as u8;
            rgb.extend_from_slice(&[mix(255.0, 245.0), mix(140.0, 245.0), mix(60.0, 245.0)]);
        }
    }
    let (w, h) = (
        (nx as f64 * problem.map.cell) as f32,
        (ny as f64 * problem.map.cell) as f32,
    );
    let image = rerun::Image::from_rgb24(rgb, [nx as u32, ny as u32]);
    rec.log_static(
        "world/map",
        &rerun::Mesh3D::new([
            [0.0, 0.0, 0.01],
            [w, 0.0, 0.01],
            [w, h, 0.01],
            [0.0, h, 0.01],
        ])
        .with_triangle_indices([[0u32, 1, 2], [0, 2, 3]])
        .with_vertex_texcoords([[0.0f32, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        .with_albedo_texture_image(image),
    )
    .map_err(err)
}

impl Recorder {
    /// Open `path` and log the static scene of the mission `setup` describes; steps are
    /// recorded at the world's `sim.log_hz`.
    pub fn create(path: &Path, setup: &MissionSetup) -> Result<Self, LogError> {
        let (world, problem) = (&setup.world, &setup.problem);
        let (plan, d) = (setup.output(), setup.detail());
        let (traj, nodes) = (setup.traj(), &setup.trajectory.fit.nodes);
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
        log_ground_map(&rec, problem)?;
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
        {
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
        let sim = &world.spec.sim;
        Ok(Self {
            rec: Some(rec),
            rate: Rate::hz(sim.log_hz, sim.physics_hz),
            altitude,
            arm,
            errors: None,
            buf: Columns::default(),
            statics_done: false,
        })
    }

    /// The first error met while logging steps (logging never stops the mission).
    pub fn error(&self) -> Option<&str> {
        self.errors.as_deref()
    }

    fn stream(&self) -> Result<&rerun::RecordingStream, LogError> {
        self.rec
            .as_ref()
            .ok_or_else(|| LogError::Write("the recording is already complete".into()))
    }

    /// Log what never changes for the per-step entities (once, with the first step).
    fn log_statics(&self, n: usize) -> Result<(), LogError> {
        let rec = self.stream()?;
        rec.log_static(
            "world/uavs",
            &rerun::Boxes3D::update_fields()
                .with_half_sizes(vec![[self.arm, self.arm, 0.05]; n])
                .with_colors([rerun::Color::from_rgb(40, 40, 200)]),
        )
        .map_err(err)?;
        rec.log_static(
            "world/formation/ground",
            &rerun::LineStrips3D::update_fields()
                .with_colors([rerun::Color::from_rgb(200, 200, 40)]),
        )
        .map_err(err)?;
        rec.log_static(
            "world/formation/slots",
            &rerun::Points3D::update_fields()
                .with_radii([0.2])
                .with_colors([rerun::Color::from_rgb(0, 200, 0)]),
        )
        .map_err(err)?;
        rec.log_static(
            "world/formation/measured",
            &rerun::Points3D::update_fields()
                .with_radii([0.12])
                .with_colors([rerun::Color::from_rgb(220, 0, 0)]),
        )
        .map_err(err)?;
        Ok(())
    }

    /// Buffer one step; send the columns when [`FLUSH_ROWS`] rows are waiting.
    fn log_step(&mut self, st: &State) -> Result<(), LogError> {
        let r = &st.reference.now;
        let d = &st.derived;
        let n = st.uavs.len();
        if !self.statics_done {
            self.log_statics(n)?;
            self.statics_done = true;
        }
        if self.buf.n != n && !self.buf.times.is_empty() {
            self.flush()?;
        }
        let alt = self.altitude;
        let b = &mut self.buf;
        b.n = n;
        b.times.push(st.time());
        let first = b.uav_centers.len();
        for u in st.uavs.values() {
            b.uav_centers.push(u.pose.position);
            b.uav_quats.push(rot(u.pose.rotation));
        }
        let mut ring = b.uav_centers[first..].to_vec();
        if let Some(f) = ring.first().copied() {
            ring.push(f);
        }
        b.ground
            .push(ring.iter().map(|p| [p[0], p[1], 0.05]).collect());
        b.polygon.push(ring);
        // Every row as wide as the fleet: NaN where a UAV has no slot.
        for k in 0..n {
            let (s, e) = match (d.slots.get(k), d.errors.get(k)) {
                (Some(s), Some(e)) => ([s[0] as f32, s[1] as f32, alt], *e),
                _ => ([f32::NAN; 3], [f64::NAN; 2]),
            };
            b.slots.push(s);
            b.error_x.push(e[0]);
            b.error_y.push(e[1]);
        }
        for u in st.uavs.values() {
            b.measured
                .push([u.measured[0] as f32, u.measured[1] as f32, alt]);
        }
        let ugv = st.ugvs.values().next().map(|g| g.pose).unwrap_or_default();
        b.ugv_pos.push(ugv.position);
        b.ugv_quat.push(rot(ugv.rotation));
        b.size.push(d.ideal_size);
        b.size.push(d.actual_size);
        b.clearance.push(d.ugv_clearance);
        b.speed.push(r.velocity[0].hypot(r.velocity[1]));
        if b.times.len() >= FLUSH_ROWS {
            self.flush()?;
        }
        Ok(())
    }

    /// Send the buffered rows as columns on `sim_time` and clear the buffer.
    fn flush(&mut self) -> Result<(), LogError> {
        let b = std::mem::take(&mut self.buf);
        let rows = b.times.len();
        if rows == 0 {
            return Ok(());
        }
        let rec = self.stream()?;
        let time = || {
            [rerun::TimeColumn::new_duration_secs(
                "sim_time",
                b.times.iter().copied(),
            )]
        };
        let per_uav = || std::iter::repeat_n(b.n, rows);
        let ones = || std::iter::repeat_n(1usize, rows);
        send_columns(
            rec,
            time(),
            "world/uavs",
            rerun::Boxes3D::update_fields()
                .with_centers(b.uav_centers)
                .with_quaternions(b.uav_quats)
                .columns(per_uav()),
        )?;
        send_columns(
            rec,
            time(),
            "world/formation/polygon",
            rerun::LineStrips3D::update_fields()
                .with_strips(b.polygon)
                .columns(ones()),
        )?;
        send_columns(
            rec,
            time(),
            "world/formation/ground",
            rerun::LineStrips3D::update_fields()
                .with_strips(b.ground)
                .columns(ones()),
        )?;
        send_columns(
            rec,
            time(),
            "world/formation/slots",
            rerun::Points3D::update_fields()
                .with_positions(b.slots)
                .columns(per_uav()),
        )?;
        send_columns(
            rec,
            time(),
            "world/formation/measured",
            rerun::Points3D::update_fields()
                .with_positions(b.measured)
                .columns(per_uav()),
        )?;
        send_columns(
            rec,
            time(),
            "world/ugv",
            rerun::Transform3D::update_fields()
                .with_many_translation(b.ugv_pos)
                .with_many_quaternion(b.ugv_quat)
                .columns(ones()),
        )?;
        // One entity per scalar family, one series per UAV.
        send_columns(
            rec,
            time(),
            "metrics/error_x",
            rerun::Scalars::new(b.error_x).columns(per_uav()),
        )?;
        send_columns(
            rec,
            time(),
            "metrics/error_y",
            rerun::Scalars::new(b.error_y).columns(per_uav()),
        )?;
        send_columns(
            rec,
            time(),
            "metrics/size",
            rerun::Scalars::new(b.size).columns(std::iter::repeat_n(2usize, rows)),
        )?;
        send_columns(
            rec,
            time(),
            "metrics/ugv_clearance",
            rerun::Scalars::new(b.clearance).columns(ones()),
        )?;
        send_columns(
            rec,
            time(),
            "metrics/speed",
            rerun::Scalars::new(b.speed).columns(ones()),
        )?;
        Ok(())
    }
}

impl Recorder {
    /// Send what is buffered and complete the file (the stream writes it out as it is
    /// dropped); the first error met while recording, if any.
    pub fn complete(&mut self) -> Result<(), LogError> {
        if self.errors.is_none() && self.rec.is_some() {
            if let Err(e) = self.flush() {
                self.errors = Some(e.to_string());
            }
        }
        drop(self.rec.take());
        match &self.errors {
            Some(e) => Err(LogError::Write(e.clone())),
            None => Ok(()),
        }
    }
}

impl Drop for Recorder {
    /// Complete the file if the mission did not (an error here has nobody to go to; a
    /// mission's finish hook reports it).
    fn drop(&mut self) {
        if self.rec.is_some() {
            if let Err(e) = self.complete() {
                eprintln!("error: {e}");
            }
        }
    }
}

impl Component for Recorder {
    fn name(&self) -> &str {
        "recorder"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    /// Logging never stops the mission: the first error is kept and reported by
    /// [`Component::finish`].
    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        if self.errors.is_none() {
            if let Err(e) = self.log_step(state) {
                self.errors = Some(e.to_string());
            }
        }
        Ok(())
    }

    fn finish(&mut self, state: &State) -> Result<(), ComponentError> {
        if self.errors.is_none()
            && self.rec.is_some()
            && self.buf.times.last() != Some(&state.time())
        {
            // The state the mission ended on.
            if let Err(e) = self.log_step(state) {
                self.errors = Some(e.to_string());
            }
        }
        self.complete().map_err(|e| ComponentError {
            component: "recorder".into(),
            message: e.to_string(),
        })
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
