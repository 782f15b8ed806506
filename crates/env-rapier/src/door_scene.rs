//! The door tasks' world, the MuJoCo backend's `models/door.xml` rebuilt in rapier: a door
//! 0.04 × 0.4 × 1.0 m (5 kg) with a handle (0.2 kg) on a passive, damped vertical hinge at its
//! edge, the post beside it, the floor, and the end effector — a 2 cm sphere of 0.5 kg driven
//! towards a displacement target re-based on its own position every control step (MuJoCo's
//! mocap weld, [`DOOR_TRACKER`]). The sphere is a dynamic body whose velocity the drive sets
//! before each physics step, so the solver stops it at the door (it pushes the door open
//! instead of passing through it). Nothing here feels gravity: the sphere is gravity
//! compensated in the model, and gravity exerts no torque about the vertical hinge.

use gadrl_tasks::door::{door_point, HINGE_POS, HINGE_RANGE, OBS_DIM, STEP};
use rapier3d::glamx::Quat;
use rapier3d::prelude::*;

use crate::physics::{arr3, tag, vec3, Physics};
use crate::tracker::Tracker;

/// Control step (s), the task's.
pub use gadrl_tasks::door::DT;
/// Physics steps per control step.
pub const SUBSTEPS: usize = 4;
/// The end effector's radius (m).
pub const TIP_RADIUS: f32 = 0.02;
/// The end effector's mass (kg): the model's sphere weighs 0.5 kg, but MuJoCo's weld drives
/// it with a reference acceleration whatever it pushes, as the arm behind it would; 7 kg
/// makes the door swing as in MuJoCo (along the committed `door_open` expert fixture the
/// hinge stays within 0.03 rad of MuJoCo's and succeeds at the same step; 0.5 kg lagged
/// 0.7 rad behind).
pub const TIP_MASS: f32 = 7.0;
/// The door panel's half extents (m) and its centre in the door's frame (x towards the door's
/// back, y along the door from the hinge).
pub const PANEL_HALF: [f32; 3] = [0.02, 0.2, 0.5];
/// See [`PANEL_HALF`].
pub const PANEL_CENTRE: [f32; 2] = [0.0, 0.2];
/// The panel's mass (kg).
pub const PANEL_MASS: f32 = 5.0;
/// The handle's half extents and centre in the door's frame (m); its front face is
/// `gadrl_tasks::door::HANDLE_FACE`.
pub const HANDLE_HALF: [f32; 3] = [0.03, 0.01, 0.08];
/// See [`HANDLE_HALF`].
pub const HANDLE_CENTRE: [f32; 2] = [-0.05, 0.34];
/// The handle's mass (kg).
pub const HANDLE_MASS: f32 = 0.2;
/// The target point (MuJoCo's `target` site) in the door's frame (m).
pub const TARGET: [f32; 2] = [-0.09, 0.34];
/// The hinge's viscous damping (N·m·s/rad) and armature (kg·m²), as the model's joint.
pub const HINGE_DAMPING: f32 = 2.0;
/// See [`HINGE_DAMPING`].
pub const HINGE_ARMATURE: f32 = 0.01;
/// The post beside the hinge: centre and half extents (m).
pub const POST_CENTRE: [f32; 3] = [1.0, -0.25, 0.55];
/// See [`POST_CENTRE`].
pub const POST_HALF: [f32; 3] = [0.02, 0.02, 0.55];
/// The contacts' softness (natural frequency in Hz, damping ratio): four times rapier's
/// default frequency, so the driven sphere pressed into a door that cannot give way (open to
/// its limit) sinks 0.3 mm instead of 5.6 mm; MuJoCo's tip contacts are likewise much stiffer
/// than the weld driving the tip.
pub const CONTACT_FREQUENCY: f32 = 120.0;
/// See [`CONTACT_FREQUENCY`].
pub const CONTACT_DAMPING_RATIO: f32 = 10.0;
/// Friction of every surface (MuJoCo's default, combined by the larger coefficient).
pub const FRICTION: f32 = 1.0;

/// How the door's end effector follows its mocap target at [`SUBSTEPS`] physics steps per
/// control step: fitted to the free motion of the committed `mujoco.door_reach` fixture
/// (within 0.3 mm over its 100 steps of random actions). No drift: the tip is gravity
/// compensated.
pub const DOOR_TRACKER: Tracker = Tracker {
    omega: [54.0, 54.0, 54.0],
    zeta: [0.95, 0.95, 0.95],
    bias: [0.0; 3],
};

