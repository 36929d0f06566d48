#!/usr/bin/env python3
"""PyTorch baseline for tools/bench/train_bench.cc: double-DQN updates per second on the paper's
network (25 -> 7 x 512 -> 9), batch 256, on the CPU.

The update is the one offline/rl/q_learner.cc performs: online forward on s (with grad) and on s'
(no grad, it only picks the action), target forward on s' (no grad), gather, Huber loss (SmoothL1
with beta 1 = Huber delta 1), backward, global-norm clipping at 10, Adam (lr 5e-4, betas 0.9 /
0.999, eps 1e-8) and a hard target copy every 2000 updates.

--mode separate (default) runs s and s' as two forwards; --mode concat runs [s | s'] as one
forward with grad, as ours does, which makes autograd carry the s' half through backward too
(its gradient is zero, but the products still have twice the width), so it is slower for PyTorch.
--mode both times the two and reports each. --precision bf16 runs the forwards under
torch.autocast("cpu", dtype=torch.bfloat16), PyTorch's own mixed precision (its linear layers
then multiply in bf16 through oneDNN, with fp32 master weights and Adam), the counterpart of
train_bench's bf16 learner; --precision both times fp32 and bf16. Prints one JSON object on
stdout.

Run it with OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE unset (tools/bench/train_vs_torch.sh does), so
that OpenBLAS picks its kernels for this CPU itself.
"""
import argparse
import contextlib
import json
import os
import platform
import subprocess
import sys
import time

import torch
import torch.nn.functional as F

FEATURE_RANGES = [  # runtime/core/obs/observation.cc kFeatureSpecs: (lo, hi)
    (-20000, 20000), (-20000, 20000), (-3000, 3000), (-1000, 1000), (-1000, 1000), (-100, 100),
    (0, 20000), (-1, 1), (-1, 1), (-1, 1), (-1, 1), (0, 600), (0, 600), (-100, 100), (-100, 100),
    (0, 120), (0, 20000), (-3000, 3000), (0, 1), (0, 1), (0, 1), (0, 1), (0, 1), (0, 1), (0, 60),
]
FEATURES = len(FEATURE_RANGES)
ACTIONS = 9
HIDDEN = [512] * 7


def make_net():
    dims = [FEATURES] + HIDDEN + [ACTIONS]
    layers = []
    for i in range(len(dims) - 1):
        layers.append(torch.nn.Linear(dims[i], dims[i + 1]))
        if i + 2 < len(dims):
            layers.append(torch.nn.ReLU())
    return torch.nn.Sequential(*layers)


class Normalize(torch.nn.Module):
    """The input normalisation of FloatMlp: (clamp(x, lo, hi) - mean) / range."""

    def __init__(self):
        super().__init__()
        lo = torch.tensor([r[0] for r in FEATURE_RANGES], dtype=torch.float32)
        hi = torch.tensor([r[1] for r in FEATURE_RANGES], dtype=torch.float32)
        self.register_buffer("lo", lo)
        self.register_buffer("hi", hi)
        self.register_buffer("mean", 0.5 * (lo + hi))
        self.register_buffer("range", 0.5 * (hi - lo))

    def forward(self, x):
        return (torch.maximum(torch.minimum(x, self.hi), self.lo) - self.mean) / self.range


def random_batch(batch, gen):
    lo = torch.tensor([r[0] for r in FEATURE_RANGES], dtype=torch.float32)
    hi = torch.tensor([r[1] for r in FEATURE_RANGES], dtype=torch.float32)
    obs = lo + (hi - lo) * torch.rand(batch, FEATURES, generator=gen)
    next_obs = lo + (hi - lo) * torch.rand(batch, FEATURES, generator=gen)
    action = torch.randint(0, ACTIONS, (batch,), generator=gen)
    reward = torch.randn(batch, generator=gen)
    done = (torch.rand(batch, generator=gen) < 0.02).float()
    return obs, next_obs, action, reward, done


class Learner:
    def __init__(self, mode, foreach, precision, gamma=0.99, target_period=2000, clip=10.0):
        self.norm = Normalize()
        self.online = make_net()
        self.target = make_net()
        self.target.load_state_dict(self.online.state_dict())
        for p in self.target.parameters():
            p.requires_grad_(False)
        self.opt = torch.optim.Adam(self.online.parameters(), lr=5e-4, betas=(0.9, 0.999),
                                    eps=1e-8, foreach=foreach)
        self.mode = mode
        self.precision = precision
        self.gamma = gamma
        self.target_period = target_period
        self.clip = clip
        self.updates = 0

    def autocast(self):
        if self.precision == "bf16":
            return torch.autocast(device_type="cpu", dtype=torch.bfloat16)
        return contextlib.nullcontext()

    def update(self, obs, next_obs, action, reward, done):
        with self.autocast():
            q, q_next = self.values(obs, next_obs)
        y = reward + self.gamma * (1.0 - done) * q_next.float()
        q_sa = q.float().gather(1, action.unsqueeze(1)).squeeze(1)
        loss = F.smooth_l1_loss(q_sa, y, beta=1.0)
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.online.parameters(), self.clip)
        self.opt.step()
        self.updates += 1
        if self.updates % self.target_period == 0:
            self.target.load_state_dict(self.online.state_dict())
        return loss

    def values(self, obs, next_obs):
        """Q(s, .) with grad, and the double-DQN value of s' (no grad)."""
        b = obs.shape[0]
        if self.mode == "concat":
            q_both = self.online(self.norm(torch.cat([obs, next_obs], 0)))
            q = q_both[:b]
            best = q_both[b:].detach().argmax(1, keepdim=True)
        else:
            q = self.online(self.norm(obs))
            with torch.no_grad():
                best = self.online(self.norm(next_obs)).argmax(1, keepdim=True)
        with torch.no_grad():
            q_next = self.target(self.norm(next_obs)).gather(1, best).squeeze(1)
        return q, q_next


