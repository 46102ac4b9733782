#!/usr/bin/env bash
# make setup: everything the project needs on a fresh Debian 12 machine, idempotent.
# Each step leaves a stamp only when it completed; an interrupted step is redone.
. "$(dirname "$0")/common.sh"
t0=$(date +%s)

pkgs=$(grep -v '^#' "$REPO/toolchain/packages.txt" | tr '\n' ' ')
pkstamp=$SCALEDEM_CACHE/.apt-$(files_hash "$REPO/toolchain/packages.txt")
if [ ! -f "$pkstamp" ] || ! dpkg -s $pkgs >/dev/null 2>&1; then
  log "installing Debian packages (log: $SCALEDEM_CACHE/logs/apt.log)"
  export DEBIAN_FRONTEND=noninteractive
  run_logged "apt-get update" "$SCALEDEM_CACHE/logs/apt.log" apt-get update
  # shellcheck disable=SC2086
  run_logged "apt-get install of: $pkgs" "$SCALEDEM_CACHE/logs/apt.log" apt-get install -y --no-install-recommends $pkgs
  touch "$pkstamp"
fi
bash "$REPO/toolchain/apt_sources.sh"
bash "$REPO/toolchain/build_yade.sh"
bash "$REPO/toolchain/build_plugin.sh"
bash "$REPO/toolchain/build_foam.sh"
log "setup complete in $(( $(date +%s) - t0 )) s"
