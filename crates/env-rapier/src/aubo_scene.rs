//! `aubo_reach_dynamic`'s arm, the MuJoCo backend's `models/aubo_i5.xml` rebuilt in rapier:
//! the Aubo i5's four driven joints as a reduced-coordinate chain (a rapier multibody) on a
//! fixed base — shoulder about z 0.21 m above the floor, upper arm about y 0.0985 m above it,
//! forearm about y 0.408 m further, wrist 1 about y 0.376 m further — with the model's link
//! shapes and masses, joint damping and armature, ±1.7 rad limits and a position motor per
//! joint whose target the task re-bases on the measured angle every control step. The links
//! feel no gravity (the arm's controller compensates it, as the model's `gravcomp`) and
//! collide with nothing (a joint-space reaching task).

use gadrl_tasks::aubo::{JOINTS, JOINT_LIMIT};
use gadrl_tasks::aubo_reach_dynamic::{BASE_HEIGHT, DT, FOREARM, SHOULDER_HEIGHT, UPPER_ARM};
use rapier3d::prelude::*;

use crate::physics::Physics;

/// Physics steps per 0.04 s control step (MuJoCo takes 20 of 0.002 s). Along MuJoCo's two
/// expert fixtures the angles stay within 0.06 rad of MuJoCo's at 5 (0.04 at 10, 0.03 at 20,
/// each step costing about the same).
pub const SUBSTEPS: usize = 5;
/// The position servos' stiffness (N·m/rad): the model's `kp`, as a force-based motor (a
/// torque, not scaled by the links' inertia) solved implicitly. With the model's damping the
/// arm moves as MuJoCo's: at full action about 0.028 rad per control step, a held target
/// 0.05 rad away reached in about three steps.
pub const SERVO_STIFFNESS: f32 = 300.0;
/// The joints' viscous damping (N·m·s/rad) and armature (kg·m²), as the model's defaults.
pub const JOINT_DAMPING: f32 = 15.0;
/// See [`JOINT_DAMPING`].
pub const ARMATURE: f32 = 0.1;
/// The wrist link's length (m) to the tool site.
pub const WRIST: f32 = 0.12;

/// A link: its joint axis, the joint's position in the parent link's frame, and its shape
/// (a capsule along z from the joint of `length` and `radius`, or the shoulder's cylinder)
/// and mass.
struct LinkSpec {
    axis: Vector,
    offset: f32,
    length: f32,
    radius: f32,
    mass: f32,
    cylinder: bool,
}

const LINKS: [LinkSpec; JOINTS] = [
    LinkSpec {
        axis: Vector::Z,
        offset: BASE_HEIGHT,
        length: 0.098,
        radius: 0.065,
        mass: 2.5,
        cylinder: true,
    },
    LinkSpec {
        axis: Vector::Y,
        offset: SHOULDER_HEIGHT,
        length: UPPER_ARM,
        radius: 0.05,
        mass: 4.5,
        cylinder: false,
    },
    LinkSpec {
        axis: Vector::Y,
        offset: UPPER_ARM,
        length: FOREARM,
        radius: 0.04,
        mass: 2.5,
        cylinder: false,
    },
    LinkSpec {
        axis: Vector::Y,
        offset: FOREARM,
        length: WRIST,
        radius: 0.035,
        mass: 1.2,
        cylinder: false,
    },
];

/// The arm's world.
pub struct AuboScene {
    physics: Physics,
    links: [RigidBodyHandle; JOINTS],
    joints: [MultibodyJointHandle; JOINTS],
}

