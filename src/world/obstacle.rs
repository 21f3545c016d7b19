//! Validated obstacle geometry shared by the rasterizer and the physics world.

/// An obstacle standing on the ground, as a 2D footprint extruded to `height`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Obstacle {
    Cylinder {
        center: [f64; 2],
        radius: f64,
        height: f64,
    },
    Box {
        center: [f64; 2],
        half: [f64; 2],
        yaw: f64,
        height: f64,
    },
}

impl Obstacle {
    /// Signed horizontal distance from `p` to the footprint (negative inside).
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match *self {
            Obstacle::Cylinder { center, radius, .. } => {
                (p[0] - center[0]).hypot(p[1] - center[1]) - radius
            }
            Obstacle::Box {
                center, half, yaw, ..
            } => {
                let (s, c) = yaw.sin_cos();
                let dx = p[0] - center[0];
                let dy = p[1] - center[1];
                // Point in the box frame.
                let lx = (c * dx + s * dy).abs() - half[0];
                let ly = (-s * dx + c * dy).abs() - half[1];
                let outside = lx.max(0.0).hypot(ly.max(0.0));
                outside + lx.max(ly).min(0.0)
            }
        }
    }

    /// Centre of the footprint.
    pub fn center(&self) -> [f64; 2] {
        match *self {
            Obstacle::Cylinder { center, .. } | Obstacle::Box { center, .. } => center,
        }
    }

    /// Height above the ground.
    pub fn height(&self) -> f64 {
        match *self {
            Obstacle::Cylinder { height, .. } | Obstacle::Box { height, .. } => height,
        }
    }

    /// Radius of a circle around the centre that contains the footprint.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Obstacle::Cylinder { radius, .. } => radius,
            Obstacle::Box { half, .. } => half[0].hypot(half[1]),
        }
    }
}
