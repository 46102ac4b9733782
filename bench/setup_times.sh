#!/usr/bin/env bash
# Measures, on this machine: (1) `make setup` from an empty build cache (YADE, plugin, solver;
# Debian packages already installed), (2) a second `make setup` on that cache, (3) a plugin-only
# rebuild after a source change. Writes bench/setup_times.json. Takes about 15 min on 2 cores.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
fresh=${BENCH_CACHE:-/tmp/scaledem-bench-cache}
rm -rf "$fresh"
t() { local t0; t0=$(date +%s%N); "$@" > /dev/null; local ms=$(( ($(date +%s%N) - t0) / 1000000 )); printf '%d.%03d' $((ms / 1000)) $((ms % 1000)); }
first=$(SCALEDEM_CACHE=$fresh t bash "$REPO/toolchain/setup.sh")
second=$(SCALEDEM_CACHE=$fresh t bash "$REPO/toolchain/setup.sh")
# plugin change: a copy of the repo with one plugin source edited, built against the same cache
copy=$(mktemp -d); cp -r "$REPO/toolchain" "$REPO/yade_plugin" "$copy/"
echo "// benchmark edit $(date +%s)" >> "$copy/yade_plugin/ConstantAdhesion.cpp"
plugin=$(SCALEDEM_CACHE=$fresh t bash "$copy/toolchain/build_plugin.sh")
rm -rf "$copy"
yade_build=$(cat "$fresh"/yade-*/build-seconds)
cat > "$REPO/bench/setup_times.json" <<JSON
{
  "machine": "$(nproc) cores, $(free -g | awk '/Mem/{print $2}') GiB, $(. /etc/os-release; echo "$PRETTY_NAME")",
  "date": "$(date -u +%Y-%m-%dT%H:%M:%SZ)",
  "command": "make bench-setup (bench/setup_times.sh)",
  "first_setup_empty_cache_s": $first,
  "of_which_yade_build_s": $yade_build,
  "second_setup_cached_s": $second,
  "plugin_only_rebuild_s": $plugin,
  "notes": "Debian packages were already installed; YADE built with unity build, ccache (empty) and without -save-temps; stock build with the same features took 44 min (SPEC.md section 4)"
}
JSON
rm -rf "$fresh"
cat "$REPO/bench/setup_times.json"
