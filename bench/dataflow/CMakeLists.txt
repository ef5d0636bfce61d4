# End-to-end latency observation -> S_comb is the product command `divnav bench latency`
# (stages/cli/bench_latency.hpp); w1_latency.sh runs it on the W1 payloads of docs/benchmarks.md.
