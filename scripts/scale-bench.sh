#!/usr/bin/env bash
# The memory and time of `targets --json`, `measure --all --limit N` and `snapshot` on a session of
# N targets with unique names (default 1e6), one station, ranges 50 m .. 5 km:
#   bash scripts/scale-bench.sh [N] [DIR] [TNAV]
# Makes DIR/scale-N.csv and DIR/scale-N.gpkg once (the import of 1e6 rows takes minutes), then runs
# each command under /usr/bin/time -v and prints its wall time, CPU time and maximum resident set.
set -euo pipefail
n="${1:-1000000}"
dir="${2:-build/scale}"
tnav="${3:-build/release/app/tnav}"
mkdir -p "$dir"
csv="$dir/scale-$n.csv"
gpkg="$dir/scale-$n.gpkg"
if [[ ! -f "$gpkg" ]]; then
  /usr/bin/python3 - "$n" "$csv" <<'PY'
import datetime, random, sys
n, out = int(sys.argv[1]), sys.argv[2]
rng = random.Random(7)
t0 = datetime.datetime(2026, 12, 14, 9, 0, 0)
with open(out, "w") as f:
    f.write("time,kind,name,lat,lon,h,heading,pitch,roll,range\n")
    f.write("2026-12-14T08:59:00.000Z,reference,R1,45.01234744,126.02345887,186.494,10.1976,0.7064,0.34,400.622\n")
    f.write("2026-12-14T08:59:04.000Z,reference,R2,45.01234742,126.02345946,186.497,100.2103,-0.1905,0.35,350.528\n")
    for i in range(n):
        t = t0 + datetime.timedelta(milliseconds=100 * i)
        ts = t.strftime("%Y-%m-%dT%H:%M:%S.") + "%03dZ" % (t.microsecond // 1000)
        r = 50 + rng.random() ** 2 * 4950
        f.write(f"{ts},target,T{i:07d},45.01234744,126.02345887,186.494,{rng.uniform(0, 360):.4f},"
                f"{rng.uniform(-3, 5):.4f},0.30,{r:.3f}\n")
PY
  "$tnav" new "$gpkg.part" > /dev/null
  "$tnav" import "$gpkg.part" "$csv" --session s1 > /dev/null
  mv "$gpkg.part" "$gpkg"
fi
measure() {
  local name="$1"
  shift
  /usr/bin/time -f "%e s wall, %U s user, %S s system, %M KB max RSS, exit %x" -o "$dir/time.txt" "$@" > /dev/null || true
  echo "$name: $(cat "$dir/time.txt" | tail -1)"
}
measure "targets --json" "$tnav" targets "$gpkg" --json
measure "measure --all --limit 1000000 --json" "$tnav" measure "$gpkg" --all --limit 1000000 --json
measure "measure --all (refused)" "$tnav" measure "$gpkg" --all --json
measure "snapshot" "$tnav" snapshot "$gpkg" -o "$dir/scale-$n.png"
