#!/usr/bin/env bash
# Measures, on this machine: (1) `make setup` from an empty build cache (YADE, plugin, solver;
# Debian packages already installed), (2) a second `make setup` on that cache, (3) a plugin-only
# rebuild after a source change. Writes bench/setup_times.json. Takes about 15 min on 2 cores.
# ONLY=plugin: measure only (3) against the normal cache and update that figure in the JSON.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
fresh=${BENCH_CACHE:-/tmp/scaledem-bench-cache}
t() { local t0; t0=$(date +%s%N); "$@" > /dev/null; local ms=$(( ($(date +%s%N) - t0) / 1000000 )); printf '%d.%03d' $((ms / 1000)) $((ms % 1000)); }
plugin_rebuild() {  # a copy of the repo with one plugin source edited, against cache $1
  local copy; copy=$(mktemp -d); cp -r "$REPO/toolchain" "$REPO/yade_plugin" "$copy/"
  echo "[[maybe_unused]] static int scaledemBenchEdit = $(date +%s);  // a real code change" >> "$copy/yade_plugin/ConstantAdhesion.cpp"
  SCALEDEM_CACHE=$1 t bash "$copy/toolchain/build_plugin.sh"
  rm -rf "$copy"
}
if [ "${ONLY:-}" = plugin ]; then
  bash "$REPO/toolchain/build_plugin.sh" >/dev/null  # this checkout's objects are in ccache
  plugin=$(plugin_rebuild "${SCALEDEM_CACHE:-$HOME/.cache/scaledem}")
  /usr/bin/python3 - "$REPO/bench/setup_times.json" "$plugin" <<'PY'
import json, sys
p, v = sys.argv[1], float(sys.argv[2])
d = json.load(open(p)); d["plugin_only_rebuild_s"] = v
d["plugin_only_command"] = "ONLY=plugin bash bench/setup_times.sh"
json.dump(d, open(p, "w"), indent=2)
print(json.dumps(d, indent=2))
PY
  exit 0
fi
rm -rf "$fresh"
first=$(SCALEDEM_CACHE=$fresh t bash "$REPO/toolchain/setup.sh")
second=$(SCALEDEM_CACHE=$fresh t bash "$REPO/toolchain/setup.sh")
plugin=$(plugin_rebuild "$fresh")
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
