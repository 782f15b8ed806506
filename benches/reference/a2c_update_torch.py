"""One Stable-Baselines3-style A2C update (the train() phase only, no env) in PyTorch.

Not part of the test suite. Run: python a2c_update_torch.py [threads] [n_envs]  (needs torch).
The rollout is n_steps 5 x n_envs (default 1; the result for n_envs 8 is printed as well) of
input 13 (FetchReach observation 10 + goal 3), action 4. Same networks and init as
ppo_update_torch.py: separate actor 13-64-64-4 and value 13-64-64-1 tanh MLPs, log_std (init 0),
orthogonal init, zero biases; one RMSprop (lr 7e-4, alpha 0.99, eps 1e-5, weight_decay 0).
No advantage normalisation, policy loss -mean(A * logp), value MSE (coef 0.5), entropy coef 0.0,
grad-norm clip 0.5, one step. Reports the median ms per update.
"""
import math
import statistics
import sys
import time

import torch
from torch import nn
from torch.distributions import Normal

OBS, ACT, N_STEPS, H = 13, 4, 5, 64
LR, ALPHA, EPS, VF_COEF, ENT_COEF, MAX_GRAD = 7e-4, 0.99, 1e-5, 0.5, 0.0, 0.5


def mlp(i, o, out_gain):
    net = nn.Sequential(nn.Linear(i, H), nn.Tanh(), nn.Linear(H, H), nn.Tanh(), nn.Linear(H, o))
    linears = [m for m in net if isinstance(m, nn.Linear)]
    for k, m in enumerate(linears):
        nn.init.orthogonal_(m.weight, gain=out_gain if k == len(linears) - 1 else math.sqrt(2))
        nn.init.zeros_(m.bias)
    return net


class Policy(nn.Module):
    def __init__(self):
        super().__init__()
        self.pi = mlp(OBS, ACT, 0.01)
        self.vf = mlp(OBS, 1, 1.0)
        self.log_std = nn.Parameter(torch.zeros(ACT))

    def evaluate(self, obs, actions):
        """log_prob (summed over action dims), entropy (summed), value of each row.

        Through torch.distributions.Normal (argument validation on, torch's default), as SB3's
        DiagGaussianDistribution does, so its overhead is part of the measured cost.
        """
        mean = self.pi(obs)
        dist = Normal(mean, torch.ones_like(mean) * self.log_std.exp())
        log_prob, entropy = dist.log_prob(actions).sum(1), dist.entropy().sum(1)
        return log_prob, entropy, self.vf(obs).flatten()


def bench(n_envs, reps=2000, warmup=200):
    torch.manual_seed(0)
    n = N_STEPS * n_envs
    policy = Policy()
    opt = torch.optim.RMSprop(policy.parameters(), lr=LR, alpha=ALPHA, eps=EPS, weight_decay=0)
    obs, actions = torch.randn(n, OBS), torch.randn(n, ACT)
    advantages, returns = torch.randn(n), torch.randn(n)

    def update():
        # SB3's buffer still shuffles when the whole rollout is one batch.
        idx = torch.randperm(n)
        o, a, adv, ret = obs[idx], actions[idx], advantages[idx], returns[idx]
        log_prob, entropy, values = policy.evaluate(o, a)
        policy_loss = -(adv * log_prob).mean()
        value_loss = nn.functional.mse_loss(ret, values)
        entropy_loss = -entropy.mean()
        loss = policy_loss + ENT_COEF * entropy_loss + VF_COEF * value_loss
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(policy.parameters(), MAX_GRAD)
        opt.step()
        return policy_loss.item(), value_loss.item(), entropy_loss.item()

    for _ in range(warmup):
        update()
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        update()
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times)


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    n_envs = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    torch.set_num_threads(threads)
    for envs in dict.fromkeys([n_envs, 8]):
        ms = bench(envs)
        print(f"torch {torch.__version__}, {threads} thread(s): A2C {N_STEPS}x{envs} transitions: "
              f"{ms:.3f} ms per update (median of 2000)")


if __name__ == "__main__":
    main()
