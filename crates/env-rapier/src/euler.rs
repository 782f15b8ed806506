//! Gymnasium-Robotics' Euler angles (`rotations.mat2euler`): the rotation is
//! `Rx(e0)·Ry(e1)·Rz(e2)`, which is glam's intrinsic `EulerRot::XYZ`.

use rapier3d::glamx::{EulerRot, Quat};

/// The Euler angles gymnasium reports for orientation `q`.
pub fn to_euler(q: Quat) -> [f32; 3] {
    let (a, b, c) = q.to_euler(EulerRot::XYZ);
    [a, b, c]
}

/// The orientation whose gymnasium Euler angles are `e`.
pub fn from_euler(e: [f32; 3]) -> Quat {
    Quat::from_euler(EulerRot::XYZ, e[0], e[1], e[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Rx(a)·Ry(b)·Rz(c)` applied to `v`, written out.
    fn rotate(e: [f32; 3], v: [f32; 3]) -> [f32; 3] {
        let rz =
            |[x, y, z]: [f32; 3], t: f32| [x * t.cos() - y * t.sin(), x * t.sin() + y * t.cos(), z];
        let ry = |[x, y, z]: [f32; 3], t: f32| {
            [x * t.cos() + z * t.sin(), y, -x * t.sin() + z * t.cos()]
        };
        let rx =
            |[x, y, z]: [f32; 3], t: f32| [x, y * t.cos() - z * t.sin(), y * t.sin() + z * t.cos()];
        rx(ry(rz(v, e[2]), e[1]), e[0])
    }

    #[test]
    fn angles_compose_as_gymnasium_and_round_trip() {
        let e = [0.3, -0.2, 0.7];
        let q = from_euler(e);
        for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            let got = q * rapier3d::glamx::Vec3::from(v);
            let want = rotate(e, v);
            for k in 0..3 {
                assert!((got[k] - want[k]).abs() < 1e-6, "{got:?} {want:?}");
            }
        }
        let back = to_euler(q);
        for k in 0..3 {
            assert!((back[k] - e[k]).abs() < 1e-5, "{back:?}");
        }
    }
}
