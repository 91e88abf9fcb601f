#!/usr/bin/env bash
# The checks that need a GPU, in one go, in priority order, keeping partial results:
#
#   OUT=DIR [ARCH=cuda] [SCALE=full|small] [STAGES="tests bench hot khi jet3d"] tools/gpu_check.sh
#
#   tests  the GPU-marked tests (tests/device/test_gpu.py, tests/unit/test_backend.py) on every GPU arch present
#   bench  ms/step and particle-steps/s of jet2d at 1e5 and 1e6 particles, f32 and f64
#          (tools/bench.py), and the agreement with cpu after 5 steps at 1e5 (compare)
#   hot    jet2d_hot at 6e5 particles to t = 1: wall time and diagnostics
#   khi    khi2d at the paper's ~2.5e5 particles: the growth time against linear theory (0.360)
#   jet3d  jet3d at its preset gpu1m (1e6 particles) for 240 s of wall time: steps, particle-steps/s
#
# SCALE=small divides every particle count by 100 (and shortens the runs) so that the script
# can be checked end to end on a CPU Vulkan driver (ARCH=vulkan); its numbers then mean nothing.
# Every stage has its own time limit and writes under $OUT as it goes (JSON, logs), so a stage
# that runs out of time loses only itself.
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-gpu_check_out}
ARCH=${ARCH:-cuda}
SCALE=${SCALE:-full}
STAGES=${STAGES:-"tests bench hot khi jet3d"}
mkdir -p "$OUT"
export TI_SKIP_VERSION_CHECK=ON PYTHONUNBUFFERED=1
PY=${PYTHON:-python3}
t0=$(date +%s)
stage() { echo "== $1 ($(( $(date +%s) - t0 )) s)" | tee -a "$OUT/stages.log"; }
n() { if [ "$SCALE" = small ]; then echo $(( $1 / 100 )); else echo "$1"; fi; }

stage "install"
if ! $PY -c "import taichi_srsph" 2>/dev/null; then
  $PY -m pip install -q ".[test]" || echo "pip install failed" | tee -a "$OUT/stages.log"
fi
export PYTHONPATH=${PYTHONPATH:+$PYTHONPATH:}$PWD
(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv || true) > "$OUT/device.txt" 2>&1
$PY -c "from taichi_srsph import backend; print(backend.device('$ARCH'))" >> "$OUT/device.txt" 2>&1

if [[ " $STAGES " == *" tests "* ]]; then
  stage "gpu tests"
  timeout 300 $PY -m pytest -q -m gpu tests/device/test_gpu.py tests/unit/test_backend.py --junitxml "$OUT/gpu_tests.xml" \
    2>&1 | tail -40 > "$OUT/gpu_tests.log"
  tail -3 "$OUT/gpu_tests.log" | tee -a "$OUT/stages.log"
fi

if [[ " $STAGES " == *" bench "* ]]; then
  stage "bench $ARCH"
  timeout 240 $PY tools/bench.py --arch "$ARCH" --cases "jet2d:$(n 100000),jet2d:$(n 1000000)" \
    --precisions f32,f64 --steps 5 --repeat 3 --out "$OUT/bench_$ARCH.json" > "$OUT/bench_$ARCH.log" 2>&1
  tail -6 "$OUT/bench_$ARCH.log" | tee -a "$OUT/stages.log"
  stage "compare jet2d $(n 100000)"
  timeout 300 $PY -m taichi_srsph compare jet2d --archs "cpu,$ARCH" --precision f32,f64 \
    --set particles=$(n 100000) --steps 5 --no-repeat --quiet --out "$OUT/compare_jet2d" > /dev/null 2>&1
  cat "$OUT/compare_jet2d/compare.txt" 2>/dev/null | tee -a "$OUT/stages.log"
fi

if [[ " $STAGES " == *" hot "* ]]; then
  stage "jet2d_hot $(n 600000)"
  t_hot=1.0; [ "$SCALE" = small ] && t_hot=0.05
  timeout 420 $PY -m taichi_srsph scene jet2d_hot --arch "$ARCH" --set particles=$(n 600000) --t-end $t_hot \
    --set snapshots=1 --no-movie --quiet --out "$OUT/jet2d_hot" > "$OUT/jet2d_hot.log" 2>&1
  $PY tools/summarise_run.py "$OUT/jet2d_hot/summary.json" 2>&1 | tee -a "$OUT/stages.log"
fi

if [[ " $STAGES " == *" khi "* ]]; then
  stage "khi2d $(n 250000)"
  extra=(); [ "$SCALE" = small ] && extra=(--t-end 0.05)
  timeout 540 $PY -m taichi_srsph scene khi2d --arch "$ARCH" --set particles=$(n 250000) "${extra[@]}" \
    --set snapshots=1 --no-movie --quiet --out "$OUT/khi2d" > "$OUT/khi2d.log" 2>&1
  $PY tools/summarise_run.py "$OUT/khi2d/summary.json" 2>&1 | tee -a "$OUT/stages.log"
fi

if [[ " $STAGES " == *" jet3d "* ]]; then
  stage "jet3d $(n 1000000)"
  timeout 300 $PY -m taichi_srsph scene jet3d --arch "$ARCH" --set preset=gpu1m --set particles=$(n 1000000) \
    --set max_wall=240 --set snapshots=1 --no-movie --quiet --out "$OUT/jet3d" > "$OUT/jet3d.log" 2>&1
  $PY tools/summarise_run.py "$OUT/jet3d/summary.json" 2>&1 | tee -a "$OUT/stages.log"
fi

stage "done"
