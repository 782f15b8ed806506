//! The Fetch tasks' world: the table, the driven gripper and (object tasks) the block or the
//! puck, with Gymnasium-Robotics v4's geometry, masses and friction.

use gadrl_tasks::fetch::DT;
use gadrl_tasks::{FetchKind, FetchState, ObjectState};
use rapier3d::glamx::Quat;
use rapier3d::prelude::*;

use crate::euler::{from_euler, to_euler};
use crate::fetch_arm::ArmStart;
use crate::gripper::Gripper;
use crate::physics::{arr3, tag, vec3, PairRule, Physics};

/// Physics steps per 0.04 s control step (MuJoCo takes 20).
pub const SUBSTEPS: usize = 4;
/// Metres of gripper displacement per unit of action.
pub const ACTION_SCALE: f32 = 0.05;
/// The table's top (m).
pub const TABLE_TOP: f32 = 0.4;
/// The block's half side (m) and mass (kg).
pub const BLOCK_HALF: f32 = 0.025;
/// See [`BLOCK_HALF`].
pub const OBJECT_MASS: f32 = 2.0;
/// The puck's radius and half height (m).
pub const PUCK: [f32; 2] = [0.025, 0.02];

/// Friction between the gripper and the table or the floor in rapier's own contact: none, as
/// the arm's contact with them ([`crate::fetch_arm`]) already holds the fingers with MuJoCo's
/// friction; rapier's only keeps the boxes out of each other.
pub const GRIPPER_SURFACE_FRICTION: f32 = 0.0;

/// Restitution of the gripper striking the puck: MuJoCo's soft contact sends the puck off at
/// about 1.4 times the gripper's speed, a rigid inelastic hit at 1.0. Fitted so the Slide
/// expert succeeds as often as on MuJoCo over 150 paired episodes (seeds 1000–1049,
/// 5000–5049, 7000–7049: 0.27 vs 0.28).
pub const PUCK_RESTITUTION: f32 = 0.18;

/// Where a Fetch episode starts: what a reset observation shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FetchStart {
    /// The grip site's position.
    pub grip: [f32; 3],
    /// Its velocity (m/s).
    pub grip_vel: [f32; 3],
    /// The finger openings (m).
    pub fingers: [f32; 2],
    /// The object's position and gymnasium Euler angles, for the object tasks.
    pub object: Option<([f32; 3], [f32; 3])>,
    /// The goal.
    pub goal: [f32; 3],
}

/// The table of a task: centre, half extents, friction.
fn table(kind: FetchKind) -> ([f32; 3], [f32; 3], f32) {
    match kind {
        FetchKind::Slide => ([1.324_419, 0.750_184, 0.2], [0.625, 0.45, 0.2], 0.1),
        _ => ([1.3, 0.75, 0.2], [0.25, 0.35, 0.2], 1.0),
    }
}

/// A Fetch task's world.
pub struct FetchScene {
    kind: FetchKind,
    physics: Physics,
    gripper: Gripper,
    object: Option<RigidBodyHandle>,
    /// Whether the gripper touched the object during the last step.
    touched: bool,
    /// Whether the object was moving when the last step began.
    was_moving: bool,
}

