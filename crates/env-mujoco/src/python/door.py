"""The door tasks' step, reset and observation on the mujoco package (loaded by gadrl's
MuJoCo backend from door.xml). docs/tasks.md: 20 substeps of 0.002 s per step, the end
effector moved 0.05 m per unit action; the reset state comes from the Rust side.
Returns the observation, the target point fixed at reset and the hinge angle; the Rust side
makes each task's goals from them (gadrl_tasks::door)."""
import mujoco
import numpy as np

SUBSTEPS = 20
DT = 0.002 * SUBSTEPS


class Door:
    def __init__(self, xml):
        self.m = mujoco.MjModel.from_xml_string(xml)
        self.d = mujoco.MjData(self.m)
        self.grip = self.m.site("grip").id
        self.target = self.m.site("target").id
        self.door = self.m.body("door").id
        self.hinge = self.m.joint("hinge").qposadr[0]
        self.free = self.m.joint("gripper").qposadr[0]
        self.gripper = self.m.body("gripper").id
        self.goal = np.zeros(3)

    def reset(self, hinge, grip):
        """Starts an episode with the hinge at `hinge` and the gripper at `grip` (sampled by
        the Rust side from the episode's RNG)."""
        mujoco.mj_resetData(self.m, self.d)
        self.d.qpos[self.hinge] = hinge
        self.d.qpos[self.free:self.free + 3] = grip
        self.d.mocap_pos[0] = grip
        mujoco.mj_forward(self.m, self.d)
        self.goal = self.d.site_xpos[self.target].copy()
        return self.obs()

    def step(self, action):
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        # Re-based on where the gripper is (as Fetch's mocap): a blocked gripper winds nothing up.
        self.d.mocap_pos[0] = self.d.xpos[self.gripper] + 0.05 * a[:3]
        for _ in range(SUBSTEPS):
            mujoco.mj_step(self.m, self.d)
        return self.obs()

    def hinge_angle(self):
        return float(self.d.qpos[self.hinge])

    def obs(self):
        grip = self.d.site_xpos[self.grip].copy()
        target = self.d.site_xpos[self.target].copy()
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.m, self.d, mujoco.mjtObj.mjOBJ_SITE, self.grip, vel, 0)
        grip_velp = vel[3:].copy()
        mujoco.mj_objectVelocity(self.m, self.d, mujoco.mjtObj.mjOBJ_SITE, self.target, vel, 0)
        target_velr, target_velp = vel[:3].copy(), vel[3:].copy()
        quat = self.d.xquat[self.door]
        euler = np.zeros(3)
        w, x, y, z = quat
        euler[0] = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        euler[1] = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
        euler[2] = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        observation = np.concatenate([
            grip, target, target - grip, euler, (target_velp - grip_velp) * DT,
            target_velr * DT, grip_velp * DT,
        ])
        return {"observation": observation, "target": self.goal.copy(), "hinge": self.hinge_angle()}