/// Where a door episode starts: what a reset observation shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoorState {
    /// The end effector's position (m).
    pub grip: [f32; 3],
    /// Its velocity (m/s).
    pub grip_vel: [f32; 3],
    /// The hinge angle (radians, positive open).
    pub hinge: f32,
    /// The hinge's angular velocity (rad/s).
    pub hinge_vel: f32,
}

/// The Euler angles `door.py` reports for orientation `q` (roll, pitch, yaw from the
/// quaternion, in that order).
pub fn door_euler(q: Quat) -> [f32; 3] {
    let (w, x, y, z) = (q.w, q.x, q.y, q.z);
    [
        (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)),
        (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin(),
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
    ]
}

/// The door's orientation at hinge angle `hinge`: the hinge axis is −z.
fn door_rotation(hinge: f32) -> Quat {
    Quat::from_rotation_z(-hinge)
}

fn collider(shape: ColliderBuilder, mass: f32) -> Collider {
    shape
        .friction(FRICTION)
        .friction_combine_rule(CoefficientCombineRule::Max)
        .mass(mass)
        .build()
}

/// The door tasks' world.
pub struct DoorScene {
    physics: Physics,
    tip: RigidBodyHandle,
    door: RigidBodyHandle,
    hinge_joint: ImpulseJointHandle,
    target: [f32; 3],
}

impl DoorScene {
    /// The world with the door shut and the end effector at `gadrl_tasks::door::HOME`.
    pub fn new() -> Self {
        let mut physics = Physics::new(DT, SUBSTEPS);
        physics.world.integration_parameters.contact_softness =
            SpringCoefficients::new(CONTACT_FREQUENCY, CONTACT_DAMPING_RATIO);
        // The floor: MuJoCo's 3 × 3 m plane, its top at z = 0.
        physics.fixed_box([0.0, 0.0, -0.1], [3.0, 3.0, 0.1], FRICTION, tag::FLOOR);
        physics.fixed_box(POST_CENTRE, POST_HALF, FRICTION, tag::NONE);
        let w = &mut physics.world;
        let frame = w.insert_body(RigidBodyBuilder::fixed().translation(vec3(HINGE_POS)));
        let door = w.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(vec3(HINGE_POS))
                .gravity_scale(0.0)
                .can_sleep(false)
                // MuJoCo's armature: rotor inertia about the hinge axis, no mass.
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    0.0,
                    Vector::new(0.0, 0.0, HINGE_ARMATURE),
                )),
        );
        let [px, py] = PANEL_CENTRE;
        let panel = ColliderBuilder::cuboid(PANEL_HALF[0], PANEL_HALF[1], PANEL_HALF[2])
            .translation(Vector::new(px, py, 0.0));
        w.insert_collider(collider(panel, PANEL_MASS), Some(door));
        let [hx, hy] = HANDLE_CENTRE;
        let handle = ColliderBuilder::cuboid(HANDLE_HALF[0], HANDLE_HALF[1], HANDLE_HALF[2])
            .translation(Vector::new(hx, hy, 0.0));
        w.insert_collider(collider(handle, HANDLE_MASS), Some(door));
        let joint = RevoluteJointBuilder::new(-Vector::Z)
            .limits([HINGE_RANGE.0, HINGE_RANGE.1])
            .motor_model(MotorModel::ForceBased)
            .motor_velocity(0.0, HINGE_DAMPING);
        let hinge_joint = w.impulse_joints.insert(frame, door, joint, true);
        let home = gadrl_tasks::door::HOME;
        let tip = w.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(vec3(home))
                .gravity_scale(0.0)
                .lock_rotations()
                .can_sleep(false),
        );
        w.insert_collider(
            collider(
                ColliderBuilder::ball(TIP_RADIUS).user_data(tag::GRIPPER),
                TIP_MASS,
            ),
            Some(tip),
        );
        Self {
            physics,
            tip,
            door,
            hinge_joint,
            target: home,
        }
    }

    /// Puts the end effector and the door where `state` says.
    pub fn start(&mut self, state: &DoorState) {
        let bodies = &mut self.physics.world.bodies;
        let tip = &mut bodies[self.tip];
        tip.set_translation(vec3(state.grip), true);
        tip.set_linvel(vec3(state.grip_vel), true);
        let hinge = state.hinge.clamp(HINGE_RANGE.0, HINGE_RANGE.1);
        let door = &mut bodies[self.door];
        door.set_position(
            Pose::from_parts(vec3(HINGE_POS), door_rotation(hinge)),
            true,
        );
        door.set_linvel(Vector::ZERO, true);
        door.set_angvel(Vector::new(0.0, 0.0, -state.hinge_vel), true);
        self.target = state.grip;
    }

    /// One control step of an action already clipped to ±1: the target is the end effector
    /// displaced by [`STEP`] per unit, and before every physics step the drive sets the
    /// sphere's velocity towards it.
    pub fn step(&mut self, action: &[f32]) {
        let at = self.grip();
        self.target = std::array::from_fn(|k| at[k] + STEP * action[k]);
        let h = self.physics.h();
        for _ in 0..self.physics.substeps {
            let tip = &mut self.physics.world.bodies[self.tip];
            let v =
                DOOR_TRACKER.velocity(arr3(tip.translation()), arr3(tip.linvel()), self.target, h);
            tip.set_linvel(vec3(v), true);
            self.physics.step();
        }
    }

    /// The end effector's position.
    pub fn grip(&self) -> [f32; 3] {
        arr3(self.physics.world.bodies[self.tip].translation())
    }

    /// The hinge angle (radians, positive open): minus the door's yaw.
    pub fn hinge(&self) -> f32 {
        -door_euler(*self.physics.world.bodies[self.door].rotation())[2]
    }

    /// The target point where the door is now.
    pub fn target_point(&self) -> [f32; 3] {
        let [x, y] = TARGET;
        arr3(self.physics.world.bodies[self.door].position() * Vector::new(x, y, 0.0))
    }

    /// The 21-wide observation into `out` (cleared first), in `door.py`'s order: grip,
    /// target, target − grip, door euler, (target − grip velocity)·dt, target angular
    /// velocity·dt, grip velocity·dt.
    pub fn observation_into(&self, out: &mut Vec<f32>) {
        let bodies = &self.physics.world.bodies;
        let (tip, door) = (&bodies[self.tip], &bodies[self.door]);
        let grip = arr3(tip.translation());
        let grip_vel = arr3(tip.linvel());
        let target = self.target_point();
        let target_vel = arr3(door.velocity_at_point(vec3(target)));
        let target_velr = arr3(door.angvel());
        out.clear();
        out.extend_from_slice(&grip);
        out.extend_from_slice(&target);
        out.extend((0..3).map(|k| target[k] - grip[k]));
        out.extend_from_slice(&door_euler(*door.rotation()));
        out.extend((0..3).map(|k| (target_vel[k] - grip_vel[k]) * DT));
        out.extend(target_velr.iter().map(|v| v * DT));
        out.extend(grip_vel.iter().map(|v| v * DT));
        debug_assert_eq!(out.len(), OBS_DIM);
    }

    /// Where the door's point `local` (door frame, at the hinge's height) is with the door at
    /// its current angle: [`door_point`] of the measured hinge.
    pub fn door_point(&self, local: [f32; 2]) -> [f32; 3] {
        door_point(local, self.hinge())
    }

    /// The door's body (for contact queries and drawing).
    pub fn door(&self) -> RigidBodyHandle {
        self.door
    }

    /// The end effector's body.
    pub fn tip(&self) -> RigidBodyHandle {
        self.tip
    }

    /// The hinge joint.
    pub fn hinge_joint(&self) -> ImpulseJointHandle {
        self.hinge_joint
    }

    /// The physics world (read only).
    pub fn physics(&self) -> &Physics {
        &self.physics
    }
}

