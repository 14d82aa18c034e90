# yaml-language-server: $schema=../../docs/batch.schema.json
# The paper's scenarios and the benchmark problems with 5 seeds, each bundle simulated
# without and with a 1 cm perturbation:  tasp batch examples/batch/shipped.yaml -o out/shipped
tasp: 1
name: shipped problems
problems:
  - ../../problems/spot_*.yaml
  - ../../problems/bimanual_peanut_butter.yaml
  - ../../problems/bench/*.yaml
seeds: 0-4
plan:
  time_limit: 120
simulate:
  perturb: [0.0, 0.01]
limits:
  timeout: 300
