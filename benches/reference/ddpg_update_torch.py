"""The same DDPG(+HER) update as gadrl's `ddpg_update_batch256_3x256` bench, in PyTorch.

Not part of the test suite. Run: python ddpg_update_torch.py [threads]  (needs torch).
Critic target from the target nets, critic MSE step, actor step through the critic with the
action penalty, Adam on both: batch 256, 3x256 ReLU, obs 25 + goal 3, action 4.
"""
import sys
import time

import torch
from torch import nn

OBS, GOAL, ACT, BATCH, H = 25, 3, 4, 256, 256


def mlp(i, o):
    layers, d = [], i
    for _ in range(3):
        layers += [nn.Linear(d, H), nn.ReLU()]
        d = H
    layers.append(nn.Linear(d, o))
    net = nn.Sequential(*layers)
    for m in net:
        if isinstance(m, nn.Linear):
            nn.init.xavier_uniform_(m.weight)
            nn.init.zeros_(m.bias)
    return net


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    actor, critic = mlp(OBS + GOAL, ACT), mlp(ACT + OBS + GOAL, 1)
    actor_t, critic_t = mlp(OBS + GOAL, ACT), mlp(ACT + OBS + GOAL, 1)
    actor_t.load_state_dict(actor.state_dict())
    critic_t.load_state_dict(critic.state_dict())
    opt_a = torch.optim.Adam(actor.parameters(), lr=1e-3)
    opt_c = torch.optim.Adam(critic.parameters(), lr=1e-3)
    o, o2 = torch.rand(BATCH, OBS) * 2 - 1, torch.rand(BATCH, OBS) * 2 - 1
    g, u = torch.rand(BATCH, GOAL) * 2 - 1, torch.rand(BATCH, ACT) * 2 - 1
    r = -(torch.arange(BATCH) % 2).float().unsqueeze(1)
    gamma, clip_return, l2 = 0.98, 50.0, 1.0

    def update():
        og, og2 = torch.cat([o, g], 1), torch.cat([o2, g], 1)
        with torch.no_grad():
            q2 = critic_t(torch.cat([torch.tanh(actor_t(og2)), og2], 1))
            y = (r + gamma * q2).clamp(-clip_return, 0.0)
        critic_loss = (critic(torch.cat([u, og], 1)) - y).pow(2).mean()
        pi = torch.tanh(actor(og))
        actor_loss = -critic(torch.cat([pi, og], 1)).mean() + l2 * pi.pow(2).mean()
        opt_c.zero_grad()
        critic_loss.backward()
        opt_a.zero_grad()
        # Actor gradients only (as baselines: each loss differentiates its own variables).
        actor_loss.backward(inputs=list(actor.parameters()))
        opt_c.step()
        opt_a.step()

    for _ in range(20):
        update()
    n, start = 200, time.perf_counter()
    for _ in range(n):
        update()
    ms = (time.perf_counter() - start) / n * 1e3
    print(f"torch {torch.__version__}, {threads} thread(s): {ms:.2f} ms per update")


if __name__ == "__main__":
    main()
