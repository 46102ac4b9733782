#!/usr/bin/env bash
# Builds our YADE plugin (yade_plugin/) against the cached YADE build and links it into YADE's
# plugin folder. The output folder is keyed by the plugin's source hash, so checkouts that share
# the cache never load each other's plugin; ccache keeps a one-file change to about a minute.
. "$(dirname "$0")/common.sh"
[ -f "$YADE_BUILD/CMakeFiles/pkg_dem.dir/flags.make" ] || die "YADE build tree missing ($YADE_BUILD); run toolchain/build_yade.sh"
# YADE patches can change headers the plugin includes (FoamCoupling.hpp): they are part of the key
# scaledem/physics.py: the constants the plugin shares with Python are generated from it
h=$(files_hash "$REPO"/yade_plugin/*.cpp "$REPO"/yade_plugin/*.hpp "$REPO"/yade_plugin/Makefile "$REPO"/toolchain/patches/yade/*.patch "$REPO"/scaledem/physics.py)
out=$SCALEDEM_CACHE/plugin-$YADE_KEY-$h
link=$YADE_LIBDIR/scaledem/libscaledem.so
if [ ! -f "$out/libscaledem.so" ]; then
  log "building YADE plugin yade_plugin/ (log: $SCALEDEM_CACHE/logs/plugin-build.log)"
  t0=$(date +%s)
  run_logged "build of the YADE plugin (yade_plugin/)" "$SCALEDEM_CACHE/logs/plugin-build.log" \
    make -C "$REPO/yade_plugin" -j"$(nproc)" YADE_BUILD="$YADE_BUILD" YADE_LIBDIR="$YADE_LIBDIR" OUT="$out"
  echo "$(( $(date +%s) - t0 ))" > "$out/build-seconds"
fi
mkdir -p "$(dirname "$link")"
[ "$(readlink "$link" 2>/dev/null)" = "$out/libscaledem.so" ] || ln -sfn "$out/libscaledem.so" "$link"
log "plugin: $link -> $out/libscaledem.so"
