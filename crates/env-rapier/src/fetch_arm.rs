//! The Fetch arm behind the gripper, integrated in joint space with MuJoCo's own equations:
//! the seven hinges from the shoulder out, with the masses, inertias, armature, damping,
//! stiffness and ranges MuJoCo compiles from Gymnasium-Robotics' model
//! ([`crate::fetch_arm_model`]), pulled by the mocap weld as MuJoCo's solver pulls it — a
//! soft equality constraint (solref, solimp, the regulariser from the body's inverse weights)
//! solved exactly, then an Euler step with implicit damping.
//!
//! Why an arm and not just a point that follows its target: under commands held for many
//! steps the arm is what decides where the gripper goes — it lags about a third of each
//! displacement, answers x less readily than z, slows as it stretches and stops at its reach
//! and its joints' limits — and none of that shows under random actions, which average to no
//! motion. The fingers rest on the table (or the floor) as MuJoCo's soft contact holds them,
//! with friction, inside the same solve: pressed down, the gripper creeps across the table at
//! a third to a half of its free speed, as MuJoCo's does. Contact with objects stays rapier's:
//! the palm follows the arm's grip, and where an object stops it, the arm is put back where
//! the palm is ([`FetchArm::follow`]).

use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, Unit, UnitQuaternion, Vector3};

use gadrl_tasks::FetchKind;

pub use crate::fetch_arm_data::{ArmStart, DOF};
use crate::fetch_arm_model::{
    BODIES, CONTACT_FRICTION, CONTACT_MARGIN, CONTACT_SOLIMP, CONTACT_SOLREF, FINGER_FOOTPRINT,
    FINGER_INVWEIGHT, FINGER_TIP, GRAVITY, GRIP_SITE, JOINTS, PICK_AND_PLACE, PUSH, REACH, SLIDE,
    WELDED, WELD_INVWEIGHT, WELD_SOLIMP, WELD_SOLREF,
};

/// MuJoCo's own timestep is 2 ms; 5 ms keeps the paths within a millimetre of it at less
/// than half the cost (the weld's 20 ms time constant is four of these).
pub const STEP: f64 = 0.005;

type Vec7 = SVector<f64, DOF>;
type Mat7 = SMatrix<f64, DOF, DOF>;
type Jac = SMatrix<f64, 3, DOF>;

impl ArmStart {
    /// The height of the surface under fingertips at `(x, y, z)`: the table's top while any
    /// of their footprint is over it and they are not below it (beside the table, under its
    /// top, its side is rapier's contact: taken for the top, it would be a deep penetration
    /// and a huge force), else the floor.
    fn surface_under(&self, x: f64, y: f64, z: f64) -> f64 {
        let (c, h, f) = (self.table_centre, self.table_half, FINGER_FOOTPRINT);
        let top = c[2] + h[2];
        let over = (x - c[0]).abs() <= h[0] + f[0] && (y - c[1]).abs() <= h[1] + f[1];
        if over && z > top - TABLE_TOP_DEPTH {
            top
        } else {
            0.0
        }
    }
}

/// How far below the table's top the fingertips may be and still rest on it: a contact
/// penetrates a few millimetres at most, deeper means they came in from the side.
const TABLE_TOP_DEPTH: f64 = 0.01;

impl ArmStart {
    /// The start of a Fetch task.
    pub fn of(kind: FetchKind) -> &'static ArmStart {
        match kind {
            FetchKind::Reach => &REACH,
            FetchKind::Push => &PUSH,
            FetchKind::Slide => &SLIDE,
            FetchKind::PickAndPlace => &PICK_AND_PLACE,
        }
    }
}

