"""ONNX in and out against the real libraries (Debian's python3-torch and python3-onnx).

  onnx_roundtrip_test.py ACAS FMLP_EVAL REPO_ROOT

1. A small MLP with Sub/Div input normalization, a Gemm layer, a MatMul+Add layer and Flatten,
   trained briefly, exported by torch.onnx.export: `acas import-onnx` reads it, and our
   evaluator (offline/model's FloatMlp, through fmlp_eval) gives PyTorch's outputs within 1e-5
   relative on random inputs. A model with an operator we refuse (Sigmoid) fails naming the
   node and writes nothing.
2. `acas export-onnx` of the shipped policy, with and without --physical-inputs: the onnx
   checker accepts it, and an independent NumPy evaluation of the graph gives our evaluator's
   outputs within 1e-5 relative.
3. `acas export-nnet` then `acas import-nnet` gives back the same network: bit-identical outputs.

Relative error is |ours - reference| over that output's largest magnitude on the inputs: an
output near zero has no meaningful relative error of its own, and two float32 evaluations that
sum in different orders differ by about 1e-5 of a row's own largest output on rows where all
outputs are small (each is that far from the float64 value there). Needs /usr/bin/python3 with numpy, onnx,
torch (tools/setup.sh installs them).
"""
import os
import subprocess
import sys
import tempfile

import numpy as np
import onnx
import onnx.checker
import onnx.numpy_helper
import torch

TOLERANCE = 1e-5


def run(*args, expect_fail=False):
    result = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if expect_fail:
        assert result.returncode != 0, f"{args} succeeded, expected a refusal"
        return result.stderr
    assert result.returncode == 0, f"{args} failed:\n{result.stdout}{result.stderr}"
    return result.stdout


def write_rows(path, rows):
    np.savetxt(path, rows.astype(np.float32), delimiter=",", fmt="%.9g")


def our_outputs(fmlp_eval, model, rows_csv, normalized=False):
    out = run(fmlp_eval, model, rows_csv, *(["--normalized"] if normalized else []))
    return np.loadtxt(out.splitlines(), delimiter=",", dtype=np.float64, ndmin=2)


def relative_error(ours, reference):
    scale = np.maximum(np.abs(reference).max(axis=0, keepdims=True), 1e-30)
    return float((np.abs(ours - reference) / scale).max())


def check(name, ours, reference):
    error = relative_error(ours, reference)
    print(f"{name}: {reference.shape[0]} rows, max relative error {error:.3g}, "
          f"max absolute error {np.abs(ours - reference).max():.3g}")
    assert error <= TOLERANCE, f"{name}: relative error {error} above {TOLERANCE}"


class TorchPolicy(torch.nn.Module):
    """Physical inputs -> Sub/Div -> Flatten -> Gemm, Relu -> MatMul+Add, Relu -> Gemm."""

    def __init__(self, mean, std):
        super().__init__()
        self.register_buffer("mean", torch.tensor(mean))
        self.register_buffer("std", torch.tensor(std))
        self.flatten = torch.nn.Flatten()
        self.first = torch.nn.Linear(5, 24)
        self.w = torch.nn.Parameter(torch.randn(24, 24) * 0.2)  # x @ w + b: MatMul, Add
        self.b = torch.nn.Parameter(torch.randn(24) * 0.1)
        self.last = torch.nn.Linear(24, 9)
        self.activation = torch.nn.ReLU()

    def forward(self, x):
        h = self.activation(self.first(self.flatten((x - self.mean) / self.std)))
        return self.last(self.activation(h @ self.w + self.b))


def torch_import(acas, fmlp_eval, work):
    torch.manual_seed(0)
    mean = np.array([8000.0, 0.0, 0.0, 600.0, 600.0], dtype=np.float32)
    std = np.array([4000.0, 1.8, 1.8, 250.0, 250.0], dtype=np.float32)
    net = TorchPolicy(mean, std)
    inputs = torch.tensor(mean + std * np.random.default_rng(1).standard_normal((512, 5),
                                                                                dtype=np.float32))
    target = torch.sin(inputs[:, :1] / 3000.0) * torch.arange(9.0)  # something to fit
    optimizer = torch.optim.Adam(net.parameters(), lr=1e-2)
    for _ in range(150):
        optimizer.zero_grad()
        loss = torch.nn.functional.mse_loss(net(inputs), target)
        loss.backward()
        optimizer.step()
    net.eval()
    torch_onnx = os.path.join(work, "torch.onnx")
    torch.onnx.export(net, inputs[:2], torch_onnx, input_names=["x"], output_names=["q"],
                      dynamic_axes={"x": {0: "batch"}, "q": {0: "batch"}})
    ops = sorted({n.op_type for n in onnx.load(torch_onnx).graph.node})
    print(f"torch.onnx.export {torch.__version__}: final loss {loss.item():.4f}, ops {ops}")
    assert {"Sub", "Div", "Flatten", "Gemm", "MatMul", "Add", "Relu"} <= set(ops), ops

    fmlp = os.path.join(work, "torch.fmlp")
    print(run(acas, "import-onnx", torch_onnx, "--advisory", "argmax", "-o", fmlp).strip())
    rows = mean + std * np.random.default_rng(2).uniform(-3, 3, (1000, 5)).astype(np.float32)
    rows_csv = os.path.join(work, "torch_rows.csv")
    write_rows(rows_csv, rows)
    with torch.no_grad():
        reference = net(torch.tensor(rows, dtype=torch.float32)).double().numpy()
    check("import-onnx vs PyTorch", our_outputs(fmlp_eval, fmlp, rows_csv), reference)

    refused = torch.nn.Sequential(torch.nn.Linear(5, 4), torch.nn.Sigmoid(), torch.nn.Linear(4, 2))
    refused_onnx = os.path.join(work, "sigmoid.onnx")
    torch.onnx.export(refused, inputs[:2], refused_onnx)
    refused_fmlp = os.path.join(work, "sigmoid.fmlp")
    error = run(acas, "import-onnx", refused_onnx, "--advisory", "argmax", "-o", refused_fmlp,
                expect_fail=True)
    print(f"refused: {error.strip()}")
    assert "(Sigmoid) is not supported" in error and "/Sigmoid" in error, error
    assert len(error.strip().splitlines()) == 1, error
    assert not os.path.exists(refused_fmlp)
    garbage = os.path.join(work, "garbage.onnx")
    with open(garbage, "wb") as f:
        f.write(bytes(np.random.default_rng(3).integers(0, 256, 3000, dtype=np.uint8)))
    error = run(acas, "import-onnx", garbage, "--advisory", "argmax", "-o", refused_fmlp,
                expect_fail=True)
    print(f"refused: {error.strip()}")
    assert "garbage.onnx" in error and len(error.strip().splitlines()) == 1, error
    assert not os.path.exists(refused_fmlp)


