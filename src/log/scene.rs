//! The static scene of a recording: the grid map on the ground, the obstacles, the safe
//! corridor, the paths of each planning stage, the fitting nodes and T_r.

use super::{err, rot, yaw_quat, LogError};
use crate::pipeline::MissionSetup;
use crate::plan::Problem;
use crate::world::Obstacle;

/// The grid map on the ground as a textured quad (`world/map`): obstacles dark, free
/// cells shaded by F_o from orange (at an obstacle) to white (at r_F and beyond). Texture
/// row k is grid row k (y upwards), so no flip is needed.
pub(super) fn log_ground_map(
    rec: &rerun::RecordingStream,
    problem: &Problem,
) -> Result<(), LogError> {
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
    rec.log_static(
        "world/map",
        &ground_texture(rgb, nx, ny, problem.map.cell, 0.01),
    )
    .map_err(err)
}

/// A texture of `nx` × `ny` RGB cells of edge `cell` on a quad at height `z` over the
/// map (texture row k is grid row k, y upwards).
pub(super) fn ground_texture(
    rgb: Vec<u8>,
    nx: usize,
    ny: usize,
    cell: f64,
    z: f32,
) -> rerun::Mesh3D {
    let (w, h) = ((nx as f64 * cell) as f32, (ny as f64 * cell) as f32);
    rerun::Mesh3D::new([[0.0, 0.0, z], [w, 0.0, z], [w, h, z], [0.0, h, z]])
        .with_triangle_indices([[0u32, 1, 2], [0, 2, 3]])
        .with_vertex_texcoords([[0.0f32, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        .with_albedo_texture_image(rerun::Image::from_rgb24(rgb, [nx as u32, ny as u32]))
}

/// Trunks as cylinders, buildings and walls as boxes.
pub(super) fn log_obstacles(
    rec: &rerun::RecordingStream,
    obstacles: &[Obstacle],
) -> Result<(), LogError> {
    let (mut cc, mut cl, mut cr) = (Vec::new(), Vec::new(), Vec::new());
    let (mut bc, mut bh, mut bq) = (Vec::new(), Vec::new(), Vec::new());
    for o in obstacles {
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
    Ok(())
}

/// The corridor (region and boundary), W_ini, W_opt, W_fin, the fitting nodes and T_r at
/// the flight altitude.
pub(super) fn log_plan(rec: &rerun::RecordingStream, setup: &MissionSetup) -> Result<(), LogError> {
    let problem: &Problem = &setup.problem;
    let (plan, d) = (setup.output(), setup.detail());
    let (traj, nodes) = (setup.traj(), &setup.trajectory.fit.nodes);
    let altitude = setup.world.spec.mission.altitude as f32;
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
        let boundary: Vec<[f32; 3]> = d.corridor.boundary.iter().map(|&i| cell(i, 0.05)).collect();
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
    Ok(())
}
