"""AuboReach's dynamic arm on the mujoco package (loaded by gadrl's MuJoCo backend from
aubo_i5.xml). The Rust side samples starts and goals and computes each step's servo targets
(gadrl_tasks::aubo_reach_dynamic); this sets the state, steps 20 x 0.002 s and reports the
joint angles."""
import mujoco
import numpy as np

SUBSTEPS = 20
JOINTS = ("shoulder", "upper_arm", "forearm", "wrist1")


class Aubo:
    def __init__(self, xml):
        self.m = mujoco.MjModel.from_xml_string(xml)
        self.d = mujoco.MjData(self.m)
        self.qpos = np.array([self.m.joint(j).qposadr[0] for j in JOINTS])
        self.qvel = np.array([self.m.joint(j).dofadr[0] for j in JOINTS])
        self.act = np.array([self.m.actuator(j).id for j in JOINTS])

    def reset(self, q):
        mujoco.mj_resetData(self.m, self.d)
        self.d.qpos[self.qpos] = q
        self.d.ctrl[self.act] = q
        mujoco.mj_forward(self.m, self.d)
        return self.state()

    def step(self, target):
        self.d.ctrl[self.act] = target
        for _ in range(SUBSTEPS):
            mujoco.mj_step(self.m, self.d)
        return self.state()

    def state(self):
        return {"q": self.d.qpos[self.qpos].copy(), "qvel": self.d.qvel[self.qvel].copy()}