/// Where every body is for a posture.
struct Kinematics {
    /// Orientations composed as MuJoCo composes `xquat` (the sign matters: Gymnasium adds
    /// (1, 0, 1, 0) to the gripper's).
    quat: [UnitQuaternion<f64>; BODIES.len()],
    rot: [Matrix3<f64>; BODIES.len()],
    pos: [Vector3<f64>; BODIES.len()],
    /// Each hinge's axis and origin in the world.
    axis: [(Vector3<f64>, Vector3<f64>); DOF],
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn quat_of(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// Whether hinge `k` turns body `i` (it is on the path from the shoulder to `i`).
fn moves(k: usize, mut i: usize) -> bool {
    loop {
        if BODIES[i].hinge == Some(k) {
            return true;
        }
        match BODIES[i].parent {
            Some(p) => i = p,
            None => return false,
        }
    }
}

/// MuJoCo's impedance for a constraint violated by `x` (solimp: d0, dmax, width, mid, power).
fn impedance(x: f64, solimp: [f64; 5]) -> f64 {
    let [d0, dmax, width, mid, power] = solimp;
    let x = (x.abs() / width).min(1.0);
    let y = if x < mid {
        x.powf(power) / mid.powf(power - 1.0)
    } else {
        1.0 - (1.0 - x).powf(power) / (1.0 - mid).powf(power - 1.0)
    };
    d0 + (dmax - d0) * y
}

/// The Fetch arm's state and its mocap target.
#[derive(Debug, Clone)]
pub struct FetchArm {
    start: &'static ArmStart,
    q: Vec7,
    v: Vec7,
    /// The mass distribution of this control step, taken at its first physics step.
    mass: Option<Mass>,
    mocap_pos: Vector3<f64>,
    mocap_quat: UnitQuaternion<f64>,
}

/// MuJoCo's reference acceleration stiffness and damping for a solref.
fn spring_of(solref: [f64; 2], dmax: f64) -> (f64, f64) {
    let [timeconst, dampratio] = solref;
    let b = 2.0 / (dmax * timeconst);
    let k = 1.0 / (dmax * dmax * timeconst * timeconst * dampratio * dampratio);
    (k, b)
}

/// Constraint rows: the weld's six, one per hinge (its range, when beyond it), and the
/// fingers' contact with the surface under them as a pyramid of four (normal ± friction
/// along x and y).
const ROWS: usize = 6 + DOF + 4;
/// The first contact row.
const CONTACT: usize = 6 + DOF;
/// MuJoCo's fingers rest on a surface at eight box corners of six pyramid rows each; the one
/// contact here stands for them all, its rows that much stiffer. Fitted (not derived: it
/// lumps what one point cannot hold) to native MuJoCo's sustained runs of seeds 1000–1179,
/// with [`SLIDE_FRICTION_Y`]; judged on held-out seeds in `tests/fidelity.rs`.
const CONTACT_STIFFENING: f64 = 4.0;
/// Friction along the fingers' own slide axis (y) relative to across it: MuJoCo's finger
/// joints give a little along it, so a pressed gripper slides more readily that way. Fitted
/// with [`CONTACT_STIFFENING`].
const SLIDE_FRICTION_Y: f64 = 0.8;

/// A posture's mass distribution, taken once per control step (the arm turns by a few
/// degrees over one): M⁻¹, gravity's joint forces, (M + hD)⁻¹ M.
#[derive(Debug, Clone, Copy)]
struct Mass {
    inv_mass: Mat7,
    gravity: Vec7,
    damping: Mat7,
}

/// What a posture gives for a physics step: its control step's [`Mass`], the posture it
/// was taken at, the weld's J̇q̇ and the fingertips' place and Jacobian.
struct Dynamics {
    mass: Mass,
    posture: Vec7,
    weld_jdot_v: SVector<f64, 6>,
    /// Where the fingertips are and how they move with the joints.
    tip: Vector3<f64>,
    tip_jac: Jac,
}

/// The weld's six constraint rows in a substep's posture: their Jacobian, residuals and
/// rate J̇q̇, and the one impedance all six share.
struct Weld {
    jac: SMatrix<f64, 6, DOF>,
    residual: SVector<f64, 6>,
    jdot_v: SVector<f64, 6>,
    imp: f64,
}

impl Weld {
    /// Row `row`'s (solref, solimp's dmax, impedance, inverse weight) for [`solve`]: the
    /// translation's inverse weight for rows 0–2, the rotation's for 3–5.
    #[inline(always)]
    fn row(&self, row: usize) -> ([f64; 2], f64, f64, f64) {
        (
            WELD_SOLREF,
            WELD_SOLIMP[1],
            self.imp,
            WELD_INVWEIGHT[row / 3],
        )
    }
}

/// MuJoCo's soft-constraint forces for `R` rows `jac` with residuals `r` and Jacobian rate
/// `jdot_v`, the joints moving at `v` and accelerating by `free` without them: each row's
/// (solref, solimp's dmax, impedance, inverse weight) come from `row`; a row of zeros is
/// left out.
fn solve<const R: usize>(
    jac: &SMatrix<f64, R, DOF>,
    inv_mass: &Mat7,
    free: &Vec7,
    v: &Vec7,
    r: &SVector<f64, R>,
    jdot_v: &SVector<f64, R>,
    row: impl Fn(usize) -> ([f64; 2], f64, f64, f64),
) -> Option<SVector<f64, R>> {
    let mut a = jac * inv_mass * jac.transpose();
    let vel = jac * v;
    let mut aref = SVector::<f64, R>::zeros();
    for i in 0..R {
        if jac.row(i).iter().all(|&x| x == 0.0) {
            a[(i, i)] = 1.0;
            continue;
        }
        let (solref, dmax, imp, diag) = row(i);
        let (k, b) = spring_of(solref, dmax);
        a[(i, i)] += (1.0 - imp) / imp * diag;
        aref[i] = -b * vel[i] - k * imp * r[i];
    }
    let rhs = aref - jac * free - jdot_v;
    Some(a.cholesky()?.solve(&rhs))
}

impl FetchArm {
    /// The arm of a task in the posture its episodes start from, at rest, its mocap on the
    /// gripper.
    pub fn new(start: &'static ArmStart) -> Self {
        let mut arm = Self {
            start,
            q: Vec7::from(start.joints),
            v: Vec7::zeros(),
            mass: None,
            mocap_pos: Vector3::zeros(),
            mocap_quat: UnitQuaternion::identity(),
        };
        arm.command([0.0; 3]);
        arm
    }

    fn kinematics(&self) -> Kinematics {
        let mut quat = [UnitQuaternion::identity(); BODIES.len()];
        let mut rot = [Matrix3::identity(); BODIES.len()];
        let mut pos = [Vector3::zeros(); BODIES.len()];
        let mut axis = [(Vector3::zeros(), Vector3::zeros()); DOF];
        let (root_quat, root_pos) = (quat_of(self.start.root_quat), v3(self.start.root_pos));
        for (i, b) in BODIES.iter().enumerate() {
            let (pq, pp) = match b.parent {
                Some(p) => (quat[p], pos[p]),
                None => (root_quat, root_pos),
            };
            let mut q = pq * quat_of(b.quat);
            let p = pp + pq * v3(b.pos);
            if let Some(k) = b.hinge {
                let a = Unit::new_normalize(v3(JOINTS[k].axis));
                axis[k] = (q * a.into_inner(), p);
                q *= UnitQuaternion::from_axis_angle(&a, self.q[k]);
            }
            quat[i] = q;
            rot[i] = q.to_rotation_matrix().into_inner();
            pos[i] = p;
        }
        Kinematics {
            quat,
            rot,
            pos,
            axis,
        }
    }

    /// The translational and rotational Jacobians of a point `x` fixed to body `i`.
    fn jacobian(kin: &Kinematics, i: usize, x: &Vector3<f64>) -> (Jac, Jac) {
        let (mut jv, mut jw) = (Jac::zeros(), Jac::zeros());
        for (k, (a, o)) in kin.axis.iter().enumerate() {
            if moves(k, i) {
                jv.set_column(k, &a.cross(&(x - o)));
                jw.set_column(k, a);
            }
        }
        (jv, jw)
    }

    fn grip_of(kin: &Kinematics) -> Vector3<f64> {
        kin.pos[WELDED] + kin.rot[WELDED] * v3(GRIP_SITE)
    }

    /// The grip site's position.
    pub fn grip(&self) -> [f64; 3] {
        Self::grip_of(&self.kinematics()).into()
    }

    /// The grip site's velocity (m/s).
    pub fn grip_velocity(&self) -> [f64; 3] {
        let kin = self.kinematics();
        let (jv, _) = Self::jacobian(&kin, WELDED, &Self::grip_of(&kin));
        (jv * self.v).into()
    }

    /// `reset_mocap2body_xpos` and the action: the mocap on the gripper link, moved by
    /// `displacement`, its orientation the link's plus Gymnasium's (1, 0, 1, 0), normalised.
    pub fn command(&mut self, displacement: [f64; 3]) {
        self.mass = None;
        let kin = self.kinematics();
        self.mocap_pos = kin.pos[WELDED] + v3(displacement);
        let q = kin.quat[WELDED].into_inner();
        let q = q.coords + nalgebra::Vector4::new(0.0, 1.0, 0.0, 1.0);
        // nalgebra's coords are (i, j, k, w): the +1s land on w and y as MuJoCo's do.
        self.mocap_quat = UnitQuaternion::from_quaternion(Quaternion::from(q));
    }

    /// Integrates the arm over `dt` seconds in steps of [`STEP`]. The mass matrix and gravity
    /// are taken once per control step and the weld's J̇q̇ and the fingertips' Jacobian once
    /// per `dt` (the posture changes by a few degrees and a fraction of one over them).
    pub fn advance(&mut self, dt: f64) {
        let n = (dt / STEP).round().max(1.0) as usize;
        let h = dt / n as f64;
        let Some(dynamics) = self.dynamics(h) else {
            return;
        };
        self.mass = Some(dynamics.mass);
        for _ in 0..n {
            if self.substep(h, &dynamics).is_none() {
                return;
            }
        }
    }

    /// What a physics step of substeps of `h` seconds needs: this control step's mass
    /// distribution (taken now if not yet), the weld's J̇q̇ and the fingertips' place and
    /// Jacobian; `None` if the mass matrix is not positive definite (never, with armature on
    /// every hinge).
    fn dynamics(&self, h: f64) -> Option<Dynamics> {
        let mass = match self.mass {
            Some(m) => m,
            None => self.mass_of(h)?,
        };
        let kin = self.kinematics();
        // The weld, and its Jacobian's rate along the motion (J̇q̇, which MuJoCo takes out of
        // the reference acceleration) by a finite difference over a microsecond of motion.
        let (weld_jac, _) = self.weld_rows(&kin);
        const EPS: f64 = 1e-6;
        let ahead = Self {
            q: self.q + self.v * EPS,
            ..self.clone()
        };
        let (jac_ahead, _) = ahead.weld_rows(&ahead.kinematics());
        let weld_jdot_v = (jac_ahead - weld_jac) * self.v / EPS;
        let tip = kin.pos[WELDED] + kin.rot[WELDED] * v3(FINGER_TIP);
        let (tip_jac, _) = Self::jacobian(&kin, WELDED, &tip);
        Some(Dynamics {
            mass,
            posture: self.q,
            weld_jdot_v,
            tip,
            tip_jac,
        })
    }

    /// The mass matrix's inverse, gravity's joint forces and Euler's implicit damping for
    /// substeps of `h` seconds, in the current posture.
    fn mass_of(&self, h: f64) -> Option<Mass> {
        let kin = self.kinematics();
        let g = v3(GRAVITY);
        let mut mass = Mat7::from_diagonal(&Vec7::from_fn(|k, _| JOINTS[k].armature));
        let mut gravity = Vec7::zeros();
        for (i, b) in BODIES.iter().enumerate() {
            let com = kin.pos[i] + kin.rot[i] * v3(b.com);
            let (jv, jw) = Self::jacobian(&kin, i, &com);
            let inertia = kin.rot[i] * Matrix3::from_row_slice(&b.inertia) * kin.rot[i].transpose();
            mass += jv.transpose() * jv * b.mass + jw.transpose() * inertia * jw;
            gravity += jv.transpose() * (g * b.mass);
        }
        let inv_mass = mass.cholesky()?.inverse();
        let damped = mass + Mat7::from_diagonal(&Vec7::from_fn(|k, _| h * JOINTS[k].damping));
        // Euler with implicit damping: (M + hD) a' = M a, so a' = (M + hD)⁻¹ M a.
        let damping = damped.cholesky()?.solve(&mass);
        Some(Mass {
            inv_mass,
            gravity,
            damping,
        })
    }

    /// The weld's six rows in MuJoCo's form: the residual mocap − body, the rotation
    /// imag(q̄_body q_mocap), and its Jacobian ½ imag(q̄_body (0, −ω) q_mocap) column by column.
    fn weld_rows(&self, kin: &Kinematics) -> (SMatrix<f64, 6, DOF>, SVector<f64, 6>) {
        let p = kin.pos[WELDED];
        let (jv, jw) = Self::jacobian(kin, WELDED, &p);
        let body_inv = kin.quat[WELDED].inverse().into_inner();
        let mocap = self.mocap_quat.into_inner();
        let e = (body_inv * mocap).imag();
        let d = self.mocap_pos - p;
        let residual = SVector::<f64, 6>::new(d.x, d.y, d.z, e.x, e.y, e.z);
        let mut jac = SMatrix::<f64, 6, DOF>::zeros();
        jac.fixed_rows_mut::<3>(0).copy_from(&(-jv));
        for k in 0..DOF {
            let w = -jw.column(k).into_owned();
            let col = (body_inv * Quaternion::from_imag(w) * mocap).imag() * 0.5;
            jac.fixed_view_mut::<3, 1>(3, k).copy_from(&col);
        }
        (jac, residual)
    }

    /// One Euler step of `h` seconds: the weld's force from MuJoCo's soft-constraint
    /// solution, gravity, passive forces, implicit damping, the hinges' ranges.
    ///
    /// The hot path of every rapier Fetch step: its parts ([`FetchArm::passive_force`],
    /// [`FetchArm::constrained_qacc`], [`FetchArm::integrate`]) are split out to be read one
    /// at a time, and inlined back (`#[inline(always)]`), on the stack, with no allocation.
    fn substep(&mut self, h: f64, dynamics: &Dynamics) -> Option<()> {
        let inv_mass = &dynamics.mass.inv_mass;
        let free = inv_mass * self.passive_force(&dynamics.mass);
        // The weld's rows in this very posture (followed to first order instead, the arm
        // shakes when stretched to its reach), their rate J̇q̇ from the physics step's start.
        let (jac, residual) = self.weld_rows(&self.kinematics());
        let weld = Weld {
            jac,
            residual,
            jdot_v: dynamics.weld_jdot_v,
            // One impedance for the weld's six rows, from the size of its whole residual.
            imp: impedance(residual.norm(), WELD_SOLIMP),
        };
        let beyond = JOINTS
            .iter()
            .enumerate()
            .any(|(k, j)| self.q[k] < j.range[0] || self.q[k] > j.range[1]);
        let tip = dynamics.tip + dynamics.tip_jac * (self.q - dynamics.posture);
        let gap = tip.z - self.start.surface_under(tip.x, tip.y, tip.z);
        let touching = gap < CONTACT_MARGIN;
        let qacc = if !beyond && !touching {
            let f = solve(
                &weld.jac,
                inv_mass,
                &free,
                &self.v,
                &weld.residual,
                &weld.jdot_v,
                |row| weld.row(row),
            )?;
            free + inv_mass * weld.jac.transpose() * f
        } else {
            self.constrained_qacc(&weld, inv_mass, &free, &dynamics.tip_jac, gap, touching)?
        };
        self.integrate(h, dynamics.mass.damping * qacc)
    }

    /// The joint forces without the constraints: gravity's, each hinge's damping and its
    /// spring to its rest angle.
    #[inline(always)]
    fn passive_force(&self, mass: &Mass) -> Vec7 {
        let mut force = mass.gravity;
        for (k, j) in JOINTS.iter().enumerate() {
            force[k] -= j.damping * self.v[k] + j.stiffness * (self.q[k] - j.springref);
        }
        force
    }

    /// The joint accelerations when a hinge is beyond its range or the fingers touch the
    /// surface under them (`gap` above it, within [`CONTACT_MARGIN`] when `touching`): the
    /// weld's rows, the hinges' range rows and the contact's pyramid (its fingertips'
    /// Jacobian `tip_jac`), solved together. A range is a one-sided constraint: active while
    /// the hinge is beyond it, pushing only back (an active set, dropped where its force
    /// would pull); so are the contact's rows.
    #[inline(always)]
    fn constrained_qacc(
        &self,
        weld: &Weld,
        inv_mass: &Mat7,
        free: &Vec7,
        tip_jac: &Jac,
        gap: f64,
        touching: bool,
    ) -> Option<Vec7> {
        let (mut jac, mut r, bias) = self.constraint_rows(weld, tip_jac, gap, touching);
        let contact_imp = impedance(gap - CONTACT_MARGIN, CONTACT_SOLIMP);
        // MuJoCo's pyramid rows weigh the normal and the friction alike: 2(1 + μ²)
        // times the body's inverse weight.
        let contact_diag = 2.0 * (1.0 + CONTACT_FRICTION * CONTACT_FRICTION) * FINGER_INVWEIGHT
            / CONTACT_STIFFENING;
        let mut f = SVector::<f64, ROWS>::zeros();
        for _ in 0..ROWS {
            let row_of = |row: usize| match row {
                0..6 => weld.row(row),
                CONTACT.. => (CONTACT_SOLREF, CONTACT_SOLIMP[1], contact_imp, contact_diag),
                _ => {
                    let j = &JOINTS[row - 6];
                    let imp = impedance(r[row], j.limit_solimp);
                    (j.limit_solref, j.limit_solimp[1], imp, j.invweight)
                }
            };
            f = solve(&jac, inv_mass, free, &self.v, &r, &bias, row_of)?;
            // One-sided rows push only: the first that pulls leaves the active set.
            let pulling =
                (6..ROWS).find(|&row| f[row] < 0.0 && jac.row(row).iter().any(|&x| x != 0.0));
            match pulling {
                Some(row) => {
                    jac.row_mut(row).fill(0.0);
                    r[row] = 0.0;
                }
                None => break,
            }
        }
        Some(free + inv_mass * jac.transpose() * f)
    }

    /// [`FetchArm::constrained_qacc`]'s rows before the active set drops any: the Jacobian,
    /// the residuals and the rates J̇q̇ of the weld's six, of each hinge beyond its range
    /// (zero rows for the others) and, when `touching`, of the contact's four pyramid rows
    /// (normal ± friction along x and y, the slide axis's friction [`SLIDE_FRICTION_Y`] of
    /// the other's).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn constraint_rows(
        &self,
        weld: &Weld,
        tip_jac: &Jac,
        gap: f64,
        touching: bool,
    ) -> (
        SMatrix<f64, ROWS, DOF>,
        SVector<f64, ROWS>,
        SVector<f64, ROWS>,
    ) {
        let mut jac = SMatrix::<f64, ROWS, DOF>::zeros();
        jac.fixed_rows_mut::<6>(0).copy_from(&weld.jac);
        let mut r = SVector::<f64, ROWS>::zeros();
        r.fixed_rows_mut::<6>(0).copy_from(&weld.residual);
        let mut bias = SVector::<f64, ROWS>::zeros();
        bias.fixed_rows_mut::<6>(0).copy_from(&weld.jdot_v);
        for (k, j) in JOINTS.iter().enumerate() {
            let (below, above) = (self.q[k] - j.range[0], j.range[1] - self.q[k]);
            if below < 0.0 || above < 0.0 {
                jac[(6 + k, k)] = if below < 0.0 { 1.0 } else { -1.0 };
                r[6 + k] = below.min(above);
            }
        }
        if touching {
            let jt = tip_jac;
            let mu = CONTACT_FRICTION;
            for (c, (axis, sign)) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]
                .into_iter()
                .enumerate()
            {
                let mu = if axis == 1 { mu * SLIDE_FRICTION_Y } else { mu };
                let row = jt.row(2) + jt.row(axis) * (sign * mu);
                jac.row_mut(CONTACT + c).copy_from(&row);
                r[CONTACT + c] = gap - CONTACT_MARGIN;
            }
        }
        (jac, r, bias)
    }

