//! The Fetch gripper as its observation sees it (the arm is invisible to the agent): a palm
//! that follows the grip site of the arm behind it ([`FetchArm`], pulled by its mocap weld
//! towards a displacement target re-based on the gripper every control step), and two
//! fingers — fixed closed, or on prismatic joints with position servos (PickAndPlace). The
//! palm is a dynamic body whose velocity the drive sets before each physics step, so the
//! solver still stops it at the table and at objects instead of letting it pass through
//! them; the arm is then put back where the palm is.

use rapier3d::prelude::*;

use crate::fetch_arm::{ArmStart, FetchArm};
use crate::physics::{arr3, tag, vec3, Physics};

/// A finger box's half extents (m): 2.7 cm deep (x), 1.4 cm thick (y), 7.45 cm tall (z).
pub const FINGER_HALF: [f32; 3] = [0.0135, 0.007, 0.037_25];
/// A finger box's centre above the grip site (m); its bottom is 1.6 cm below the site, the
/// height at which MuJoCo's gripper rests on the table (grip z 0.416 over a 0.40 top).
pub const FINGER_RAISE: f32 = 0.021_25;
/// A closed finger's centre beside the grip site (m); a finger's joint moves it outwards.
pub const FINGER_INSET: f32 = 0.0079;
/// The fingers' travel (m).
pub const FINGER_RANGE: [f32; 2] = [0.0, 0.05];
/// The palm box above the fingers: half extents and centre above the grip site (m).
pub const PALM_HALF: [f32; 3] = [0.03, 0.06, 0.02];
/// See [`PALM_HALF`].
pub const PALM_RAISE: f32 = 0.08;
/// The palm's mass (kg): heavy beside a 2 kg block, as the arm behind MuJoCo's weld is.
pub const PALM_MASS: f32 = 100.0;
/// A finger's mass (kg).
pub const FINGER_MASS: f32 = 100.0;
/// The finger servo per kg of finger: MuJoCo's kp 30000 N/m and damping 1000 N·s/m over its
/// armature of 100 kg.
pub const FINGER_STIFFNESS: f32 = 300.0;
/// See [`FINGER_STIFFNESS`].
pub const FINGER_DAMPING: f32 = 10.0;
/// The servo target's range: MuJoCo's `ctrlrange` (targets are the opening + the command).
pub const FINGER_TARGET_RANGE: [f32; 2] = [0.0, 0.2];
/// The palm's top speed (m/s): above MuJoCo's gripper's (about 1.3 m/s).
pub const MAX_PALM_SPEED: f32 = 2.0;
/// Finger friction (MuJoCo's finger geoms).
pub const FINGER_FRICTION: f32 = 1.0;

/// The fingers' collision group: they touch everything but each other (MuJoCo excludes that
/// pair too).
const FINGERS: Group = Group::GROUP_2;

/// One actuated finger: its body, its joint to the palm, and which way it opens (+1 = +y).
#[derive(Debug, Clone, Copy)]
struct Finger {
    body: RigidBodyHandle,
    joint: ImpulseJointHandle,
    side: f32,
}

/// The driven gripper.
#[derive(Debug, Clone)]
pub struct Gripper {
    palm: RigidBodyHandle,
    fingers: Option<[Finger; 2]>,
    arm: FetchArm,
}

/// A finger box centred at `centre` in its body's frame.
fn finger_collider(centre: Vector) -> Collider {
    ColliderBuilder::cuboid(FINGER_HALF[0], FINGER_HALF[1], FINGER_HALF[2])
        .translation(centre)
        .friction(FINGER_FRICTION)
        .friction_combine_rule(CoefficientCombineRule::Max)
        .collision_groups(InteractionGroups::new(
            FINGERS,
            Group::ALL ^ FINGERS,
            InteractionTestMode::And,
        ))
        .mass(FINGER_MASS)
        .user_data(tag::GRIPPER)
        .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
        .build()
}