impl Default for DoorScene {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_door_turns_about_minus_z_as_the_shared_spec_says() {
        let mut scene = DoorScene::new();
        for hinge in [0.0, 0.3, 1.2, HINGE_RANGE.1] {
            scene.start(&DoorState {
                grip: gadrl_tasks::door::HOME,
                grip_vel: [0.0; 3],
                hinge,
                hinge_vel: 0.0,
            });
            assert!((scene.hinge() - hinge).abs() < 1e-6);
            let e = door_euler(door_rotation(hinge));
            assert!(e[0].abs() < 1e-6 && e[1].abs() < 1e-6 && (e[2] + hinge).abs() < 1e-6);
            let (got, want) = (scene.target_point(), door_point(TARGET, hinge));
            assert!(
                (0..3).all(|k| (got[k] - want[k]).abs() < 1e-6),
                "{got:?} {want:?}"
            );
        }
    }

    #[test]
    fn the_handle_face_and_target_match_the_shared_spec() {
        use gadrl_tasks::door::HANDLE_FACE;
        assert_eq!(HANDLE_CENTRE[0] - HANDLE_HALF[0], HANDLE_FACE[0]);
        assert_eq!(HANDLE_CENTRE[1], HANDLE_FACE[1]);
        assert_eq!(TARGET[1], HANDLE_FACE[1]);
    }
}
