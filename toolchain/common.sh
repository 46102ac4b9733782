# Shared settings of the toolchain scripts (sourced, not run).
# Everything built lands under $SCALEDEM_CACHE, outside the work tree, keyed by version and options.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
SCALEDEM_CACHE=${SCALEDEM_CACHE:-$HOME/.cache/scaledem}
SRC_DIR=$SCALEDEM_CACHE/src
mkdir -p "$SRC_DIR" "$SCALEDEM_CACHE/logs"

YADE_VERSION=2025.2.0
YADE_DEB_VERSION=2025.2.0-1
YADE_TARBALL=yade_${YADE_VERSION}.orig.tar.bz2
FOAM_DEB_VERSION=1912.200626-1

# YADE features: only what the scenes need (MPI for FoamCoupling, OpenMP for threads).
YADE_CMAKE_OPTS="-DDISABLE_ALL=ON -DENABLE_MPI=ON -DENABLE_OPENMP=ON -DENABLE_LOGGER=OFF \
-DDISABLE_PKGS=polyhedra,image -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=24"
# Key: version, options, compiler and OS release; a new machine kind gets a new folder.
_key_src="$YADE_VERSION $YADE_CMAKE_OPTS $(gcc -dumpfullversion 2>/dev/null) $(. /etc/os-release; echo "$VERSION_ID")"
YADE_KEY=$(printf '%s' "$_key_src" | sha256sum | cut -c1-12)
YADE_ROOT=$SCALEDEM_CACHE/yade-$YADE_VERSION-$YADE_KEY
YADE_BUILD=$YADE_ROOT/build
YADE_PREFIX=$YADE_ROOT/install
YADE_LIBDIR=$YADE_PREFIX/lib/x86_64-linux-gnu/yade-$YADE_VERSION
YADE_BIN=$YADE_PREFIX/bin/yade-$YADE_VERSION

FOAM_SRC=$SRC_DIR/openfoam-1912.200626
FOAM_ROOT=$SCALEDEM_CACHE/openfoam-$FOAM_DEB_VERSION

# Clean environment for builds: no pyenv shims (YADE must see Debian's python3).
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
export CCACHE_DIR=$SCALEDEM_CACHE/ccache
export CCACHE_MAXSIZE=5G

log() { echo "[setup] $*" >&2; }
die() { echo "[setup] ERROR: $*" >&2; exit 1; }

# run_logged NAME LOGFILE CMD...: runs CMD with output to LOGFILE; on failure names both.
run_logged() {
  local what=$1 logf=$2; shift 2
  if ! "$@" >"$logf" 2>&1; then
    tail -n 30 "$logf" >&2
    die "$what failed; full log: $logf"
  fi
}

# files_hash FILES...: short hash of the names and contents of the files that exist.
files_hash() {
  local f
  for f in "$@"; do if [ -f "$f" ]; then basename "$f"; cat "$f"; fi; done | sha256sum | cut -c1-12
}

# solver_bin NAME: path of our OpenFOAM solver coupling/NAME built from this checkout's sources.
solver_hash() { files_hash $(find "$REPO/coupling/$1" -type f ! -path '*/Make/linux64*' | sort); }
solver_bin() { echo "$FOAM_ROOT/bin-$1-$(solver_hash "$1")/$1"; }

# src_sha256 PACKAGE VERSION FILE: SHA-256 of FILE in the signed source index for PACKAGE=VERSION.
src_sha256() {
  apt-cache showsrc "$1" 2>/dev/null | awk -v v="$2" -v f="$3" '
    /^Package:/ {inv=0} /^Version:/ {inv=($2==v)}
    /^Checksums-Sha256:/ {c=1; next} /^[^ ]/ {c=0} inv && c && $3==f {print $1; exit}'
}
