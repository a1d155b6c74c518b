// Which instruction set the SIMD kernels run: Highway compiles every x86 target it knows
// (SSE4, AVX2, AVX-512) and picks the widest this CPU supports at run time; tests and the
// benchmark force each one in turn.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/march.h"

namespace voxplore {

/// Name of the instruction set marchSimd() uses now ("AVX3", "AVX2", "SSE4", ...).
std::string simdTargetName();
/// The name of a Highway target bit.
std::string simdTargetNameOf(std::int64_t target);
/// Instruction sets compiled in that this CPU supports, as Highway target bits.
std::vector<std::int64_t> simdTargets();
/// Restricts dispatch to one target (tests force each target); 0 restores the default.
void forceSimdTarget(std::int64_t target);
/// The Highway target bit for a name as simdTargetName() prints it ("AVX3", "AVX2", "SSE4",
/// ...), case-insensitive; 0 when no compiled, supported target has that name.
std::int64_t simdTargetByName(const std::string& name);
/// Whether the SIMD kernel can march this volume: an x size of at least 2 (its voxel pairs),
/// at any size; others take the scalar twin.
bool simdSupports(const MarchVolume& v);

}  // namespace voxplore
