#include "procedural/procedural.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <type_traits>

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define VOXPLORE_PROCEDURAL_X86 1
#endif

#include "core/error.h"

namespace voxplore {

namespace {

constexpr double kPi = std::numbers::pi;

// ---- Hashing and deterministic random numbers -------------------------------------------------

/// The splitmix64 output function: a bijective 64-bit mixer.
std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// splitmix64 generator; doubles come from the top 53 bits so they match on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return mix64(state_);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

/// A key for one (purpose, octave) pair so octaves and fields use unrelated lattices.
std::uint64_t noiseKey(std::uint64_t seed, std::uint64_t purpose, int octave) {
  return mix64(mix64(seed ^ purpose) + static_cast<std::uint64_t>(octave) + 1);
}

// Lattice point (i, j, k) hashes to mix64(key ^ i*kHashX ^ j*kHashY ^ k*kHashZ).
constexpr std::uint64_t kHashX = 0x9e3779b97f4a7c15ULL;
constexpr std::uint64_t kHashY = 0xc2b2ae3d27d4eb4fULL;
constexpr std::uint64_t kHashZ = 0x165667b19e3779f9ULL;

std::uint64_t axisHash(std::int64_t i, std::uint64_t multiplier) {
  return static_cast<std::uint64_t>(i) * multiplier;
}

/// Index in [0, n) from the high 32 bits of a hash (multiply-shift).
unsigned pick(std::uint64_t h, unsigned n) {
  return static_cast<unsigned>(((h >> 32) * n) >> 32);
}

/// Rows are evaluated in segments of at most this many voxels (bounded scratch, and parallel
/// work even for a single long row).
constexpr std::int64_t kSegment = 1024;

// ---- Gradient noise, evaluated along a row (y and z fixed) ------------------------------------
//
// Perlin-style gradient noise with a quintic fade. Along a row the y/z lattice cell and fade
// weights are fixed, so each x cell reduces to two linear functions of the x fraction (the
// gradients at the cell's x = 0 and x = 1 faces, interpolated in y and z), cached until the
// cell changes. A single point is a row of length one, so proceduralValue and the generators
// run the same arithmetic.

double fade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

/// floor() as an integer without a libm call (std::floor is a call below SSE4.1).
std::int64_t floorToInt(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return i - static_cast<std::int64_t>(static_cast<double>(i) > x);
}

constexpr std::array<std::array<double, 3>, 12> kGrad3{{{1, 1, 0},
                                                        {-1, 1, 0},
                                                        {1, -1, 0},
                                                        {-1, -1, 0},
                                                        {1, 0, 1},
                                                        {-1, 0, 1},
                                                        {1, 0, -1},
                                                        {-1, 0, -1},
                                                        {0, 1, 1},
                                                        {0, -1, 1},
                                                        {0, 1, -1},
                                                        {0, -1, -1}}};

constexpr double kS = std::numbers::sqrt2 / 2.0;
constexpr std::array<std::array<double, 2>, 8> kGrad2{
    {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {kS, kS}, {-kS, kS}, {kS, -kS}, {-kS, -kS}}};

/// One octave's lattice: frequency, an offset (so lattice points of different octaves, where
/// gradient noise is zero, do not coincide) and a hash key.
struct Octave {
  double frequency;
  double offset[3];
  std::uint64_t key;
  double amplitude;
};

/// Adds amplitude * g (or * |g|) of 3-D gradient noise at (xs[i], y, z) to acc[i].
template <bool Absolute>
void addNoise3Row(const Octave& o, const double* xs, std::int64_t n, double y, double z,
                  double* acc) {
  const double py = y * o.frequency + o.offset[1], pz = z * o.frequency + o.offset[2];
  const std::int64_t iy = floorToInt(py), iz = floorToInt(pz);
  const double ty = py - static_cast<double>(iy), tz = pz - static_cast<double>(iz);
  const double v = fade(ty), w = fade(tz);
  // The four (dy, dz) corners: hash part, fade weight and offsets from the corner.
  std::uint64_t hyz[4];
  double weight[4], ry[4], rz[4];
  for (int c = 0; c < 4; ++c) {
    const int dy = c & 1, dz = c >> 1;
    hyz[c] = o.key ^ axisHash(iy + dy, kHashY) ^ axisHash(iz + dz, kHashZ);
    weight[c] = (dy ? v : 1.0 - v) * (dz ? w : 1.0 - w);
    ry[c] = ty - dy;
    rz[c] = tz - dz;
  }
  std::int64_t cell = std::numeric_limits<std::int64_t>::min();
  double a1 = 0, a0 = 0, b1 = 0, b0 = 0;  // face x=0: a1 tx + a0; face x=1: b1 (tx-1) + b0
  for (std::int64_t i = 0; i < n; ++i) {
    const double px = xs[i] * o.frequency + o.offset[0];
    const std::int64_t ix = floorToInt(px);
    if (ix != cell) {
      cell = ix;
      a1 = a0 = b1 = b0 = 0.0;
      const std::uint64_t hx0 = axisHash(ix, kHashX), hx1 = axisHash(ix + 1, kHashX);
      for (int c = 0; c < 4; ++c) {
        const auto& g0 = kGrad3[pick(mix64(hyz[c] ^ hx0), 12)];
        const auto& g1 = kGrad3[pick(mix64(hyz[c] ^ hx1), 12)];
        a1 += weight[c] * g0[0];
        a0 += weight[c] * (g0[1] * ry[c] + g0[2] * rz[c]);
        b1 += weight[c] * g1[0];
        b0 += weight[c] * (g1[1] * ry[c] + g1[2] * rz[c]);
      }
    }
    const double tx = px - static_cast<double>(ix);
    const double a = a1 * tx + a0, b = b1 * (tx - 1.0) + b0;
    const double g = a + fade(tx) * (b - a);
    acc[i] += o.amplitude * (Absolute ? std::abs(g) : g);
  }
}

/// Adds amplitude * g of 2-D gradient noise (unit gradients, scaled by sqrt(2) to roughly
/// [-1, 1]) at (xs[i], y) to acc[i].
void addNoise2Row(const Octave& o, const double* xs, std::int64_t n, double y, double* acc) {
  const double py = y * o.frequency + o.offset[1];
  const std::int64_t iy = floorToInt(py);
  const double ty = py - static_cast<double>(iy);
  const double v = fade(ty);
  const std::uint64_t hy[2] = {o.key ^ axisHash(iy, kHashY), o.key ^ axisHash(iy + 1, kHashY)};
  const double weight[2] = {1.0 - v, v}, ry[2] = {ty, ty - 1.0};
  std::int64_t cell = std::numeric_limits<std::int64_t>::min();
  double a1 = 0, a0 = 0, b1 = 0, b0 = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const double px = xs[i] * o.frequency + o.offset[0];
    const std::int64_t ix = floorToInt(px);
    if (ix != cell) {
      cell = ix;
      a1 = a0 = b1 = b0 = 0.0;
      const std::uint64_t hx0 = axisHash(ix, kHashX), hx1 = axisHash(ix + 1, kHashX);
      for (int c = 0; c < 2; ++c) {
        const auto& g0 = kGrad2[pick(mix64(hy[c] ^ hx0), 8)];
        const auto& g1 = kGrad2[pick(mix64(hy[c] ^ hx1), 8)];
        a1 += weight[c] * g0[0];
        a0 += weight[c] * g0[1] * ry[c];
        b1 += weight[c] * g1[0];
        b0 += weight[c] * g1[1] * ry[c];
      }
    }
    const double tx = px - static_cast<double>(ix);
    const double a = a1 * tx + a0, b = b1 * (tx - 1.0) + b0;
    acc[i] += o.amplitude * std::numbers::sqrt2 * (a + fade(tx) * (b - a));
  }
}

constexpr int kOctaves3 = 6;
constexpr int kOctaves2 = 5;
constexpr double kLacunarity = 2.0;
constexpr double kGain = 0.5;

// Purposes for noiseKey.
constexpr std::uint64_t kTurbulenceKey = 0x7475726275ULL;
constexpr std::uint64_t kInterfaceKey = 0x696e746572ULL;
constexpr std::uint64_t kMixingKey = 0x6d6978696eULL;

/// A fractal sum: octaves with frequencies base * 2^o and amplitudes 0.5^o divided by their
/// sum, so the result has the range of one octave.
template <int N>
struct Fractal {
  std::array<Octave, N> octaves;