impl FetchScene {
    /// The world of `kind` with the gripper at its initial position and the object (if any)
    /// beside it on the table.
    pub fn new(kind: FetchKind) -> Self {
        let layout = kind.layout();
        let mut physics = Physics::new(DT, SUBSTEPS);
        let (centre, half, friction) = table(kind);
        physics.fixed_box(centre, half, friction, tag::TABLE);
        // MuJoCo's floor plane, so a block pushed off the table lands.
        physics.fixed_box([1.0, 0.75, -0.5], [3.0, 3.0, 0.5], 1.0, tag::FLOOR);
        physics.pairs.rules.push(PairRule {
            a: tag::TABLE,
            b: tag::GRIPPER,
            friction: Some(GRIPPER_SURFACE_FRICTION),
            restitution: None,
        });
        physics.pairs.rules.push(PairRule {
            a: tag::FLOOR,
            b: tag::GRIPPER,
            friction: Some(GRIPPER_SURFACE_FRICTION),
            restitution: None,
        });
        if kind == FetchKind::Slide {
            physics.pairs.rules.push(PairRule {
                a: tag::GRIPPER,
                b: tag::OBJECT,
                friction: None,
                restitution: Some(PUCK_RESTITUTION),
            });
        }
        let gripper = Gripper::build(
            &mut physics,
            layout.initial_grip,
            layout.fingers_actuated,
            ArmStart::of(kind),
        );
        let object = layout.object_height.map(|h| {
            let shape = match kind {
                FetchKind::Slide => ColliderBuilder::cylinder(PUCK[1], PUCK[0])
                    .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0))
                    .friction(0.1),
                _ => ColliderBuilder::cuboid(BLOCK_HALF, BLOCK_HALF, BLOCK_HALF).friction(1.0),
            };
            let [x, y, _] = layout.initial_grip;
            let body = physics.world.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(Vector::new(x + 0.1, y, h))
                    .linear_damping(0.005)
                    .angular_damping(0.005),
            );
            let collider = shape
                .friction_combine_rule(CoefficientCombineRule::Max)
                .user_data(tag::OBJECT)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                .mass(OBJECT_MASS)
                .build();
            physics.world.insert_collider(collider, Some(body));
            body
        });
        Self {
            kind,
            physics,
            gripper,
            object,
            touched: false,
            was_moving: false,
        }
    }

    /// Whether the object moves faster than 1 mm/s or turns faster than 0.01 rad/s.
    fn object_speeding(&self) -> bool {
        self.object.is_some_and(|h| {
            let b = &self.physics.world.bodies[h];
            b.linvel().length() > 1e-3 || b.angvel().length() > 1e-2
        })
    }

    /// Whether any gripper collider is in contact with the object now.
    fn gripper_on_object(&self) -> bool {
        let Some(h) = self.object else { return false };
        let w = &self.physics.world;
        w.bodies[h].colliders().iter().any(|&c| {
            w.narrow_phase.contact_pairs_with(c).any(|pair| {
                let other = if pair.collider1 == c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                w.colliders[other].user_data == tag::GRIPPER && pair.has_any_active_contact()
            })
        })
    }

    /// Whether the gripper touched the object during the last step.
    pub fn touched(&self) -> bool {
        self.touched
    }

    /// Whether the object was still moving (sliding, settling) when the last step began.
    pub fn object_moving(&self) -> bool {
        self.was_moving
    }

    /// Puts every body where `start` says, at rest (the gripper at its recorded velocity), in
    /// a world built afresh: rapier's contact caches, warm starts and the arm's state carry
    /// nothing from the previous episode, so an episode depends only on its start and actions.
    pub fn start(&mut self, start: &FetchStart) {
        *self = Self::new(self.kind);
        self.gripper
            .place(&mut self.physics, start.grip, start.grip_vel, start.fingers);
        if let (Some(h), Some((pos, euler))) = (self.object, start.object) {
            let body = &mut self.physics.world.bodies[h];
            body.set_position(Pose::from_parts(vec3(pos), from_euler(euler)), true);
            body.set_linvel(Vector::ZERO, true);
            body.set_angvel(Vector::ZERO, true);
        }
    }

    /// One control step of an action already clipped to ±1.
    pub fn step(&mut self, action: &[f32]) {
        let d = [0, 1, 2].map(|k| action[k] * ACTION_SCALE);
        let finger = action.get(3).copied().unwrap_or(0.0);
        self.gripper.command(&mut self.physics, d, finger);
        self.was_moving = self.object_speeding();
        self.touched = false;
        for _ in 0..self.physics.substeps {
            self.gripper.drive(&mut self.physics);
            self.physics.step();
            let on_object = self.gripper_on_object();
            self.gripper.follow(&self.physics, on_object);
            self.touched |= on_object;
        }
    }

    /// What the observation is made of.
    pub fn state(&self) -> FetchState {
        let p = &self.physics;
        FetchState {
            grip_pos: self.gripper.position(p),
            grip_velp: self.gripper.velocity(p),
            fingers: self.gripper.fingers(p),
            finger_vel: self.gripper.finger_velocities(p),
            object: self.object.map(|h| {
                let b = &p.world.bodies[h];
                ObjectState {
                    pos: arr3(b.translation()),
                    euler: to_euler(*b.rotation()),
                    velp: arr3(b.linvel()),
                    velr: arr3(b.angvel()),
                }
            }),
        }
    }

    /// The task.
    pub fn kind(&self) -> FetchKind {
        self.kind
    }

    /// The object's orientation, for drawing.
    pub fn object_rotation(&self) -> Option<Quat> {
        self.object
            .map(|h| *self.physics.world.bodies[h].rotation())
    }

    /// The physics world (read only).
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The gripper.
    pub fn gripper(&self) -> &Gripper {
        &self.gripper
    }
}
