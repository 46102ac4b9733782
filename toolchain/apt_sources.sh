#!/usr/bin/env bash
# Adds a deb-src entry (bookworm for OpenFOAM, trixie for YADE 2025.2.0) built from the URIs
# the machine's own apt sources already use, so no mirror host is written in the repo.
set -euo pipefail
out=/etc/apt/sources.list.d/scaledem-src.sources

uri=""
# deb822 sources first, then the legacy one-line format.
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  u=$(awk 'BEGIN{RS="";FS="\n"}
        /Types:[^\n]*deb/ && /Suites:[^\n]*bookworm/ && !/bookworm-security/ {
          for(i=1;i<=NF;i++) if ($i ~ /^URIs:/) { sub(/^URIs:[ \t]*/,"",$i); split($i,a," "); print a[1]; exit } }' "$f")
  if [ -n "$u" ] && [ "$f" != "$out" ]; then uri=$u; break; fi
done
if [ -z "$uri" ] && [ -f /etc/apt/sources.list ]; then
  uri=$(awk '$1=="deb" && $0 ~ / bookworm / {for(i=2;i<=NF;i++) if ($i ~ /^[a-z]+:\/\//) {print $i; exit}}' /etc/apt/sources.list)
fi
if [ -z "$uri" ]; then
  echo "apt_sources: no Debian bookworm 'deb' entry found in /etc/apt/sources*; cannot derive a deb-src URI" >&2
  exit 1
fi

want=$(printf 'Types: deb-src\nURIs: %s\nSuites: bookworm trixie\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' "$uri")
if [ -f "$out" ] && [ "$(cat "$out")" = "$want" ]; then
  exit 0
fi
printf '%s\n' "$want" > "$out"
apt-get update -qq