  Fractal(std::uint64_t seed, std::uint64_t purpose, double baseFrequency) {
    double amplitude = 1.0, frequency = baseFrequency, norm = 0.0;
    for (int o = 0; o < N; ++o) {
      norm += amplitude;
      amplitude *= kGain;
    }
    amplitude = 1.0;
    for (int o = 0; o < N; ++o) {
      Octave& oct = octaves[static_cast<std::size_t>(o)];
      oct.frequency = frequency;
      for (int a = 0; a < 3; ++a) oct.offset[a] = 0.371 + 0.1732 * o + 0.2718 * a;
      oct.key = noiseKey(seed, purpose, o);
      oct.amplitude = amplitude / norm;
      amplitude *= kGain;
      frequency *= kLacunarity;
    }
  }

  /// out[i] = the fractal sum at (xs[i], y, z) (3-D) or (xs[i], y) (2-D, z ignored).
  template <bool Absolute, bool ThreeD = true>
  void row(const double* xs, std::int64_t n, double y, double z, double* out) const {
    std::fill(out, out + n, 0.0);
    for (const Octave& o : octaves) {
      if constexpr (ThreeD)
        addNoise3Row<Absolute>(o, xs, n, y, z, out);
      else
        addNoise2Row(o, xs, n, y, out);
    }
  }
};

// ---- The fields -------------------------------------------------------------------------------

double clamp01(double v) {
  return std::clamp(v, 0.0, 1.0);
}

double marschnerLobb(double x, double y, double z) {
  constexpr double fM = 6.0, alpha = 0.25;
  const double r = std::sqrt(x * x + y * y);
  const double rhoR = std::cos(2.0 * kPi * fM * std::cos(kPi * r / 2.0));
  return (1.0 - std::sin(kPi * z / 2.0) + alpha * (1.0 + rhoR)) / (2.0 * (1.0 + alpha));
}

double sphere(double x, double y, double z) {
  constexpr double radius = 0.6;
  const double d = std::sqrt(x * x + y * y + z * z) - radius;
  return clamp01(0.5 - d / (2.0 * radius));
}

double shells(double x, double y, double z) {
  const double r = std::sqrt(x * x + y * y + z * z);
  if (r > 1.0) return 0.0;
  return 0.5 + 0.5 * std::cos(2.0 * kPi * 4.0 * r);
}

constexpr double kTurbulenceScale = 2.0;
constexpr double kMixingWidth = 0.05;

constexpr int kCharges = 300;
constexpr double kChargeBox = 0.8;
constexpr double kSoftening = 0.02;
constexpr double kPotentialScale = 20.0;

// ---- Potential: sum over charges along a row ------------------------------------------------
//
// Charges outer, voxels inner: the row accumulators stay in L1 and the inner loop has
// independent iterations, vectorised with SSE2, AVX or AVX-512 chosen at run time. Packed and
// scalar sqrt and division are correctly rounded and every kernel does the same operations in
// the same order (products kept in separate statements so nothing is contracted to FMA under
// the default ISO flags), so a voxel gets the same bits on every kernel and thread count.

struct Charges {
  std::array<double, kCharges> x{}, y{}, z{}, q{};
};

/// (y - cy)^2 + (z - cz)^2 + eps^2 for charge c.
double chargeYz(const Charges& ch, int c, double y, double z) {
  const double dy = y - ch.y[c], dz = z - ch.z[c];
  const double dy2 = dy * dy, dz2 = dz * dz;
  return dy2 + dz2 + kSoftening * kSoftening;
}

/// out[i] += sum over charges of q / sqrt(|p_i - c|^2 + eps^2). One plain loop that GCC
/// vectorises for each instruction set of target_clones, picked at load time; sqrt and division
/// are correctly rounded and nothing is contracted to FMA, so every clone gives the same bits.
#if defined(VOXPLORE_PROCEDURAL_X86)
#ifndef __SANITIZE_THREAD__  // TSan instruments the ifunc resolver, which runs before TSan starts
__attribute__((target_clones("avx512f", "avx", "default")))
#endif
#endif
void addPotential(const Charges& ch, const double* __restrict xs, std::int64_t n, double y, double z,
                  double* __restrict out) {
  for (int c = 0; c < kCharges; ++c) {
    const double yz = chargeYz(ch, c, y, z), cx = ch.x[c], q = ch.q[c];
    for (std::int64_t i = 0; i < n; ++i) {
      const double dx = xs[i] - cx;
      const double dx2 = dx * dx;
      out[i] += q / std::sqrt(dx2 + yz);
    }
  }
}

/// A kind with its per-call precomputation (charges, noise octaves); evaluates rows of at most
/// kSegment voxels.
class Field {
 public:
  Field(ProceduralKind kind, std::uint64_t seed)
      : kind_(kind),
        turbulence_(seed, kTurbulenceKey, 4.0),
        perturbation_(seed, kMixingKey, 4.0),
        interface_(seed, kInterfaceKey, 2.0) {
    if (kind_ != ProceduralKind::Potential) return;
    SplitMix64 rng(seed);
    for (int c = 0; c < kCharges; ++c) {
      charges_.x[c] = rng.uniform(-kChargeBox, kChargeBox);
      charges_.y[c] = rng.uniform(-kChargeBox, kChargeBox);
      charges_.z[c] = rng.uniform(-kChargeBox, kChargeBox);
      charges_.q[c] = rng.uniform(-1.0, 1.0);
    }
    // Neutralise: a net charge's far field would otherwise dominate the histogram.
    double net = 0.0;
    for (double q : charges_.q) net += q;
    for (double& q : charges_.q) q -= net / kCharges;
  }

