#!/usr/bin/env bash
# Install, idempotently, the system packages the chain needs (DEPENDENCIES.md): CGAL and its
# libraries for the bridge, gmsh for meshing, Debian's meshio (read by /usr/bin/python3) for the
# VTU bridge and as a third-party reader in the tests, and a font for the pictures.
set -euo pipefail
packages=(libcgal-dev libgmp-dev libmpfr-dev gmsh libgmsh-dev python3-meshio meshio-tools fonts-dejavu-core g++ make time)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "make deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq "${missing[@]}" >/dev/null
/usr/bin/python3 -c 'import meshio' || { echo "make deps: meshio did not install" >&2; exit 1; }
command -v gmsh >/dev/null || { echo "make deps: gmsh did not install" >&2; exit 1; }
