#!/usr/bin/env bash
# bench-kernel of this tree against bench-kernel of an earlier commit REF, alternately, on the
# same plate (same size, threads, steps), so that a speed-up is a ratio measured on one machine
# under the same load, not two absolute rates from two machines or two days. REF's binary is
# built in a worktree of its own under build/bench-against/ (its own target directory, so this
# tree's build is untouched); cargo reads this tree's .cargo/config.toml from there too (it looks
# in every parent directory), so both binaries are built for this processor and the ratio is
# the code's alone. Prints each pair's rates and ratio, then the median and range of the
# ratios and the ratio of the best runs.
#
#     scripts/bench_kernel_against.sh REF [SIZE=1e6] [THREADS=2] [STEPS=500] [PAIRS=6]
set -euo pipefail
cd "$(dirname "$0")/.."
ref=${1:?usage: scripts/bench_kernel_against.sh REF (a commit, tag or branch)}
size=${SIZE:-1e6} threads=${THREADS:-2} steps=${STEPS:-500} pairs=${PAIRS:-6}
sha=$(git rev-parse --verify --quiet "$ref^{commit}") || { echo "bench-kernel-against: no commit '$ref'" >&2; exit 2; }
work=build/bench-against
tree="$work/tree-$sha"
mkdir -p "$work"
[ -d "$tree" ] || git worktree add --detach --force "$tree" "$sha" > /dev/null
(cd "$tree" && CARGO_TARGET_DIR="$PWD/../target-$sha" cargo build --release --quiet --bin bench-kernel)
old="$work/target-$sha/release/bench-kernel"
# This tree's binary as make's rule builds it (`make bench-kernel-against` has it built first).
new=target/release/bench-kernel
[ -x "$new" ] || { echo "bench-kernel-against: $new is missing: run make bench-kernel-against" >&2; exit 2; }
rate() { "$1" --child "$size" "$threads" "$steps" 20 8 | tail -n 1 |
  /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.stdin.read())["bond_updates_per_second"])'; }
rows=""
for k in $(seq "$pairs"); do
  a=$(rate "$old") b=$(rate "$new")
  printf 'pair %d: %s %.3e, this tree %.3e, ratio %.2f\n' "$k" "${sha:0:7}" "$a" "$b" "$(awk -v a="$a" -v b="$b" 'BEGIN {print b / a}')"
  rows="$rows$a $b"$'\n'
done
printf '%s' "$rows" | /usr/bin/python3 -c '
import sys
p = [tuple(map(float, l.split())) for l in sys.stdin if l.strip()]
r = sorted(b / a for a, b in p)
med = 0.5 * (r[(len(r) - 1) // 2] + r[len(r) // 2])
print(f"this tree / {sys.argv[1][:7]} at {sys.argv[2]} bonds, {sys.argv[3]} threads: pairs median {med:.2f} "
      f"({r[0]:.2f}-{r[-1]:.2f}); best runs {max(b for a, b in p):.3e} / {max(a for a, b in p):.3e} = "
      f"{max(b for a, b in p) / max(a for a, b in p):.2f}")' "$sha" "$size" "$threads"
