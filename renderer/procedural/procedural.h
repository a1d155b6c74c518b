// Procedural volumes for tests, samples and benchmarks.
//
// Every kind is a pure function of the normalised position p = (x, y, z) in [-1, 1]^3 and a
// seed, with values in [0, 1]. Voxel index i of an axis with n samples maps to
// -1 + 2 i / (n - 1) (0 when n == 1). Evaluation is in double precision per voxel and has no
// shared random state, so the bytes are identical for any thread count (and for the SSE2, AVX
// and AVX-512 potential kernels picked at run time). Generation runs in parallel (oneTBB) and can
// be streamed slab by slab (io/procedural_nrrd.h writes the slabs to a NRRD file).
//
// Definitions (r = |p|, r_xy = sqrt(x^2 + y^2)):
//   marschner-lobb  Marschner & Lobb (1994): (1 - sin(pi z / 2) + a (1 + cos(2 pi f cos(pi r_xy
//                   / 2)))) / (2 (1 + a)), f = 6, a = 0.25.
//   sphere          Signed distance d = r - 0.6 to a sphere of radius 0.6 at the origin, mapped
//                   v = clamp(0.5 - d / 1.2, 0, 1): 1 at the centre, 0.5 on the surface, 0 from
//                   r = 1.2 outwards.
//   shells          v = 0.5 + 0.5 cos(8 pi r) for r <= 1, 0 outside (a ball of 4 shells).
//   potential       300 point charges from splitmix64(seed), drawn in order x, y, z, q per
//                   charge (doubles from the top 53 bits): positions uniform in [-0.8, 0.8]^3,
//                   charges uniform in [-1, 1], then all shifted by the mean charge so the net
//                   charge is zero (like a neutral molecule; otherwise the net charge's far field
//                   pushes the whole histogram to one end). phi = sum q / sqrt(|p - c|^2 +
//                   0.02^2), v = 0.5 + 0.5 tanh(phi / 20): the scale 20 spreads the histogram
//                   over [0, 1] (mean ~0.5, standard deviation ~0.16) while the charges saturate.
//   turbulence      Perlin-style turbulence: sum over 6 octaves (freq = 4, 8, ..., 128, so 8
//                   lattice cells across [-1, 1] at the first; gain 0.5) of
//                   amp |g(p freq + offset)|, divided by the sum of
//                   the amplitudes, times 2, clamped to [0, 1] (under 0.5% of voxels reach 1);
//                   g is gradient noise (quintic fade) with the 12 cube-edge gradients chosen by
//                   a splitmix64 hash of the lattice point, octave and seed.
//   mixing-layer    A perturbed two-fluid interface (like Richtmyer-Meshkov data): height
//                   h(x, y) = 0.15 sin(3 pi x) cos(2 pi y) + 0.1 fbm2(x, y), and
//                   v = 0.5 + 0.5 tanh((z - h + 0.15 fbm3(x, y, z)) / 0.05), where fbm2 is 5
//                   octaves of 2-D gradient noise from frequency 2 and fbm3 is 6 octaves of 3-D
//                   gradient noise from frequency 4 (lacunarity 2, gain 0.5), each normalised by
//                   the sum of the amplitudes (so roughly in [-1, 1]).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/volume.h"

namespace voxplore {

enum class ProceduralKind { MarschnerLobb, Sphere, Shells, Potential, Turbulence, MixingLayer };

/// "marschner-lobb", "sphere", "shells", "potential", "turbulence", "mixing-layer".
const char* proceduralKindName(ProceduralKind kind);
/// Parses a name; throws Error "unknown volume kind 'x', must be one of: ..." otherwise.
ProceduralKind parseProceduralKind(const std::string& name);
/// All kind names, in enum order.
std::vector<std::string> proceduralKindNames();

/// The field value in [0, 1] at normalised coordinates p in [-1,1]^3 (x,y,z), for kinds that are
/// pure functions of position (all of them, given the seed). Exposed so tests can check samples
/// analytically. Equals what the generators compute for a voxel at the same coordinates.
double proceduralValue(ProceduralKind kind, double x, double y, double z, std::uint64_t seed = 1);

/// Fills z-slices [z0, z1) of a volume of `dims` and `type` into `out` (which holds
/// (z1-z0)*nx*ny voxels of type, x fastest): value v in [0,1] maps to round(v*255) for uint8,
/// round(v*65535) for uint16, round(v*32767) for int16, v for float32. Parallel. `out` needs no
/// particular alignment. Throws Error on bad dims or slice range.
void generateSlices(ProceduralKind kind, const Dims& dims, VoxelType type, std::int64_t z0,
                    std::int64_t z1, void* out, std::uint64_t seed = 1);

/// A whole volume in memory (spacing 1, origin 0), finalize() called,
/// source = "generated:<kind>:<nx>x<ny>x<nz>". Progress is reported after each slab;
/// returning false throws Error("generation cancelled").
Volume generateVolume(ProceduralKind kind, const Dims& dims, VoxelType type, std::uint64_t seed = 1,
                      const Progress& progress = {});

/// Generates the volume slab by slab (at most ~64 MB of voxels in memory at once, so
/// several-GB volumes work) and hands each slab's voxels, x fastest and little-endian, to
/// `sink` in order; progress after each slab; cancel throws Error("generation cancelled").
/// Knows no file format: io/procedural_nrrd.h streams the slabs into a NRRD file.
void generateSlabs(ProceduralKind kind, const Dims& dims, VoxelType type, std::uint64_t seed,
                   const std::function<void(const void*, std::size_t)>& sink,
                   const Progress& progress = {});

/// The built-in sample: the potential of point charges, 128^3 float32, for the run command and
/// the application's first start.
Volume builtinSampleVolume();

}  // namespace voxplore
