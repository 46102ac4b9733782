#!/usr/bin/env bash
# Fetches YADE's source package, verifies it, applies our patches and builds it into the cache.
# Idempotent: a stamp marks a completed build for (version, options, patches).
. "$(dirname "$0")/common.sh"

patch_hash=$(files_hash "$REPO"/toolchain/patches/yade/*.patch)
stamp=$YADE_ROOT/.built-$patch_hash
if [ -f "$stamp" ] && [ -x "$YADE_BIN" ]; then
  log "YADE $YADE_VERSION ($YADE_KEY, patches $patch_hash) is built: $YADE_PREFIX"
  exit 0
fi

# 1. source tarball, verified against the signed source index
tarball=$SRC_DIR/$YADE_TARBALL
want_sha=$(src_sha256 yade "$YADE_DEB_VERSION" "$YADE_TARBALL")
[ -n "$want_sha" ] || die "yade $YADE_DEB_VERSION: no SHA-256 for $YADE_TARBALL in 'apt-cache showsrc yade' (deb-src for trixie missing? see toolchain/apt_sources.sh)"
if [ ! -f "$tarball" ] || [ "$(sha256sum < "$tarball" | cut -d' ' -f1)" != "$want_sha" ]; then
  log "downloading yade $YADE_DEB_VERSION source"
  rm -f "$tarball"
  # exits 100 because .dsc/.debian.tar.xz are not served; the orig tarball is what we need
  (cd "$SRC_DIR" && apt-get source --download-only "yade=$YADE_DEB_VERSION" >"$SCALEDEM_CACHE/logs/yade-download.log" 2>&1) || true
  [ -f "$tarball" ] || die "download of yade $YADE_DEB_VERSION ($YADE_TARBALL) failed; log: $SCALEDEM_CACHE/logs/yade-download.log"
  got=$(sha256sum < "$tarball" | cut -d' ' -f1)
  [ "$got" = "$want_sha" ] || { rm -f "$tarball"; die "yade $YADE_DEB_VERSION: SHA-256 mismatch for $YADE_TARBALL (got $got, index says $want_sha)"; }
fi

# 2. pristine tree per patch set (patches are applied to a fresh copy, never stacked)
src=$YADE_ROOT/src
if [ ! -f "$src/.patched-$patch_hash" ]; then
  rm -rf "$src" "$src.tmp"; mkdir -p "$src.tmp"
  tar xjf "$tarball" -C "$src.tmp" --strip-components=1
  for p in "$REPO"/toolchain/patches/yade/*.patch; do
    [ -f "$p" ] || continue
    log "applying $(basename "$p")"
    patch -d "$src.tmp" -p1 --forward < "$p" >/dev/null || die "patch $(basename "$p") does not apply to yade $YADE_VERSION"
  done
  touch "$src.tmp/.patched-$patch_hash"
  mv "$src.tmp" "$src"
  # keep the build folder: make rebuilds only what the patches touched (mtime newer)
fi

# 3. configure + build + install (ccache keeps a rebuild after a cache wipe short)
mkdir -p "$YADE_BUILD"
cd "$YADE_BUILD"
t0=$(date +%s)
if [ ! -f "$YADE_BUILD/Makefile" ] || [ "$src/.patched-$patch_hash" -nt "$YADE_BUILD/Makefile" ]; then
  log "configuring YADE (log: $SCALEDEM_CACHE/logs/yade-cmake.log)"
  # shellcheck disable=SC2086
  run_logged "cmake of yade $YADE_VERSION" "$SCALEDEM_CACHE/logs/yade-cmake.log" \
    cmake "$src" -DCMAKE_INSTALL_PREFIX="$YADE_PREFIX" -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
      -DPYTHON_VERSION=3.11 -DPYTHON_EXECUTABLE=/usr/bin/python3 $YADE_CMAKE_OPTS
fi
log "building YADE $YADE_VERSION with make -j$(nproc) (log: $SCALEDEM_CACHE/logs/yade-build.log; about 13 min the first time on 2 cores)"
run_logged "build of yade $YADE_VERSION" "$SCALEDEM_CACHE/logs/yade-build.log" make -j"$(nproc)"
run_logged "install of yade $YADE_VERSION" "$SCALEDEM_CACHE/logs/yade-install.log" make install
t1=$(date +%s)
echo "$((t1 - t0))" > "$YADE_ROOT/build-seconds"
rm -f "$YADE_ROOT"/.built-*
touch "$stamp"
log "YADE built in $((t1 - t0)) s: $YADE_PREFIX"
