#!/usr/bin/env bash
# Runs every libFuzzer target of the `fuzz` preset for SECONDS each (default 600) under a 2 GB
# memory limit. New inputs go to build/fuzz/found/<target> (not committed; copy the ones worth
# keeping into tests/fuzz/corpus/<target>), crashes to tests/fuzz/crashes/<target>/ (commit them:
# they replay as tests). Prints libFuzzer's final statistics per target.
#   cmake --preset fuzz && cmake --build --preset fuzz && bash tests/fuzz/run_fuzzers.sh 600
set -uo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(raw nrrd nifti hdf5 tiff session tf cli vtk mhd netcdf dicom)
declare -A dict=([nrrd]=nrrd.dict [session]=json.dict [tf]=json.dict [cli]=cli.dict [vtk]=vtk.dict [mhd]=mhd.dict [netcdf]=netcdf.dict [dicom]=dicom.dict)
for t in "${targets[@]}"; do
  found=build/fuzz/found/$t
  crashes=tests/fuzz/crashes/$t
  mkdir -p "$found" "$crashes"
  extra=()
  [ -n "${dict[$t]:-}" ] && extra+=(-dict=tests/fuzz/${dict[$t]})
  echo "== fuzz_$t for ${seconds}s"
  # HDF5 in-process: libFuzzer must see libhdf5's faults (the program forks a checker instead).
  VOXPLORE_HDF5_IN_PROCESS=1 ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 LSAN_OPTIONS=suppressions=tests/lsan.supp \
    build/fuzz/tests/fuzz/fuzz_$t -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 \
    -timeout=60 -print_final_stats=1 -artifact_prefix="$crashes/" "${extra[@]}" \
    "$found" tests/fuzz/corpus/$t 2>&1 | tee build/fuzz/found/$t.log | grep -E "^(stat::|==[0-9]+==ERROR|SUMMARY|INFO: Running|Done)" 
done