    /// The Euler step of `h` seconds with the (damped) accelerations `qacc`. Never a
    /// non-finite posture: a step that would make one is not taken, and the arm stops where
    /// it is (the palm's contact then puts it right); `None` then.
    #[inline(always)]
    fn integrate(&mut self, h: f64, qacc: Vec7) -> Option<()> {
        let v = self.v + qacc * h;
        let q = self.q + v * h;
        if !(q.iter().chain(v.iter()).all(|x| x.is_finite())) {
            self.v = Vec7::zeros();
            return None;
        }
        self.v = v;
        self.q = q;
        Some(())
    }

    /// Puts the arm where the palm is: the grip site moved onto `at` with velocity `vel`
    /// by the least joint motion (damped least squares), when contact stopped the palm
    /// short of the arm's path or a start put it elsewhere.
    pub fn follow(&mut self, at: [f64; 3], vel: [f64; 3]) {
        let target = v3(at);
        for _ in 0..4 {
            let kin = self.kinematics();
            let grip = Self::grip_of(&kin);
            let off = target - grip;
            let (jv, _) = Self::jacobian(&kin, WELDED, &grip);
            let jjt = jv * jv.transpose() + Matrix3::identity() * 1e-6;
            let Some(inv) = jjt.try_inverse() else { return };
            let pinv = jv.transpose() * inv;
            if off.norm() > 1e-7 {
                self.q += pinv * off;
            }
            let dv = v3(vel) - jv * self.v;
            self.v += pinv * dv;
            if off.norm() <= 1e-7 {
                return;
            }
        }
    }