def numpy_evaluate(model, x):
    """A plain interpreter of the graph, independent of ours: numpy, float32."""
    values = {t.name: onnx.numpy_helper.to_array(t) for t in model.graph.initializer}
    values[model.graph.input[0].name] = x.astype(np.float32)
    for node in model.graph.node:
        args = [values[name] for name in node.input]
        attributes = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
        if node.op_type == "Gemm":
            a, b = args[0], args[1]
            if attributes.get("transA", 0):
                a = a.T
            if attributes.get("transB", 0):
                b = b.T
            out = attributes.get("alpha", 1.0) * (a @ b)
            if len(args) > 2:
                out = out + attributes.get("beta", 1.0) * args[2]
        elif node.op_type == "Relu":
            out = np.maximum(args[0], 0)
        elif node.op_type == "Sub":
            out = args[0] - args[1]
        elif node.op_type == "Div":
            out = args[0] / args[1]
        else:
            raise AssertionError(f"our export has an unexpected node {node.op_type}")
        values[node.output[0]] = out.astype(np.float32)
    return values[model.graph.output[0].name].astype(np.float64)


def nnet_bounds(nnet_path, inputs):
    lines = [l for l in open(nnet_path) if not l.startswith("//")]
    parse = lambda line: np.array([float(v) for v in line.strip().rstrip(",").split(",")])
    lo, hi, mean, ranges = (parse(lines[i]) for i in range(3, 7))
    return lo, hi, mean[:inputs], ranges[:inputs]


def export_onnx_and_nnet(acas, fmlp_eval, repo, work):
    policy = os.path.join(repo, "models", "reference.fmlp")
    nnet = os.path.join(work, "reference.nnet")
    print(run(acas, "export-nnet", policy, "-o", nnet).strip())
    plain = os.path.join(work, "reference.onnx")
    physical = os.path.join(work, "reference_physical.onnx")
    print(run(acas, "export-onnx", policy, "-o", plain).strip())
    print(run(acas, "export-onnx", policy, "--physical-inputs", "-o", physical).strip())
    models = {path: onnx.load(path) for path in (plain, physical)}
    for model in models.values():
        onnx.checker.check_model(model, full_check=True)
    width = models[plain].graph.input[0].type.tensor_type.shape.dim[1].dim_value
    lo, hi, mean, ranges = nnet_bounds(nnet, width)
    rng = np.random.default_rng(4)
    physical_rows = rng.uniform(lo, hi, (1000, width)).astype(np.float32)
    normalized_rows = ((physical_rows - mean) / ranges).astype(np.float32)
    for path, rows, normalized in ((plain, normalized_rows, True),
                                   (physical, physical_rows, False)):
        rows_csv = path + ".csv"
        write_rows(rows_csv, rows)
        ours = our_outputs(fmlp_eval, policy, rows_csv, normalized)
        check(f"export-onnx{'' if normalized else ' --physical-inputs'}: NumPy vs ours",
              ours, numpy_evaluate(models[path], rows))

    back = os.path.join(work, "reference_back.fmlp")
    print(run(acas, "import-nnet", nnet, "-o", back).strip())
    rows_csv = physical + ".csv"
    original, reread = (our_outputs(fmlp_eval, m, rows_csv) for m in (policy, back))
    assert np.array_equal(original, reread), "export-nnet then import-nnet changed the network"
    print(f"export-nnet -> import-nnet: {original.shape[0]} rows, outputs bit-identical")


def main():
    acas, fmlp_eval, repo = sys.argv[1:4]
    with tempfile.TemporaryDirectory() as work:
        torch_import(acas, fmlp_eval, work)
        export_onnx_and_nnet(acas, fmlp_eval, repo, work)
    print("onnx_roundtrip_test: passed")


if __name__ == "__main__":
    main()
