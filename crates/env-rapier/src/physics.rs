//! The rapier world every task steps: z up, gravity, a few large substeps per control step,
//! Coulomb friction (rapier's default model approximates friction per contact manifold, which
//! lets a pushed block turn differently), and MuJoCo's rule for combining friction (the larger
//! of the two coefficients).

use gadrl_core::{Role, SceneBody};
use rapier3d::prelude::*;

/// Gravity (m/s²), along −z as in MuJoCo's models.
pub const GRAVITY: f32 = -9.81;

/// What a collider is, for friction overrides by pair (its `user_data`).
pub mod tag {
    /// Anything without an override.
    pub const NONE: u128 = 0;
    /// A table top.
    pub const TABLE: u128 = 1;
    /// The gripper's palm and fingers.
    pub const GRIPPER: u128 = 2;
    /// A task's object.
    pub const OBJECT: u128 = 3;
    /// The floor.
    pub const FLOOR: u128 = 4;
}

/// A contact rule for a pair of collider tags (in either order), overriding what rapier
/// combines from the two colliders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairRule {
    /// One tag.
    pub a: u128,
    /// The other.
    pub b: u128,
    /// The pair's friction coefficient, if overridden.
    pub friction: Option<f32>,
    /// The pair's restitution, if overridden.
    pub restitution: Option<f32>,
}

/// Contact rules by pair, where MuJoCo's soft contacts behave unlike rigid ones: they let
/// the weld-driven gripper slide along the table although both surfaces have friction 1
/// (while a block on the same table sticks), and a struck puck leaves faster than the
/// gripper that hit it.
#[derive(Debug, Clone, Default)]
pub struct PairRules {
    /// The rules.
    pub rules: Vec<PairRule>,
}

impl PhysicsHooks for PairRules {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let a = context.colliders[context.collider1].user_data;
        let b = context.colliders[context.collider2].user_data;
        let Some(rule) = self
            .rules
            .iter()
            .find(|r| (r.a == a && r.b == b) || (r.a == b && r.b == a))
        else {
            return;
        };
        if let ModifiableContacts::Rigid(m) = &mut context.contacts {
            if let Some(f) = rule.friction {
                *m.friction = f;
            }
            if let Some(e) = rule.restitution {
                *m.restitution = e;
            }
        }
    }
}

/// A rapier world stepped `substeps` times per control step of `dt` seconds.
pub struct Physics {
    /// The bodies, colliders, joints and pipeline.
    pub world: PhysicsWorld,
    /// Physics steps per control step.
    pub substeps: usize,
    /// Contact rules by pair.
    pub pairs: PairRules,
}

impl Physics {
    /// An empty world for control steps of `dt` seconds split into `substeps`.
    pub fn new(dt: f32, substeps: usize) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, GRAVITY);
        let p = &mut world.integration_parameters;
        p.dt = dt / substeps as f32;
        p.friction_model = FrictionModel::Coulomb;
        // Millimetre accuracy: the default lets contacts sink 5 mm before correcting.
        p.normalized_allowed_linear_error = 0.0005;
        p.num_solver_iterations = 4;
        Self {
            world,
            substeps,
            pairs: PairRules::default(),
        }
    }

    /// One physics step.
    pub fn step(&mut self) {
        self.world.step_with_events(&self.pairs, &());
    }

    /// The physics step (s).
    pub fn h(&self) -> f32 {
        self.world.integration_parameters.dt
    }

    /// A fixed box: centre `centre`, half extents `half`, friction `friction`, tagged `tag`.
    pub fn fixed_box(
        &mut self,
        centre: [f32; 3],
        half: [f32; 3],
        friction: f32,
        tag: u128,
    ) -> ColliderHandle {
        let collider = ColliderBuilder::cuboid(half[0], half[1], half[2])
            .translation(vec3(centre))
            .user_data(tag)
            .friction(friction)
            .friction_combine_rule(CoefficientCombineRule::Max)
            .build();
        self.world.colliders.insert(collider)
    }
}

/// Points on the surface of `shape` (local frame) whose hull is its outline: a box's corners,
/// rims of circles for round shapes.
fn outline(shape: &dyn Shape) -> Vec<Vector> {
    let circle = |centre: Vector, radius: f32, axis: usize| {
        (0..16).map(move |i| {
            let t = i as f32 * std::f32::consts::TAU / 16.0;
            let (s, c) = t.sin_cos();
            let mut v = centre;
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            v[u] += radius * c;
            v[w] += radius * s;
            v
        })
    };
    if let Some(b) = shape.as_cuboid() {
        let h = b.half_extents;
        (0..8)
            .map(|i| {
                let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                Vector::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
            })
            .collect()
    } else if let Some(b) = shape.as_ball() {
        (0..3)
            .flat_map(|axis| circle(Vector::ZERO, b.radius, axis))
            .collect()
    } else if let Some(c) = shape.as_cylinder() {
        let (top, bottom) = (Vector::Y * c.half_height, Vector::Y * -c.half_height);
        circle(top, c.radius, 1)
            .chain(circle(bottom, c.radius, 1))
            .collect()
    } else if let Some(c) = shape.as_capsule() {
        let (a, b, r) = (c.segment.a, c.segment.b, c.radius);
        (0..3)
            .flat_map(|axis| circle(a, r, axis).chain(circle(b, r, axis)))
            .collect()
    } else {
        Vec::new()
    }
}

impl Physics {
    /// Every collider as a scene body in world coordinates, its role from its tag.
    pub fn scene_bodies(&self) -> Vec<SceneBody> {
        self.world
            .colliders
            .iter()
            .map(|(_, c)| {
                let pose = c.position();
                let role = match c.user_data {
                    tag::FLOOR => Role::Floor,
                    tag::TABLE => Role::Table,
                    tag::GRIPPER => Role::Gripper,
                    tag::OBJECT => Role::Object,
                    _ => Role::Other,
                };
                let points = outline(c.shape())
                    .into_iter()
                    .map(|p| arr3(pose.transform_point(p)))
                    .collect();
                SceneBody { role, points }
            })
            .collect()
    }
}

/// `[x, y, z]` as rapier's vector.
pub fn vec3(v: [f32; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

/// Rapier's vector as `[x, y, z]`.
pub fn arr3(v: Vector) -> [f32; 3] {
    [v.x, v.y, v.z]
}
