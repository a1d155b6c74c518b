#!/usr/bin/env bash
# Builds Debian 12's own oneTBB source (the version the project links) with ThreadSanitizer into
# build/tbb-tsan, for the `tsan` preset: TSan only sees the synchronisation of instrumented code,
# and Debian's libtbb is not instrumented, so without this every parallel_for join is reported as
# a race. Idempotent: does nothing when the library is already there. Fetches the source
# package from the Debian archive this machine's apt is configured for.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD/build/tbb-tsan
if [ -f "$root/install/lib/libtbb.so" ]; then
  echo "build-tbb-tsan: $root/install is ready."
  exit 0
fi
mkdir -p "$root/apt/lists/partial" "$root/src"
# Every archive apt installs binary packages from, asked for its source packages too (the
# machine's own sources are left unchanged).
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] && sed -E 's/^Types:.*/Types: deb-src/' "$f" > "$root/apt/$(basename "$f")"
done
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
  [ -f "$f" ] && { grep -E '^deb[[:space:]]' "$f" | sed -E 's/^deb([[:space:]])/deb-src\1/' || true; }
done > "$root/apt/binary-archives.list"
if ! ls "$root"/apt/*.sources >/dev/null 2>&1 && [ ! -s "$root/apt/binary-archives.list" ]; then
  echo "build-tbb-tsan: apt has no Debian archive configured to fetch the oneTBB source from" >&2
  exit 1
fi
apt_opts=(-q -o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$root/apt" -o "Dir::State::Lists=$root/apt/lists")
version=$(dpkg-query -W -f='${Version}' libtbb-dev)
apt-get "${apt_opts[@]}" update
(cd "$root/src" && apt-get "${apt_opts[@]}" source --download-only "onetbb=$version")
tar -xf "$root"/src/onetbb_*.orig.tar.* -C "$root/src"
src=$(find "$root/src" -maxdepth 1 -type d -name 'oneTBB-*' | head -1)
cmake -S "$src" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTBB_TEST=OFF \
      -DTBB_SANITIZE=thread -DTBBMALLOC_BUILD=OFF -DTBB_STRICT=OFF -DCMAKE_INSTALL_PREFIX="$root/install"
cmake --build "$root/build"
cmake --install "$root/build"
echo "build-tbb-tsan: installed into $root/install"
