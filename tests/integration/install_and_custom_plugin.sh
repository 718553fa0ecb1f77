#!/usr/bin/env bash
# Installs fusegraph into a temporary prefix, builds examples/custom_plugin against the installed
# package only, runs a pipeline that uses it through the installed CLI, and checks the values
# against the closed form of the complementary filter on a constant tilt.
set -euo pipefail
build_dir=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$source_dir/examples/custom_plugin" -B "$work/example" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/example" -j2 > "$work/build.log"

# Constant tilt roll = 0.3, pitch = -0.2 rad, no rotation: f = g·[−sinθ2, sinθ1 cosθ2, cosθ1 cosθ2].
python3 - "$work/in.csv" <<'PY'
import math, sys
r, p, g = 0.3, -0.2, 9.81
f = (-g*math.sin(p), g*math.sin(r)*math.cos(p), g*math.cos(r)*math.cos(p))
with open(sys.argv[1], "w") as out:
    out.write("t,gx,gy,gz,ax,ay,az\n")
    for k in range(50):
        out.write(f"{k*0.01},0,0,0,{f[0]!r},{f[1]!r},{f[2]!r}\n")
PY
cat > "$work/pipeline.yaml" <<'YAML'
nodes:
  imu:
    type: csv_source
    params:
      path: in.csv
      outputs:
        gyro: {type: vector3, columns: [gx, gy, gz]}
        accel: {type: vector3, columns: [ax, ay, az]}
  cf: {type: complementary_filter, params: {alpha: 0.1}}
  out: {type: csv_sink, params: {path: out.csv, inputs: [euler]}}
connections:
  - imu.gyro -> cf.gyro
  - imu.accel -> cf.accel
  - cf.euler -> out.euler
YAML
FUSEGRAPH_PLUGIN_PATH="$work/example" "$work/prefix/bin/fusegraph" plugins complementary_filter \
  | grep -q "alpha"
FUSEGRAPH_PLUGIN_PATH="$work/example" "$work/prefix/bin/fusegraph" run -q "$work/pipeline.yaml"

# θ_k = θ_a (1 − (1 − α)^(k+1)) for θ_-1 = 0 and ω = 0.
python3 - "$work/out.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 50, len(rows)
worst = 0.0
for k, row in enumerate(rows):
    factor = 1 - 0.9 ** (k + 1)
    for name, truth in (("euler.roll", 0.3), ("euler.pitch", -0.2)):
        worst = max(worst, abs(float(row[name]) - truth * factor))
assert worst < 1e-12, worst
print(f"custom plugin output matches the closed form (max error {worst:.1e})")
PY
