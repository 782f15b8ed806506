"""One Stable-Baselines3-style PPO update (the train() phase only, no env) in PyTorch.

Not part of the test suite. Run: python ppo_update_torch.py [threads]  (needs torch).
A rollout of 2048 transitions is already collected; input 13 (FetchReach observation 10 +
goal 3), action 4. Separate actor 13-64-64-4 and value 13-64-64-1 tanh MLPs, state-independent
log_std (init 0), orthogonal init (sqrt(2) hidden, 0.01 policy output, 1.0 value output), zero
biases, one Adam (lr 3e-4, eps 1e-5) over all parameters. 10 epochs x 32 minibatches of 64:
per-minibatch advantage normalisation, clipped surrogate (0.2), value MSE (coef 0.5), entropy
coef 0.0, grad-norm clip 0.5; approx_kl, clip fraction and the per-minibatch logged losses are
computed as SB3 does. Reports the median ms per whole update (all 320 minibatches).
"""
import math
import statistics
import sys
import time

import torch
from torch import nn
from torch.distributions import Normal

OBS, ACT, N, H = 13, 4, 2048, 64
EPOCHS, BATCH = 10, 64
LR, EPS, CLIP, VF_COEF, ENT_COEF, MAX_GRAD = 3e-4, 1e-5, 0.2, 0.5, 0.0, 0.5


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


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    policy = Policy()
    opt = torch.optim.Adam(policy.parameters(), lr=LR, eps=EPS)
    obs, actions = torch.randn(N, OBS), torch.randn(N, ACT)
    advantages, returns = torch.randn(N), torch.randn(N)
    with torch.no_grad():
        old_log_prob = policy.evaluate(obs, actions)[0]

    def update():
        pg_losses, value_losses, entropy_losses, clip_fractions, approx_kls = [], [], [], [], []
        for _ in range(EPOCHS):
            perm = torch.randperm(N)
            for start in range(0, N, BATCH):
                idx = perm[start:start + BATCH]
                o, a, old_lp = obs[idx], actions[idx], old_log_prob[idx]
                adv, ret = advantages[idx], returns[idx]
                log_prob, entropy, values = policy.evaluate(o, a)
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                ratio = torch.exp(log_prob - old_lp)
                surr = torch.min(adv * ratio, adv * torch.clamp(ratio, 1 - CLIP, 1 + CLIP))
                policy_loss = -surr.mean()
                pg_losses.append(policy_loss.item())
                clip_fractions.append(((ratio - 1).abs() > CLIP).float().mean().item())
                value_loss = nn.functional.mse_loss(ret, values)
                value_losses.append(value_loss.item())
                entropy_loss = -entropy.mean()
                entropy_losses.append(entropy_loss.item())
                loss = policy_loss + ENT_COEF * entropy_loss + VF_COEF * value_loss
                with torch.no_grad():
                    log_ratio = log_prob - old_lp
                    approx_kls.append(((torch.exp(log_ratio) - 1) - log_ratio).mean().item())
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(policy.parameters(), MAX_GRAD)
                opt.step()
        return statistics.mean(approx_kls)

    for _ in range(2):
        update()
    times = []
    for _ in range(10):
        start = time.perf_counter()
        update()
        times.append((time.perf_counter() - start) * 1e3)
    ms = statistics.median(times)
    print(f"torch {torch.__version__}, {threads} thread(s): PPO {N} transitions, "
          f"{EPOCHS}x{N // BATCH} minibatches of {BATCH}: {ms:.1f} ms per update "
          f"(median of {len(times)}, {ms * 1e3 / (EPOCHS * N // BATCH):.0f} us per minibatch)")


if __name__ == "__main__":
    main()