def time_mode(mode, foreach, precision, batch, warmup, updates, repetitions, seed):
    torch.manual_seed(seed)
    gen = torch.Generator().manual_seed(seed)
    learner = Learner(mode, foreach, precision)
    data = random_batch(batch, gen)
    for _ in range(warmup):
        learner.update(*data)
    rates = []
    for _ in range(repetitions):
        start = time.perf_counter()
        for _ in range(updates):
            loss = learner.update(*data)
        loss.item()  # the CPU backend is synchronous; this only keeps the result alive
        rates.append(updates / (time.perf_counter() - start))
    rates.sort()
    return {"mode": mode, "adam_foreach": foreach, "precision": precision, "updates": updates,
            "repetitions": repetitions, "updates_per_s": rates,
            "median_updates_per_s": rates[len(rates) // 2]}


def mapped_libraries():
    libs = set()
    with open("/proc/self/maps") as maps:
        for line in maps:
            fields = line.split()
            name = os.path.basename(fields[-1]) if len(fields) >= 6 else ""
            if any(k in name for k in ("blas", "lapack", "mkl", "omp", "torch_cpu")):
                libs.add(os.path.realpath(fields[-1]))
    return sorted(libs)


def blas_info():
    """Which BLAS the process actually maps (libtorch links libblas.so.3, a Debian alternative)."""
    info = {}
    libs = mapped_libraries()
    info["mapped_libraries"] = libs
    try:
        info["libblas_alternative"] = subprocess.run(
            ["update-alternatives", "--display", "libblas.so.3-x86_64-linux-gnu"],
            capture_output=True, text=True, check=False).stdout.strip().splitlines()
    except OSError as e:
        info["libblas_alternative"] = str(e)
    for var in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                "OMP_WAIT_POLICY", "GOMP_SPINCOUNT"):
        info[var] = os.environ.get(var)
    try:
        import ctypes
        for path in libs:
            if "openblas" in path:
                lib = ctypes.CDLL(path)
                lib.openblas_get_config.restype = ctypes.c_char_p
                lib.openblas_get_corename.restype = ctypes.c_char_p
                info["openblas_config"] = lib.openblas_get_config().decode()
                info["openblas_corename"] = lib.openblas_get_corename().decode()
                info["openblas_num_threads"] = lib.openblas_get_num_threads()
                break
    except (OSError, AttributeError) as e:
        info["openblas_query_error"] = str(e)
    return info


def openblas_library():
    for path in mapped_libraries():
        if "openblas" in os.path.basename(path):
            return path
    return None


def set_openblas_threads(threads):
    """torch.set_num_threads sizes ATen's OpenMP pool only; OpenBLAS (pthread build) keeps its own
    pool of one thread per core, which would make a 1-thread run use 2 and a 2-thread run 3."""
    path = openblas_library()
    if path is None:
        return False
    import ctypes
    ctypes.CDLL(path).openblas_set_num_threads(threads)
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--updates", type=int, default=100)
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--mode", choices=["separate", "concat", "both"], default="both")
    parser.add_argument("--adam-foreach", choices=["on", "off", "both"], default="both")
    parser.add_argument("--precision", choices=["fp32", "bf16", "both"], default="fp32")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    torch.set_num_threads(args.threads)
    openblas_threads_set = set_openblas_threads(args.threads)
    modes = ["separate", "concat"] if args.mode == "both" else [args.mode]
    foreach = {"on": [True], "off": [False], "both": [False, True]}[args.adam_foreach]
    precisions = ["fp32", "bf16"] if args.precision == "both" else [args.precision]
    results = [time_mode(m, f, p, args.batch, args.warmup, args.updates, args.repetitions,
                         args.seed)
               for p in precisions for m in modes for f in foreach]
    best = max(results, key=lambda r: r["median_updates_per_s"])
    report = {
        "framework": "pytorch",
        "torch_version": torch.__version__,
        "python": sys.version.split()[0],
        "machine": platform.processor() or platform.machine(),
        "threads": torch.get_num_threads(),
        "openblas_threads_set": openblas_threads_set,
        "batch": args.batch,
        "network": [FEATURES] + HIDDEN + [ACTIONS],
        "results": results,
        "best": best,
        "torch_config": torch.__config__.show(),
        "parallel_info": torch.__config__.parallel_info(),
        "blas": blas_info(),
    }
    json.dump(report, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