  /// Values at (xs[i], y, z) for i in [0, n), n <= kSegment, into out.
  void row(const double* xs, std::int64_t n, double y, double z, double* out) const {
    VX_DCHECK(n <= kSegment);
    switch (kind_) {
      case ProceduralKind::MarschnerLobb:
        for (std::int64_t i = 0; i < n; ++i) out[i] = marschnerLobb(xs[i], y, z);
        return;
      case ProceduralKind::Sphere:
        for (std::int64_t i = 0; i < n; ++i) out[i] = sphere(xs[i], y, z);
        return;
      case ProceduralKind::Shells:
        for (std::int64_t i = 0; i < n; ++i) out[i] = shells(xs[i], y, z);
        return;
      case ProceduralKind::Potential:
        potentialRow(xs, n, y, z, out);
        return;
      case ProceduralKind::Turbulence:
        turbulence_.row<true>(xs, n, y, z, out);
        for (std::int64_t i = 0; i < n; ++i) out[i] = clamp01(kTurbulenceScale * out[i]);
        return;
      case ProceduralKind::MixingLayer:
        mixingRow(xs, n, y, z, out);
        return;
    }
  }

 private:
  void mixingRow(const double* xs, std::int64_t n, double y, double z, double* out) const {
    double fbm2[kSegment];
    interface_.row<false, false>(xs, n, y, z, fbm2);
    perturbation_.row<false>(xs, n, y, z, out);  // fbm3
    const double cosY = std::cos(2.0 * kPi * y);
    for (std::int64_t i = 0; i < n; ++i) {
      const double h = 0.15 * std::sin(3.0 * kPi * xs[i]) * cosY + 0.1 * fbm2[i];
      out[i] = clamp01(0.5 + 0.5 * std::tanh((z - h + 0.15 * out[i]) / kMixingWidth));
    }
  }