impl AuboScene {
    /// The arm at q = 0 (straight up), at rest, servos holding it there.
    pub fn new() -> Self {
        let mut physics = Physics::new(DT, SUBSTEPS);
        let w = &mut physics.world;
        let base = w.insert_body(RigidBodyBuilder::fixed());
        let base_shape = ColliderBuilder::cylinder(BASE_HEIGHT / 2.0, 0.08)
            .translation(Vector::new(0.0, 0.0, BASE_HEIGHT / 2.0))
            .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0))
            .collision_groups(InteractionGroups::none());
        w.insert_collider(base_shape.build(), Some(base));
        let mut parent = base;
        let mut z = 0.0;
        let mut links = [base; JOINTS];
        let mut joints = Vec::with_capacity(JOINTS);
        for (k, spec) in LINKS.iter().enumerate() {
            z += spec.offset;
            let body = w.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(Vector::new(0.0, 0.0, z))
                    .gravity_scale(0.0)
                    .can_sleep(false),
            );
            let half = spec.length / 2.0;
            let shape = if spec.cylinder {
                ColliderBuilder::cylinder(half, spec.radius).rotation(Vector::new(
                    std::f32::consts::FRAC_PI_2,
                    0.0,
                    0.0,
                ))
            } else {
                ColliderBuilder::capsule_z(half, spec.radius)
            };
            let collider = shape
                .translation(Vector::new(0.0, 0.0, half))
                .mass(spec.mass)
                .collision_groups(InteractionGroups::none());
            w.insert_collider(collider.build(), Some(body));
            let joint = RevoluteJointBuilder::new(spec.axis)
                .local_anchor1(Vector::new(0.0, 0.0, spec.offset))
                .local_anchor2(Vector::ZERO)
                .limits([-JOINT_LIMIT, JOINT_LIMIT])
                .motor_model(MotorModel::ForceBased)
                .motor_position(0.0, SERVO_STIFFNESS, 0.0)
                .contacts_enabled(false);
            if let Some(h) = w.multibody_joints.insert(parent, body, joint, true) {
                joints.push(h);
            }
            links[k] = body;
            parent = body;
        }
        let joints: [MultibodyJointHandle; JOINTS] = match joints.try_into() {
            Ok(j) => j,
            Err(_) => unreachable!("a fresh chain of new bodies always links"),
        };
        if let Some((mb, _)) = w.multibody_joints.get_mut(joints[0]) {
            // Settle the fixed root (its free joint collapses), then the model's damping and
            // armature on the four joints' degrees of freedom.
            mb.forward_kinematics(&w.bodies, true);
            mb.set_self_contacts_enabled(false);
            mb.damping_mut().fill(JOINT_DAMPING);
            mb.armature_mut().fill(ARMATURE);
            debug_assert_eq!(mb.ndofs(), JOINTS);
        }
        Self {
            physics,
            links,
            joints,
        }
    }

    /// Sets the joint angles `q` (clipped to the range) and velocities `qvel` (rad/s), the
    /// servos holding `q`.
    pub fn set_state(&mut self, q: &[f32; JOINTS], qvel: &[f32; JOINTS]) {
        let w = &mut self.physics.world;
        let ids = self
            .joints
            .map(|h| w.multibody_joints.get(h).map_or(usize::MAX, |(_, id)| id));
        let Some((mb, _)) = w.multibody_joints.get_mut(self.joints[0]) else {
            return;
        };
        let q = q.map(|q| q.clamp(-JOINT_LIMIT, JOINT_LIMIT));
        // The generalized coordinates are moved by displacements, one per degree of freedom.
        let mut disp = [0.0; JOINTS];
        let mut dofs = [usize::MAX; JOINTS];
        for (k, &id) in ids.iter().enumerate() {
            if let Some(link) = mb.link(id) {
                dofs[k] = link.assembly_id();
                if let Some(d) = disp.get_mut(dofs[k]) {
                    *d = q[k] - link.joint().coords()[3];
                }
            }
        }
        mb.apply_displacements(&disp);
        let mut vel = mb.generalized_velocity_mut();
        for (&d, &v) in dofs.iter().zip(qvel) {
            if d < vel.len() {
                vel[d] = v;
            }
        }
        mb.forward_kinematics(&w.bodies, false);
        mb.update_rigid_bodies(&mut w.bodies, true);
        self.set_targets(&q);
    }

    /// Aims each joint's servo at `targets` (radians).
    pub fn set_targets(&mut self, targets: &[f32; JOINTS]) {
        let w = &mut self.physics.world;
        for (h, &t) in self.joints.iter().zip(targets) {
            if let Some((mb, link)) = w.multibody_joints.get_mut(*h) {
                if let Some(link) = mb.link_mut(link) {
                    link.joint
                        .data
                        .set_motor_position(JointAxis::AngX, t, SERVO_STIFFNESS, 0.0);
                }
            }
        }
    }

    /// One control step towards the servo targets `targets`.
    pub fn step(&mut self, targets: &[f32; JOINTS]) {
        self.set_targets(targets);
        for _ in 0..self.physics.substeps {
            self.physics.step();
        }
    }

    /// The joint angles (radians) and velocities (rad/s).
    pub fn joints(&self) -> ([f32; JOINTS], [f32; JOINTS]) {
        let mut q = [0.0; JOINTS];
        let mut qvel = [0.0; JOINTS];
        for (k, h) in self.joints.iter().enumerate() {
            if let Some((mb, link)) = self.physics.world.multibody_joints.get(*h) {
                if let Some(link) = mb.link(link) {
                    q[k] = link.joint().coords()[3];
                    qvel[k] = mb.generalized_velocity()[link.assembly_id()];
                }
            }
        }
        (q, qvel)
    }

    /// The link bodies, shoulder first (for drawing).
    pub fn links(&self) -> [RigidBodyHandle; JOINTS] {
        self.links
    }

    /// The physics world (read only).
    pub fn physics(&self) -> &Physics {
        &self.physics
    }
}

impl Default for AuboScene {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arm_holds_a_bent_pose_and_reaches_a_held_target_in_a_few_steps() {
        let q0 = [0.5, 1.2, -1.0, 0.7];
        let mut scene = AuboScene::new();
        scene.set_state(&q0, &[0.0; JOINTS]);
        for _ in 0..50 {
            scene.step(&q0);
        }
        // Gravity compensated and nothing to push it: it stays put.
        let (q, v) = scene.joints();
        assert!((0..JOINTS).all(|k| (q[k] - q0[k]).abs() < 1e-5 && v[k].abs() < 1e-4));
        let target = q0.map(|q| q + 0.05);
        let mut errors = Vec::new();
        for _ in 0..30 {
            scene.step(&target);
            let (q, _) = scene.joints();
            errors.push(
                (0..JOINTS)
                    .map(|k| (target[k] - q[k]).abs())
                    .fold(0.0, f32::max),
            );
        }
        // Most of a 0.05 rad step within three control steps, settled within 30.
        assert!(errors[2] < 0.025, "{errors:?}");
        assert!(errors[29] < 1e-3, "{errors:?}");
    }

    #[test]
    fn the_joint_limits_hold() {
        let mut scene = AuboScene::new();
        scene.set_state(&[1.65; JOINTS], &[0.0; JOINTS]);
        for _ in 0..50 {
            scene.step(&[2.5; JOINTS]);
        }
        // Even a servo aimed 0.8 rad past them (the task's targets never are) is stopped
        // within 0.01 rad.
        let (q, _) = scene.joints();
        assert!(q.iter().all(|&q| q <= JOINT_LIMIT + 0.01), "{q:?}");
    }
}
