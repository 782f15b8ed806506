//! The shapes of the Fetch arm's generated data ([`crate::fetch_arm_model`]): its bodies,
//! hinges and start poses. Apart from the dynamics ([`crate::fetch_arm`]), so that the
//! generated file imports them one way.

/// The arm's hinges.
pub const DOF: usize = 7;

/// One rigid body of the arm (generated data).
#[derive(Debug, Clone, Copy)]
pub struct ArmBody {
    /// The parent body's index, `None` for the shoulder (whose parent is the fixed torso).
    pub parent: Option<usize>,
    /// Position in the parent's frame (m).
    pub pos: [f64; 3],
    /// Orientation in the parent's frame (w, x, y, z).
    pub quat: [f64; 4],
    /// The hinge that turns it, if any (index into the joints).
    pub hinge: Option<usize>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body's frame (m).
    pub com: [f64; 3],
    /// Inertia about the centre of mass in the body's frame (kg·m², row-major 3×3).
    pub inertia: [f64; 9],
}

/// One hinge of the arm (generated data).
#[derive(Debug, Clone, Copy)]
pub struct ArmJoint {
    /// Axis in its body's frame.
    pub axis: [f64; 3],
    /// Range (rad); infinite for an unlimited hinge.
    pub range: [f64; 2],
    /// Armature (kg·m²).
    pub armature: f64,
    /// Damping (N·m·s/rad).
    pub damping: f64,
    /// Stiffness (N·m/rad) towards `springref`.
    pub stiffness: f64,
    /// The spring's rest angle (rad).
    pub springref: f64,
    /// The range's soft constraint: solref (time constant, damping ratio).
    pub limit_solref: [f64; 2],
    /// The range's soft constraint: solimp (d0, dmax, width, midpoint, power).
    pub limit_solimp: [f64; 5],
    /// The hinge's inverse weight at qpos0 (the range constraint's regulariser).
    pub invweight: f64,
}

/// Where a task's episodes start (generated data): the arm's base differs between tasks.
#[derive(Debug, Clone, Copy)]
pub struct ArmStart {
    /// The torso's position in the world (m).
    pub root_pos: [f64; 3],
    /// The torso's orientation (w, x, y, z).
    pub root_quat: [f64; 4],
    /// The hinges' angles (rad).
    pub joints: [f64; DOF],
    /// The grip site (m).
    pub grip: [f64; 3],
    /// The table's centre (m).
    pub table_centre: [f64; 3],
    /// The table's half extents (m).
    pub table_half: [f64; 3],
}
