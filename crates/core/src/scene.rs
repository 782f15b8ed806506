//! What a task's world looks like at this moment, for drawing (`gadrl render`): each body as
//! a convex set of points in world coordinates (z up), tagged with what it is, and the goal
//! point when the goal is one. Backend-neutral: a renderer projects and fills hulls, so any
//! physics backend can describe its shapes without the renderer knowing them.

use serde::{Deserialize, Serialize};

/// What a drawn body is (its colour).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The floor (not drawn, and left out of the view's bounds).
    Floor,
    /// A table or another fixed support.
    Table,
    /// The gripper or end effector (palm, fingers, sphere).
    Gripper,
    /// The object to move (block, puck).
    Object,
    /// Anything else (door, arm links, posts).
    Other,
}

/// One body: its role and a convex point set whose hull is its outline in any projection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneBody {
    /// What it is.
    pub role: Role,
    /// Points of its surface in world coordinates (m).
    pub points: Vec<[f32; 3]>,
}

/// A snapshot of a task's world.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Scene {
    /// The bodies.
    pub bodies: Vec<SceneBody>,
    /// The goal point, when the goal is a point in space.
    pub goal: Option<[f32; 3]>,
}