impl Gripper {
    /// A gripper with its grip site at `at` on the arm of `start`; `actuated` fingers get
    /// joints and servos, otherwise they are held closed.
    pub fn build(
        physics: &mut Physics,
        at: [f32; 3],
        actuated: bool,
        start: &'static ArmStart,
    ) -> Self {
        let w = &mut physics.world;
        let palm = w.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(vec3(at))
                .gravity_scale(0.0)
                .lock_rotations()
                .can_sleep(false),
        );
        let box_ = ColliderBuilder::cuboid(PALM_HALF[0], PALM_HALF[1], PALM_HALF[2])
            .translation(Vector::new(0.0, 0.0, PALM_RAISE))
            .mass(PALM_MASS)
            .user_data(tag::GRIPPER)
            .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
            .build();
        w.insert_collider(box_, Some(palm));
        let fingers = if actuated {
            Some([1.0, -1.0].map(|side| {
                let anchor = Vector::new(0.0, side * FINGER_INSET, FINGER_RAISE);
                let body = w.insert_body(
                    RigidBodyBuilder::dynamic()
                        .translation(vec3(at) + anchor)
                        .gravity_scale(0.0)
                        .lock_rotations()
                        .can_sleep(false),
                );
                w.insert_collider(finger_collider(Vector::ZERO), Some(body));
                let joint = PrismaticJointBuilder::new(Vector::new(0.0, side, 0.0))
                    .local_anchor1(anchor)
                    .local_anchor2(Vector::ZERO)
                    .limits(FINGER_RANGE)
                    .motor_model(MotorModel::ForceBased)
                    .motor_position(
                        0.0,
                        FINGER_STIFFNESS * FINGER_MASS,
                        FINGER_DAMPING * FINGER_MASS,
                    )
                    .contacts_enabled(false);
                let joint = w.impulse_joints.insert(palm, body, joint, true);
                Finger { body, joint, side }
            }))
        } else {
            for side in [1.0, -1.0] {
                let centre = Vector::new(0.0, side * FINGER_INSET, FINGER_RAISE);
                w.insert_collider(finger_collider(centre), Some(palm));
            }
            None
        };
        let mut arm = FetchArm::new(start);
        arm.place(at.map(f64::from), [0.0; 3]);
        Self { palm, fingers, arm }
    }

    /// Puts the grip site at `at` with velocity `vel` and the fingers open by `fingers`
    /// (ignored when they are held closed).
    pub fn place(&mut self, physics: &mut Physics, at: [f32; 3], vel: [f32; 3], fingers: [f32; 2]) {
        let bodies = &mut physics.world.bodies;
        let palm = &mut bodies[self.palm];
        palm.set_translation(vec3(at), true);
        palm.set_linvel(vec3(vel), true);
        if let Some(fs) = &self.fingers {
            for (f, q) in fs.iter().zip(fingers) {
                let q = q.clamp(FINGER_RANGE[0], FINGER_RANGE[1]);
                let body = &mut bodies[f.body];
                body.set_translation(
                    vec3(at) + Vector::new(0.0, f.side * (FINGER_INSET + q), FINGER_RAISE),
                    true,
                );
                body.set_linvel(vec3(vel), true);
            }
        }
        self.arm.place(at.map(f64::from), vel.map(f64::from));
    }

    /// Starts a control step: the arm's mocap goes to the gripper displaced by
    /// `displacement`, and (actuated fingers) each finger's servo aims at its opening +
    /// `finger` (clipped to the servo's range), as MuJoCo's position actuators with relative
    /// control.
    pub fn command(&mut self, physics: &mut Physics, displacement: [f32; 3], finger: f32) {
        self.arm.command(displacement.map(f64::from));
        let Some(fs) = self.fingers else { return };
        let q = self.fingers(physics);
        for (f, q) in fs.iter().zip(q) {
            let target = (q + finger).clamp(FINGER_TARGET_RANGE[0], FINGER_TARGET_RANGE[1]);
            if let Some(j) = physics.world.impulse_joints.get_mut(f.joint, true) {
                j.data.set_motor_position(
                    JointAxis::LinX,
                    target,
                    FINGER_STIFFNESS * FINGER_MASS,
                    FINGER_DAMPING * FINGER_MASS,
                );
            }
        }
    }

    /// Before each physics step: the arm moves on, and the palm's velocity is set to reach
    /// the arm's grip site by the end of the step, the fingers carried with it (their own
    /// sliding kept).
    pub fn drive(&mut self, physics: &mut Physics) {
        let h = physics.h();
        self.arm.advance(f64::from(h));
        let goal = self.arm.grip();
        let bodies = &mut physics.world.bodies;
        let palm = &bodies[self.palm];
        let (x, v) = (arr3(palm.translation()), palm.linvel());
        let new = vec3(std::array::from_fn(|k| {
            ((goal[k] - f64::from(x[k])) / f64::from(h)) as f32
        }));
        // No faster than the arm ever moves it (MuJoCo's gripper: about 1.3 m/s): a palm the
        // solver pushed out of the table's side is brought back, not flung.
        let new = if new.length() > MAX_PALM_SPEED {
            new * (MAX_PALM_SPEED / new.length())
        } else {
            new
        };
        bodies[self.palm].set_linvel(new, true);
        if let Some(fs) = &self.fingers {
            for f in fs {
                let body = &mut bodies[f.body];
                let vf = body.linvel();
                body.set_linvel(vf + (new - v), true);
            }
        }
    }

    /// After each physics step: where contact stopped the palm short of the arm's grip
    /// site, the arm is put back on the palm, moving as the palm moves. `pressed`: the palm
    /// touches an object, whose push back the arm must feel at once; otherwise a nudge of
    /// under 2 mm (PickAndPlace's finger joints pull on the palm) is left for the next drive
    /// to take back, so the arm's path stays the arm's.
    pub fn follow(&mut self, physics: &Physics, pressed: bool) {
        let palm = &physics.world.bodies[self.palm];
        let at = arr3(palm.translation()).map(f64::from);
        let grip = self.arm.grip();
        let off = (0..3).map(|k| (at[k] - grip[k]).abs()).fold(0.0, f64::max);
        // A tenth of a millimetre is single precision's noise at these distances; beyond
        // 3 cm the solver threw the palm out of a penetration (under the table's edge),
        // which the arm does not follow.
        let tolerance = if pressed { 1e-4 } else { 2e-3 };
        if off > tolerance && off < 0.03 {
            self.arm.follow(at, arr3(palm.linvel()).map(f64::from));
        }
    }

    /// The grip site's position.
    pub fn position(&self, physics: &Physics) -> [f32; 3] {
        arr3(physics.world.bodies[self.palm].translation())
    }

    /// The grip site's velocity.
    pub fn velocity(&self, physics: &Physics) -> [f32; 3] {
        arr3(physics.world.bodies[self.palm].linvel())
    }

    /// The finger joints' openings (m): 0 when held closed.
    pub fn fingers(&self, physics: &Physics) -> [f32; 2] {
        let Some(fs) = &self.fingers else {
            return [0.0; 2];
        };
        let palm = physics.world.bodies[self.palm].translation();
        fs.map(|f| {
            let y = physics.world.bodies[f.body].translation().y - palm.y;
            f.side * y - FINGER_INSET
        })
    }

    /// The finger joints' velocities (m/s): 0 when held closed.
    pub fn finger_velocities(&self, physics: &Physics) -> [f32; 2] {
        let Some(fs) = &self.fingers else {
            return [0.0; 2];
        };
        let palm = physics.world.bodies[self.palm].linvel();
        fs.map(|f| f.side * (physics.world.bodies[f.body].linvel().y - palm.y))
    }

    /// The palm's body (for contact queries and drawing).
    pub fn palm(&self) -> RigidBodyHandle {
        self.palm
    }

    /// The finger bodies, when actuated.
    pub fn finger_bodies(&self) -> Option<[RigidBodyHandle; 2]> {
        self.fingers.map(|fs| fs.map(|f| f.body))
    }
}