  void potentialRow(const double* xs, std::int64_t n, double y, double z, double* out) const {
    std::fill(out, out + n, 0.0);
    addPotential(charges_, xs, n, y, z, out);
    for (std::int64_t i = 0; i < n; ++i) out[i] = 0.5 + 0.5 * std::tanh(out[i] / kPotentialScale);
  }

  ProceduralKind kind_;
  Fractal<kOctaves3> turbulence_;
  Fractal<kOctaves3> perturbation_;
  Fractal<kOctaves2> interface_;
  Charges charges_;
};

// ---- Generation -------------------------------------------------------------------------------

/// Voxel index i of n to the normalised coordinate in [-1, 1].
double coordinate(std::int64_t i, std::int64_t n) {
  return n == 1 ? 0.0 : -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(n - 1);
}

template <typename T>
T quantize(double v) {
  v = clamp01(v);
  if constexpr (std::is_same_v<T, std::uint8_t>) {
    return static_cast<T>(std::round(v * 255.0));
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return static_cast<T>(std::round(v * 65535.0));
  } else if constexpr (std::is_same_v<T, std::int16_t>) {
    return static_cast<T>(std::round(v * 32767.0));
  } else {
    return static_cast<T>(v);
  }
}

/// The layout of a volume's work items, in memory order: an item is one segment (at most
/// kSegment voxels) of one row.
struct Layout {
  Dims dims;
  std::int64_t segmentsPerRow;
  std::int64_t items;  // nz * ny * segmentsPerRow

