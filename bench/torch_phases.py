#!/usr/bin/python3
"""The learning core's hot loops in PyTorch, for a same-run comparison with adr_core_benchmark.

Each phase below is the PyTorch form of the step of the same name in bench/core_benchmark.cpp,
at the same sizes (state 11, action 3, VAE 750-750 with latent 6, policy 256-256, batch 256,
float32), so the two outputs compare line by line:

  vae_train             one ELBO step of a state-conditional VAE (reconstruction MSE + beta KL,
                        beta 0.5) and an Adam update
  ade                   one adversarial density step: importance-sampled log-densities (L = 10)
                        of a suboptimal and a demonstration batch, the loss
                        mean sigmoid(p(sub)) - mean sigmoid(p(demo)), backward, Adam
  is_density_eval       importance-sampled log p(a|s), L = 1 and L = 10, no gradient
  policy_train          weighted regression whose weights are recomputed on each batch from
                        both VAEs (L = 1), then the policy's backward and Adam
  bc_actor_update_only  one plain regression step of the policy
  gemm                  the best float32 product rate of the VAE's large shape (750x750 by
                        750x256) and of the decoder's L = 10 shape (750x750 by 750x2560)

Every step draws a fresh random batch from a 100k-sample pool. The rate printed is
1 / median step time, which a passing burst of load on the machine does not move much.
Run with Debian's interpreter and python3-torch:
  /usr/bin/python3 bench/torch_phases.py --threads 1
"""
import argparse
import math
import time

import torch

HALF_LOG_TWO_PI = 0.5 * math.log(2.0 * math.pi)


def gaussian_log_pdf(x, mean, std):
    return -0.5 * ((x - mean) / std) ** 2 - torch.log(std) - HALF_LOG_TWO_PI


def mlp(sizes, last_tanh):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]))
        if i + 2 < len(sizes):
            layers.append(torch.nn.ReLU())
    if last_tanh:
        layers.append(torch.nn.Tanh())
    return torch.nn.Sequential(*layers)


class ConditionalVae(torch.nn.Module):
    def __init__(self, state_dim, action_dim, hidden=750):
        super().__init__()
        self.latent = 2 * action_dim
        self.encoder = mlp([state_dim + action_dim, hidden, hidden], False)
        self.encoder.append(torch.nn.ReLU())
        self.mean = torch.nn.Linear(hidden, self.latent)
        self.log_std = torch.nn.Linear(hidden, self.latent)
        self.decoder = mlp([state_dim + self.latent, hidden, hidden, action_dim], True)

    def posterior(self, states, actions):
        features = self.encoder(torch.cat([states, actions], dim=-1))
        return self.mean(features), self.log_std(features).clamp(-4.0, 15.0).exp()

    def elbo(self, states, actions, beta):
        mean, std = self.posterior(states, actions)
        z = mean + std * torch.randn_like(std)
        reconstruction = self.decoder(torch.cat([states, z], dim=-1))
        kl = 0.5 * (mean ** 2 + std ** 2 - 1.0 - 2.0 * torch.log(std)).mean()
        return ((reconstruction - actions) ** 2).mean() + beta * kl

    def log_density(self, states, actions, beta, samples):
        mean, std = self.posterior(states, actions)
        batch = states.shape[0]
        mean = mean.unsqueeze(1).expand(batch, samples, self.latent)
        std = std.unsqueeze(1).expand(batch, samples, self.latent)
        z = mean + std * torch.randn_like(std)
        repeated_states = states.unsqueeze(1).expand(batch, samples, states.shape[1])
        repeated_actions = actions.unsqueeze(1).expand(batch, samples, actions.shape[1])
        decoded = self.decoder(torch.cat([repeated_states, z], dim=-1))
        sigma = torch.full_like(decoded, math.sqrt(beta / 4.0))
        log_terms = (gaussian_log_pdf(repeated_actions, decoded, sigma).sum(-1) +
                     (-0.5 * z * z - HALF_LOG_TWO_PI).sum(-1) -
                     gaussian_log_pdf(z, mean, std).sum(-1))
        return torch.logsumexp(log_terms, dim=-1) - math.log(samples)


