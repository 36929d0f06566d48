# Benchmarks (host only; see docs/performance.md for how to run them and read the results).
add_executable(mlp_bench mlp_bench.cc)
acas_project_target(mlp_bench)
# -march=native gives the Eigen float32 baseline AVX-512 and FMA (and lets it contract a*b+c), so
# the int8 kernels are compared with the strongest float code this machine runs. This is not
# flight code: the kernels themselves keep their own per-file flags inside acas_mlp.
target_compile_options(mlp_bench PRIVATE -march=native -ffp-contract=fast)
target_link_libraries(mlp_bench PRIVATE acas_random_network acas_mlp Eigen3::Eigen
                      benchmark::benchmark)

# Training throughput of the double-DQN learner (offline/rl); tools/bench/train_vs_torch.sh runs it
# beside the PyTorch baseline. acas_rl is built with -march=native already (acas_project_target).
add_executable(train_bench train_bench.cc)
acas_project_target(train_bench)
target_link_libraries(train_bench PRIVATE acas_rl benchmark::benchmark)

# Evaluation throughput: an encounter set flown through the int8 engine, the float network and the
# unequipped baseline (offline::fly_encounters).
add_executable(eval_bench eval_bench.cc)
acas_project_target(eval_bench)
target_link_libraries(eval_bench PRIVATE acas_rl acas_eval benchmark::benchmark)

# The reward-tuning optimizer on Branin and Hartmann-3 against random search and the Latin
# hypercube alone (median simple regret; a plain program, not Google Benchmark).
add_executable(tune_bench tune_bench.cc)
acas_project_target(tune_bench)
target_link_libraries(tune_bench PRIVATE acas_tune)

# Flight cycle time: sync-mode cycles of the real flight loop with 32 intruders on the paper's
# network over the Unix transport, times read back from the STATUS frames (docs/performance.md,
# "Flight cycle time"; a plain program).
add_executable(fc_cycle_bench fc_cycle_bench.cc)
acas_project_target(fc_cycle_bench)
target_link_libraries(fc_cycle_bench PRIVATE acas_loop_driver acas_export acas_random_network)