  explicit Layout(const Dims& d)
      : dims(d),
        segmentsPerRow((d[0] + kSegment - 1) / kSegment),
        items(d[2] * d[1] * segmentsPerRow) {}

  /// Voxel offset where item t starts (t == items gives the voxel count).
  std::int64_t voxelOffset(std::int64_t t) const {
    return (t / segmentsPerRow) * dims[0] + (t % segmentsPerRow) * kSegment;
  }
  /// Items per chunk so a chunk holds at most maxBytes of voxels (at least one item).
  std::int64_t itemsPerChunk(std::size_t voxelBytes, std::uint64_t maxBytes) const {
    const auto segmentBytes = static_cast<std::uint64_t>(std::min(dims[0], kSegment)) * voxelBytes;
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(maxBytes / segmentBytes));
  }
};

/// Generates items [t0, t1) into out (the voxel at layout.voxelOffset(t0) goes to out[0]).
void generateItems(const Field& field, const Layout& layout, VoxelType type, std::int64_t t0,
                   std::int64_t t1, std::uint8_t* out) {
  if (t1 <= t0) return;
  // Plain variables, not a structured binding: clang 14 cannot capture those in a lambda.
  const std::int64_t nx = layout.dims[0], ny = layout.dims[1], nz = layout.dims[2];
  const std::int64_t base = layout.voxelOffset(t0);
  // Enough items per task to amortise the scratch setup on tiny rows.
  const std::int64_t grain = std::max<std::int64_t>(1, 2048 / std::min(nx, kSegment));
  dispatchVoxelType(type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(t0, t1, grain),
                      [&](const tbb::blocked_range<std::int64_t>& range) {
                        double xs[kSegment];
                        double values[kSegment];
                        for (std::int64_t t = range.begin(); t < range.end(); ++t) {
                          const std::int64_t row = t / layout.segmentsPerRow;
                          const std::int64_t x0 = (t % layout.segmentsPerRow) * kSegment;
                          const std::int64_t count = std::min(kSegment, nx - x0);
                          for (std::int64_t i = 0; i < count; ++i) xs[i] = coordinate(x0 + i, nx);
                          field.row(xs, count, coordinate(row % ny, ny), coordinate(row / ny, nz),
                                    values);
                          std::uint8_t* dst = out + (layout.voxelOffset(t) - base) * sizeof(T);
                          for (std::int64_t i = 0; i < count; ++i) {
                            const T v = quantize<T>(values[i]);
                            std::memcpy(dst + i * sizeof(T), &v, sizeof(T));
                          }
                        }
                      });
  });
}

/// Converts little-endian file order in place on big-endian hosts.
void toLittleEndian(std::uint8_t* data, std::size_t bytes, std::size_t voxelBytes) {
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i + voxelBytes <= bytes; i += voxelBytes)
      std::reverse(data + i, data + i + voxelBytes);
  } else {
    (void)data;
    (void)bytes;
    (void)voxelBytes;
  }
}

constexpr std::uint64_t kMaxSlabBytes = std::uint64_t{64} << 20;
/// Slabs are also capped at 1/kMinSlabs of the volume so progress moves in visible steps.
constexpr std::int64_t kMinSlabs = 16;

std::int64_t slabItems(const Layout& layout, VoxelType type) {
  const std::int64_t byBytes = layout.itemsPerChunk(voxelSize(type), kMaxSlabBytes);
  const std::int64_t byCount = (layout.items + kMinSlabs - 1) / kMinSlabs;
  return std::max<std::int64_t>(1, std::min(byBytes, byCount));
}

}  // namespace

const char* proceduralKindName(ProceduralKind kind) {
  switch (kind) {
    case ProceduralKind::MarschnerLobb:
      return "marschner-lobb";
    case ProceduralKind::Sphere:
      return "sphere";
    case ProceduralKind::Shells:
      return "shells";
    case ProceduralKind::Potential:
      return "potential";
    case ProceduralKind::Turbulence:
      return "turbulence";
    case ProceduralKind::MixingLayer:
      return "mixing-layer";
  }
  return "?";
}

namespace {
constexpr std::array kAllKinds{ProceduralKind::MarschnerLobb, ProceduralKind::Sphere,
                               ProceduralKind::Shells,        ProceduralKind::Potential,
                               ProceduralKind::Turbulence,    ProceduralKind::MixingLayer};
}  // namespace