    /// The start posture moved (if need be) so the grip site is at `at`, with velocity
    /// `vel`, the mocap on the gripper.
    pub fn place(&mut self, at: [f64; 3], vel: [f64; 3]) {
        *self = Self::new(self.start);
        let off = (0..3)
            .map(|k| (at[k] - self.start.grip[k]).abs())
            .fold(0.0, f64::max);
        if off > 1e-9 || vel.iter().any(|&x| x != 0.0) {
            self.follow(at, vel);
        }
        self.command([0.0; 3]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_posture_puts_the_grip_where_mujoco_does() {
        for kind in FetchKind::ALL {
            let start = ArmStart::of(kind);
            let g = FetchArm::new(start).grip();
            for k in 0..3 {
                assert!(
                    (g[k] - start.grip[k]).abs() < 1e-9,
                    "{kind:?}: {g:?} vs {:?}",
                    start.grip
                );
            }
        }
    }

    #[test]
    fn a_held_command_moves_two_thirds_of_each_step_and_stops_at_the_reach() {
        let mut arm = FetchArm::new(&REACH);
        let mut last = arm.grip();
        let mut steps = Vec::new();
        for _ in 0..60 {
            arm.command([0.05, 0.0, 0.0]);
            arm.advance(0.04);
            let g = arm.grip();
            steps.push(g[0] - last[0]);
            last = g;
        }
        // About 0.6 of the first displacement, 0.65 once moving (MuJoCo: 0.60, 0.66).
        assert!((0.025..0.035).contains(&steps[0]), "{steps:?}");
        assert!((0.029..0.036).contains(&steps[3]), "{steps:?}");
        // Stretched out, it no longer moves outwards.
        assert!(steps[59].abs() < 2e-3, "{:?} at {last:?}", &steps[50..]);
        assert!(last[0] < 1.9, "{last:?}");
    }

    #[test]
    fn following_puts_the_grip_on_the_palm() {
        let mut arm = FetchArm::new(&REACH);
        let at = [
            REACH.grip[0] + 0.03,
            REACH.grip[1] - 0.02,
            REACH.grip[2] - 0.05,
        ];
        arm.place(at, [0.1, 0.0, 0.0]);
        let (g, v) = (arm.grip(), arm.grip_velocity());
        for k in 0..3 {
            assert!((g[k] - at[k]).abs() < 1e-6, "{g:?} {at:?}");
        }
        assert!((v[0] - 0.1).abs() < 1e-6 && v[1].abs() < 1e-6, "{v:?}");
    }

    #[test]
    fn coming_under_the_table_edge_from_the_side_is_no_deep_contact() {
        // Beside the table (x past its edge), well below its top, moving in and up: the
        // fingertips pass under the top's footprint, which must not count as resting on it.
        let mut arm = FetchArm::new(&REACH);
        arm.place([1.60, 0.75, 0.22], [0.0; 3]);
        let mut last = arm.grip();
        for t in 0..30 {
            arm.command([-0.05, 0.0, 0.02]);
            arm.advance(0.04);
            let g = arm.grip();
            let step = (0..3).map(|k| (g[k] - last[k]).abs()).fold(0.0, f64::max);
            assert!(
                g.iter().all(|x| x.is_finite()) && step < 0.06,
                "step {t}: {g:?} after {last:?}"
            );
            last = g;
        }
    }
}
