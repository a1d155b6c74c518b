// `voxplore bench`: the fast renderer's figures on standard scenes, the paper's table
// (reference / SIMD without BVH / SIMD with BVH per instruction set), and time against error
// versus the converged reference (step 1/32, reference renderer).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace voxplore::cli {

int cmdBench(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace voxplore::cli