std::vector<std::string> proceduralKindNames() {
  std::vector<std::string> names;
  for (ProceduralKind k : kAllKinds) names.emplace_back(proceduralKindName(k));
  return names;
}

ProceduralKind parseProceduralKind(const std::string& name) {
  for (ProceduralKind k : kAllKinds)
    if (name == proceduralKindName(k)) return k;
  std::string list;
  for (ProceduralKind k : kAllKinds) {
    if (!list.empty()) list += ", ";
    list += proceduralKindName(k);
  }
  fail("unknown volume kind '", name, "', must be one of: ", list);
}

double proceduralValue(ProceduralKind kind, double x, double y, double z, std::uint64_t seed) {
  const Field field(kind, seed);
  double v = 0.0;
  field.row(&x, 1, y, z, &v);
  return v;
}

void generateSlices(ProceduralKind kind, const Dims& dims, VoxelType type, std::int64_t z0,
                    std::int64_t z1, void* out, std::uint64_t seed) {
  checkedVolumeBytes(dims, voxelSize(type), "generated volume");
  if (z0 < 0 || z1 < z0 || z1 > dims[2])
    fail("generated volume: slices [", z0, ", ", z1, ") are outside [0, ", dims[2], ")");
  if (z1 == z0) return;
  if (!out) fail("generated volume: no output buffer");
  const Layout layout(dims);
  const std::int64_t itemsPerSlice = dims[1] * layout.segmentsPerRow;
  generateItems(Field(kind, seed), layout, type, z0 * itemsPerSlice, z1 * itemsPerSlice,
                static_cast<std::uint8_t*>(out));
}

Volume generateVolume(ProceduralKind kind, const Dims& dims, VoxelType type, std::uint64_t seed,
                      const Progress& progress) {
  Volume volume(dims, type);
  const Layout layout(dims);
  const Field field(kind, seed);
  const std::int64_t chunk = progress ? slabItems(layout, type) : layout.items;
  const std::size_t voxelBytes = voxelSize(type);
  for (std::int64_t t0 = 0; t0 < layout.items; t0 += chunk) {
    const std::int64_t t1 = std::min(layout.items, t0 + chunk);
    const auto offset = static_cast<std::size_t>(layout.voxelOffset(t0)) * voxelBytes;
    generateItems(field, layout, type, t0, t1, volume.data() + offset);
    if (progress && !progress(static_cast<double>(t1) / static_cast<double>(layout.items)))
      fail("generation cancelled");
  }
  volume.finalize();
  volume.source =
      format("generated:", proceduralKindName(kind), ":", dims[0], "x", dims[1], "x", dims[2]);
  return volume;
}

void generateSlabs(ProceduralKind kind, const Dims& dims, VoxelType type, std::uint64_t seed,
                   const std::function<void(const void*, std::size_t)>& sink,
                   const Progress& progress) {
  checkedVolumeBytes(dims, voxelSize(type), "generated volume");
  const Layout layout(dims);
  const Field field(kind, seed);
  const std::size_t voxelBytes = voxelSize(type);
  const std::int64_t chunk = slabItems(layout, type);
  // Each item holds at most min(nx, kSegment) voxels.
  std::vector<std::uint8_t> buffer(static_cast<std::size_t>(std::min(chunk, layout.items)) *
                                   static_cast<std::size_t>(std::min(dims[0], kSegment)) *
                                   voxelBytes);
  for (std::int64_t t0 = 0; t0 < layout.items; t0 += chunk) {
    const std::int64_t t1 = std::min(layout.items, t0 + chunk);
    const auto bytes =
        static_cast<std::size_t>(layout.voxelOffset(t1) - layout.voxelOffset(t0)) * voxelBytes;
    generateItems(field, layout, type, t0, t1, buffer.data());
    toLittleEndian(buffer.data(), bytes, voxelBytes);
    sink(buffer.data(), bytes);
    if (progress && !progress(static_cast<double>(t1) / static_cast<double>(layout.items)))
      fail("generation cancelled");
  }
}

Volume builtinSampleVolume() {
  Volume v = generateVolume(ProceduralKind::Potential, {128, 128, 128}, VoxelType::Float32);
  v.source = "built-in sample: potential of point charges, 128^3";
  return v;
}

}  // namespace voxplore
