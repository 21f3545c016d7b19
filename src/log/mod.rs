//! Rerun recordings of a mission: the static scene (obstacles, corridor, waypoints of each
//! planning stage, fitting nodes, T_r) and, at the log rate, every UAV's pose and body,
//! the formation polygon, its rigid graph and its ground projection, each UGV
//! (`world/ugvs/<id>`), desired slots, noisy measurements, the faults (UAVs lost red,
//! sensor out orange; the graph before and after a rebuild), and scalar series (per-UAV errors, formation sizes, UGV clearance,
//! speed) on the `sim_time` timeline, Z up. The recorder is a component of the mission's
//! scheduler (stage `Log`) that reads only the mission state; the file is complete once
//! the mission is finished (or the recorder dropped).
//!
//! Per-step data is buffered in plain arrays and sent column-wise (`send_columns`) every
//! [`FLUSH_ROWS`] rows and when the recorder is dropped; what never changes (body sizes,
//! colours, radii) is logged once as static data. Row-wise `log` calls, one per entity
//! and step, cost more than the simulation itself.

mod faults;
mod scene;
mod sensing;

use crate::pipeline::MissionSetup;
use crate::sim::{Component, ComponentError, Rate, State, Stop};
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
    sensing: sensing::SensingViews,
    faults: faults::FaultViews,
}

/// Buffered per-step data, one entry (or one entry per UAV) per row.
#[derive(Default)]
struct Columns {
    times: Vec<f64>,
    n: usize,
    uav_centers: Vec<[f32; 3]>,
    uav_quats: Vec<rerun::components::RotationQuat>,
    /// Per UAV per row: blue, or red once lost, orange while its sensor is out.
    uav_colors: Vec<rerun::Color>,
    /// The rigid graph's edges, `graph_n[row]` of them per row.
    graph: Vec<[[f32; 3]; 2]>,
    graph_n: Vec<usize>,
    polygon: Vec<Vec<[f32; 3]>>,
    ground: Vec<Vec<[f32; 3]>>,
    slots: Vec<[f32; 3]>,
    measured: Vec<[f32; 3]>,
    /// Per UGV (by id): its pose at each row.
    ugv_pos: Vec<Vec<[f32; 3]>>,
    ugv_quat: Vec<Vec<rerun::components::RotationQuat>>,
    scalars: Scalars,
}

/// The buffered scalar series.
#[derive(Default)]
struct Scalars {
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

impl Recorder {
    /// Open `path` and log the static scene of the mission `setup` describes; steps are
    /// recorded at the world's `sim.log_hz`.
    pub fn create(path: &Path, setup: &MissionSetup) -> Result<Self, LogError> {
        let world = &setup.world;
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
        scene::log_ground_map(&rec, &setup.problem)?;
        scene::log_obstacles(&rec, &world.obstacles)?;
        scene::log_plan(&rec, setup)?;
        let arm = world.spec.vehicles.uav.arm as f32;
        for (j, g) in world.spec.vehicles.ugv_specs().iter().enumerate() {
            rec.log_static(
                format!("world/ugvs/{j}/body"),
                &rerun::Boxes3D::from_half_sizes([[
                    g.length as f32 / 2.0,
                    g.width as f32 / 2.0,
                    0.15,
                ]])
                .with_colors([rerun::Color::from_rgb(230, 160, 20)])
                .with_labels([format!("UGV {j}")]),
            )
            .map_err(err)?;
        }
        let sim = &world.spec.sim;
        Ok(Self {
            rec: Some(rec),
            rate: Rate::hz(sim.log_hz, sim.physics_hz),
            altitude,
            arm,
            errors: None,
            buf: Columns::default(),
            statics_done: false,
            sensing: sensing::SensingViews::default(),
            faults: faults::FaultViews::default(),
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
            &rerun::Boxes3D::update_fields().with_half_sizes(vec![[self.arm, self.arm, 0.05]; n]),
        )
        .map_err(err)?;
        rec.log_static(
            "world/formation/ground",
            &rerun::LineStrips3D::update_fields()
                .with_colors([rerun::Color::from_rgb(200, 200, 40)]),
        )
        .map_err(err)?;
        rec.log_static(
            "world/formation/graph",
            &rerun::LineStrips3D::update_fields()
                .with_colors([rerun::Color::from_rgb(120, 120, 230)])
                .with_radii([0.04]),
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
        for (id, u) in st.uavs.iter() {
            b.uav_centers.push(u.pose.position);
            b.uav_quats.push(rot(u.pose.rotation));
            b.uav_colors.push(faults::uav_color(st, id));
        }
        let graph = faults::graph_edges(st, alt);
        b.graph_n.push(graph.len());
        b.graph.extend(graph);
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
            b.scalars.error_x.push(e[0]);
            b.scalars.error_y.push(e[1]);
        }
        for u in st.uavs.values() {
            b.measured
                .push([u.measured[0] as f32, u.measured[1] as f32, alt]);
        }
        b.ugv_pos.resize(st.ugvs.len(), Vec::new());
        b.ugv_quat.resize(st.ugvs.len(), Vec::new());
        for ((g, pos), quat) in st
            .ugvs
            .values()
            .zip(b.ugv_pos.iter_mut())
            .zip(b.ugv_quat.iter_mut())
        {
            pos.push(g.pose.position);
            quat.push(rot(g.pose.rotation));
        }
        b.scalars.size.push(d.ideal_size);
        b.scalars.size.push(d.actual_size);
        b.scalars.clearance.push(d.ugv_clearance);
        b.scalars.speed.push(r.velocity[0].hypot(r.velocity[1]));
        if b.times.len() >= FLUSH_ROWS {
            self.flush()?;
        }
        let rec = self
            .rec
            .as_ref()
            .ok_or_else(|| LogError::Write("the recording is already complete".into()))?;
        self.faults.log(rec, st, alt)?;
        self.sensing.log(rec, st, alt)
    }

    /// Send the buffered rows as columns on `sim_time` and clear the buffer.
    fn flush(&mut self) -> Result<(), LogError> {
        let mut b = std::mem::take(&mut self.buf);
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
                .with_colors(b.uav_colors)
                .columns(per_uav()),
        )?;
        send_columns(
            rec,
            time(),
            "world/formation/graph",
            rerun::LineStrips3D::update_fields()
                .with_strips(b.graph)
                .columns(b.graph_n),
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
        let (ugv_pos, ugv_quat) = (
            std::mem::take(&mut b.ugv_pos),
            std::mem::take(&mut b.ugv_quat),
        );
        for (j, (pos, quat)) in ugv_pos.into_iter().zip(ugv_quat).enumerate() {
            send_columns(
                rec,
                time(),
                &format!("world/ugvs/{j}"),
                rerun::Transform3D::update_fields()
                    .with_many_translation(pos)
                    .with_many_quaternion(quat)
                    .columns(ones()),
            )?;
        }
        Self::flush_scalars(rec, b.scalars, time, b.n)
    }

    /// The scalar series of the buffered rows: one entity per family, one series per UAV.
    fn flush_scalars(
        rec: &rerun::RecordingStream,
        b: Scalars,
        time: impl Fn() -> [rerun::TimeColumn; 1],
        n: usize,
    ) -> Result<(), LogError> {
        let rows = b.speed.len();
        let per_uav = || std::iter::repeat_n(n, rows);
        let ones = || std::iter::repeat_n(1usize, rows);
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
