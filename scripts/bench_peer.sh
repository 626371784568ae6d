#!/usr/bin/env bash
# Our bond kernel and our whole solve-dynamic stage against the fastest peer measured here, LAMMPS
# PERI (pair_style peri/pmb), on the same number of bonded pairs, STEPS steps (default 1000), 2 MPI
# ranks against 2 threads, in one run so that the ratios are measured under the same machine load.
# The stage runs bench-stage's generated impact (a flyer on a blocky target: breakage and contact)
# at the same bond count; LAMMPS's block breaks no bond and has no contact. LAMMPS and our kernel
# run REPEAT times (default 3) alternately, the stage as bench-stage runs it (REPEAT times,
# alternating with the kernel), and each reports its best run: other processes only ever slow a
# run down.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! dpkg-query -W -f='${Status}' lammps 2>/dev/null | grep -q 'install ok installed'; then
  echo "bench-peer: installing Debian's lammps"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq lammps >/dev/null
fi
work=build/bench-peer
mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
steps=${STEPS:-1000}
repeat=${REPEAT:-3}
peer=0 ours=0 loop=""
for _ in $(seq "$repeat"); do
  (cd "$work" && mpirun -np 2 --oversubscribe lmp -var steps "$steps" -in ../../bench/peri-pmb.in > lammps.log 2>&1)
  # LAMMPS counts every bond once per particle: a pair counts twice.
  per_particle=$(awk '/total # of bonds/ {print $NF}' "$work/lammps.log")
  pairs=$((per_particle / 2))
  t=$(awk '/^Loop time of/ {print $4}' "$work/lammps.log")
  rate=$(awk -v p="$pairs" -v s="$steps" -v t="$t" 'BEGIN {printf "%.4g", p * s / t}')
  if awk -v a="$rate" -v b="$peer" 'BEGIN {exit !(a > b)}'; then peer=$rate loop=$t; fi
  ours_line=$(target/release/bench-kernel --sizes "$pairs" --threads 2 --steps "$steps" --repeat 1 --json | tail -n 1)
  rate=$(echo "$ours_line" | /usr/bin/python3 -c 'import json,sys; print("%.4g" % json.loads(sys.stdin.read())["bond_updates_per_second"])')
  ours_bonds=$(echo "$ours_line" | /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.stdin.read())["bonds"])')
  if awk -v a="$rate" -v b="$ours" 'BEGIN {exit !(a > b)}'; then ours=$rate; fi
done
echo "LAMMPS peri/pmb: $pairs bonded pairs, $steps steps, 2 ranks: ${loop} s, $peer pair updates/s (best of $repeat)"
echo "ours, kernel (2 threads): $ours_bonds bonds, $steps steps: $ours bond updates/s (best of $repeat)"
SIZES="$pairs" STEPS="$steps" REPEAT="$repeat" TUNNEL=0 ROWS_JSON="$work/stage.json" /usr/bin/python3 scripts/bench_stage.py > "$work/stage.log"
stage=$(/usr/bin/python3 -c 'import json,sys; print("%.4g" % json.load(open(sys.argv[1]))[0]["stage_bond_updates_per_second"])' "$work/stage.json")
stage_desc=$(/usr/bin/python3 -c 'import json,sys; r = json.load(open(sys.argv[1]))[0]; print("%d bonds, %d steps" % (r["bonds"], r["steps"]))' "$work/stage.json")
echo "ours, solve-dynamic stage (2 threads; flyer, breakage, contact): $stage_desc: $stage bond updates/s"
/usr/bin/python3 -c "print('ratio ours / LAMMPS: kernel %.2f, stage %.2f' % ($ours / $peer, $stage / $peer))"
