#!/usr/bin/env bash
# Our bond kernel against the fastest peer measured here, LAMMPS PERI (pair_style peri/pmb),
# on the same number of bonded pairs, 100 steps, 2 MPI ranks against 2 threads, in one run so
# that the ratio is measured under the same machine load.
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
(cd "$work" && mpirun -np 2 --oversubscribe lmp -in ../../bench/peri-pmb.in > lammps.log 2>&1)
# LAMMPS counts every bond once per particle: a pair counts twice.
per_particle=$(awk '/total # of bonds/ {print $NF}' "$work/lammps.log")
pairs=$((per_particle / 2))
loop=$(awk '/^Loop time of/ {print $4}' "$work/lammps.log")
steps=$(awk '/^Loop time of/ {print $9}' "$work/lammps.log")
peer=$(awk -v p="$pairs" -v s="$steps" -v t="$loop" 'BEGIN {printf "%.4g", p * s / t}')
ours_line=$(target/release/bench-kernel --sizes "$pairs" --threads 2 --steps "$steps" --json | tail -n 1)
ours=$(echo "$ours_line" | /usr/bin/python3 -c 'import json,sys; print("%.4g" % json.loads(sys.stdin.read())["bond_updates_per_second"])')
ours_bonds=$(echo "$ours_line" | /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.stdin.read())["bonds"])')
echo "LAMMPS peri/pmb: $pairs bonded pairs, $steps steps, 2 ranks: ${loop} s, $peer pair updates/s"
echo "ours (2 threads): $ours_bonds bonds, $steps steps: $ours bond updates/s"
/usr/bin/python3 -c "print('ratio ours / LAMMPS: %.2f' % ($ours / $peer))"
