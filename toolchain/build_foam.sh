#!/usr/bin/env bash
# Builds our OpenFOAM solver(s) from coupling/ with wmake. Debian ships OpenFOAM v1912 binaries
# and libraries but neither headers nor wmake, so we take both from its source package.
. "$(dirname "$0")/common.sh"

tarball=$SRC_DIR/openfoam_1912.200626.orig.tar.bz2
tree=$FOAM_ROOT/OpenFOAM-v1912
stamp=$FOAM_ROOT/.tree-ready
if [ ! -f "$stamp" ]; then
  want_sha=$(src_sha256 openfoam "$FOAM_DEB_VERSION" "$(basename "$tarball")")
  [ -n "$want_sha" ] || die "openfoam $FOAM_DEB_VERSION: no SHA-256 in 'apt-cache showsrc openfoam' (deb-src for bookworm missing? see toolchain/apt_sources.sh)"
  if [ ! -f "$tarball" ] || [ "$(sha256sum < "$tarball" | cut -d' ' -f1)" != "$want_sha" ]; then
    log "downloading openfoam $FOAM_DEB_VERSION source"
    rm -f "$tarball"
    (cd "$SRC_DIR" && apt-get source --download-only "openfoam=$FOAM_DEB_VERSION" >"$SCALEDEM_CACHE/logs/foam-download.log" 2>&1) \
      || die "download of openfoam $FOAM_DEB_VERSION failed; log: $SCALEDEM_CACHE/logs/foam-download.log"
    got=$(sha256sum < "$tarball" | cut -d' ' -f1)
    [ "$got" = "$want_sha" ] || { rm -f "$tarball"; die "openfoam $FOAM_DEB_VERSION: SHA-256 mismatch (got $got, index says $want_sha)"; }
  fi
  rm -rf "$tree" "$tree.tmp"; mkdir -p "$tree.tmp"
  log "unpacking openfoam $FOAM_DEB_VERSION headers and wmake"
  # only wmake, etc and the library sources are needed (headers); skip tutorials and applications
  tar xjf "$tarball" -C "$tree.tmp" --strip-components=1 --wildcards '*/wmake' '*/etc' '*/src' '*/META-INFO' \
    || die "unpacking $tarball failed"
  mv "$tree.tmp" "$tree"
  touch "$stamp"
fi

. "$REPO/toolchain/foam_env.sh" build
if [ ! -f "$FOAM_ROOT/.wmake-ready" ]; then
  log "building wmake tools and lnInclude folders"
  run_logged "wmake tools (openfoam $FOAM_DEB_VERSION)" "$SCALEDEM_CACHE/logs/wmake.log" "$WM_DIR/src/Allmake"
  for d in OpenFOAM OSspecific/POSIX finiteVolume meshTools fileFormats surfMesh \
           TurbulenceModels/turbulenceModels TurbulenceModels/incompressible TurbulenceModels/phaseIncompressible \
           transportModels/incompressible transportModels/twoPhaseMixture sampling lagrangian/basic; do
    run_logged "wmakeLnInclude $d" "$SCALEDEM_CACHE/logs/wmake.log" wmakeLnInclude -u "$WM_PROJECT_DIR/src/$d"
  done
  touch "$FOAM_ROOT/.wmake-ready"
fi

# Our solvers: output folder keyed by the sources' hash (shared cache, several checkouts).
for sdir in "$REPO"/coupling/*/; do
  [ -f "$sdir/Make/files" ] || continue
  name=$(basename "$sdir")
  export FOAM_USER_APPBIN=$(dirname "$(solver_bin "$name")")
  if [ ! -x "$FOAM_USER_APPBIN/$name" ]; then
    log "building solver coupling/$name (log: $SCALEDEM_CACHE/logs/foam-$name.log)"
    objs=$FOAM_USER_APPBIN.obj
    # wmake writes objects beside the sources; build from a copy so the work tree stays clean
    rm -rf "$objs"; mkdir -p "$objs"; cp -r "$sdir"/. "$objs"/
    run_logged "wmake of coupling/$name" "$SCALEDEM_CACHE/logs/foam-$name.log" wmake "$objs"
  fi
  log "solver: $FOAM_USER_APPBIN/$name"
done
