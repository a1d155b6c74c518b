#!/usr/bin/env bash
# Builds Debian 12's own oneTBB source (the version the project links) with ThreadSanitizer into
# build/tbb-tsan, for the `tsan` preset: TSan only sees the synchronisation of instrumented code,
# and Debian's libtbb is not instrumented, so without this every parallel_for join is reported as
# a race. Idempotent: does nothing when the library is already there. Needs deb.debian.org.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD/build/tbb-tsan
if [ -f "$root/install/lib/libtbb.so" ]; then
  echo "build-tbb-tsan: $root/install is ready."
  exit 0
fi
mkdir -p "$root/apt/lists/partial" "$root/src"
cat > "$root/apt/sources.sources" <<SOURCES
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SOURCES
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