def timed(name, step, steps, warmup):
    for _ in range(warmup):
        step()
    durations = []
    for _ in range(steps):
        start = time.perf_counter()
        step()
        durations.append(time.perf_counter() - start)
    durations.sort()
    median = durations[len(durations) // 2]
    mean = sum(durations) / len(durations)
    print(f"{name}_steps_per_s: {1.0 / median:.3f}   (median {1000.0 * median:.3f} ms/step; "
          f"mean-based {1.0 / mean:.3f}/s; best {1000.0 * durations[0]:.3f} ms; {steps} steps)",
          flush=True)


def gemm_rate(rows, inner, columns, repeats):
    a = torch.randn(rows, inner)
    b = torch.randn(inner, columns)
    out = torch.empty(rows, columns)
    for _ in range(3):
        torch.mm(a, b, out=out)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        torch.mm(a, b, out=out)
        best = min(best, time.perf_counter() - start)
    return 2.0 * rows * inner * columns / best / 1e9


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--ade-steps", type=int, default=20)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    # flush-to-zero, as the learning core sets it: denormals otherwise slow the VAE steps
    torch.set_flush_denormal(True)
    torch.manual_seed(0)
    state_dim, action_dim, batch = 11, 3, args.batch
    print(f"torch_phases  torch {torch.__version__}  threads={torch.get_num_threads()}  "
          f"S={state_dim} A={action_dim} batch={batch} latent={2 * action_dim} hidden=750/256")

    pool_states = torch.randn(100000, state_dim)
    pool_actions = torch.tanh(torch.randn(100000, action_dim))

    def draw():
        index = torch.randint(0, pool_states.shape[0], (batch,))
        return pool_states[index], pool_actions[index]

    good, bad = ConditionalVae(state_dim, action_dim), ConditionalVae(state_dim, action_dim)
    policy = mlp([state_dim, 256, 256, action_dim], True)
    adam_good = torch.optim.Adam(good.parameters(), lr=1e-3)
    adam_bad = torch.optim.Adam(bad.parameters(), lr=1e-3)
    adam_policy = torch.optim.Adam(policy.parameters(), lr=1e-4)
    beta = 0.5

    def update(optimizer, loss):
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()

    timed("vae_train", lambda: update(adam_bad, bad.elbo(*draw(), beta)), args.steps, 5)

    def ade():
        p_sub = good.log_density(*draw(), beta, 10).exp()
        p_demo = good.log_density(*draw(), beta, 10).exp()
        update(adam_good, torch.sigmoid(p_sub).mean() - torch.sigmoid(p_demo).mean())
    timed("ade", ade, args.ade_steps, 2)

    with torch.no_grad():
        timed("is_density_eval", lambda: good.log_density(*draw(), beta, 1), args.steps * 2, 5)
        timed("is_density_eval_L10", lambda: good.log_density(*draw(), beta, 10),
              args.steps // 2, 5)

    def weighted():
        states, actions = draw()
        with torch.no_grad():
            weights = bad.log_density(states, actions, beta, 1) - good.log_density(
                states, actions, beta, 1)
        update(adam_policy, ((policy(states) - actions) ** 2).mean() * weights.mean())
    timed("policy_train", weighted, args.steps * 2, 5)

    def plain():
        states, actions = draw()
        update(adam_policy, ((policy(states) - actions) ** 2).mean())
    timed("bc_actor_update_only", plain, args.steps * 4, 5)

    print(f"gemm_gflops: 750x750x256 {gemm_rate(750, 750, 256, 30):.1f}  "
          f"750x750x2560 {gemm_rate(750, 750, 2560, 10):.1f}", flush=True)


if __name__ == "__main__":
    main()
