// The scalar twin of leaf_spans_simd.cpp, and the lattice's first sample at or after a time.
#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/leaf_spans.h"

namespace voxplore {

std::int32_t firstSampleAtOrAfter(float tau, float jitter, float dt) {
  if (!(tau > 0)) return 0;
  // The estimate from the lattice's formula, then the exact answer by the formula itself: a
  // step down while the sample before still lies at or after tau, a step up while this one
  // lies before it. Nothing at or beyond kMaxSampleIndex is searched (frames never get near).
  const float guess = std::ceil(tau / dt - jitter);
  if (!(guess < float(kMaxSampleIndex))) return kMaxSampleIndex;
  std::int32_t k = std::max<std::int32_t>(0, static_cast<std::int32_t>(guess));
  while (k > 0 && sampleTau(k - 1, jitter, dt) >= tau) --k;
  while (k < kMaxSampleIndex && sampleTau(k, jitter, dt) < tau) ++k;
  return k;
}

namespace {

// min and max as the SIMD twin computes them, by a select on <, so signed zeros match too.
float minOf(float a, float b) {
  return b < a ? b : a;
}
float maxOf(float a, float b) {
  return a < b ? b : a;
}

/// leafSpans' walk through a leaf's blocks for one ray that meets the leaf in [tn, tf): from
/// the block holding the point at tn, block by block, each crossing the last one plus the
/// block's width in t on the axis crossed. Trims the interval to the occupied blocks crossed
/// (widened by the margin); false when the ray crosses none.
bool trimToOccupied(const LeafOccupancy& occ, std::uint64_t mask, const float o[3],
                    const float d[3], const float iv[3], float* tn, float* tf) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int b[3], step[3];
  float next[3], delta[3];
  float margin = kInf;
  const float invSize = 1.0f / occ.size;
  for (int a = 0; a < 3; ++a) {
    const float u = std::floor(((o[a] + *tn * d[a]) - occ.origin[a]) * invSize);
    b[a] = static_cast<int>(minOf(maxOf(u, 0.0f), float(occ.blocks[a] - 1)));
    const float speed = std::fabs(iv[a]);
    margin = minOf(margin, speed);
    delta[a] = occ.size * speed;
    step[a] = d[a] > 0.0f ? 1 : (d[a] < 0.0f ? -1 : 0);
    const float plane = occ.origin[a] + float(b[a] + (d[a] > 0.0f ? 1 : 0)) * occ.size;
    next[a] = step[a] == 0 ? kInf : (plane - o[a]) * iv[a];
  }
  margin = margin * kOccupancyMargin;
  float cur = *tn, first = kInf, last = -kInf;
  bool active = true;
  const int steps = occ.blocks[0] + occ.blocks[1] + occ.blocks[2];
  for (int s = 0; s < steps && active; ++s) {
    const float exit = minOf(minOf(next[0], next[1]), next[2]);
    if ((mask >> (b[0] + 4 * b[1] + 16 * b[2])) & 1) {
      first = minOf(first, cur);
      last = maxOf(last, exit);
    }
    const int a = next[0] <= next[1] && next[0] <= next[2] ? 0 : (next[1] <= next[2] ? 1 : 2);
    b[a] += step[a];
    next[a] = next[a] + delta[a];
    cur = exit;
    active = cur < *tf && b[a] >= 0 && b[a] < occ.blocks[a];
  }
  if (active) {  // (not reached: a walk ends within the blocks' count) keep the rest
    first = minOf(first, cur);
    last = kInf;
  }
  if (first == kInf) return false;
  *tn = maxOf(*tn, first - margin);
  *tf = minOf(*tf, last + margin);
  return *tn < *tf;
}

}  // namespace

void leafSpansScalar(const MarchRays& rays, const float (*inv)[kPacketRays], int count,
                     std::uint64_t want, const float lo[3], const float hi[3],
                     const LeafOccupancy* occ, float dt, bool samples, LeafSpans* out) {
  out->hitBits = 0;
  for (int a = 0; a < 3; ++a) {
    out->boxLo[a] = std::numeric_limits<float>::infinity();
    out->boxHi[a] = -std::numeric_limits<float>::infinity();
  }
  for (int i = 0; i < count; ++i) {
    const int r = i;
    if (!((want >> i) & 1)) continue;
    float tn = 0.0f, tf = rays.len[r];
    bool parallelOutside = false;
    for (int a = 0; a < 3; ++a) {
      const float o = rays.o[a][r];
      const float d = rays.dir[a][r];
      if (d == 0.0f) {
        if (!(o >= lo[a] && o < hi[a])) parallelOutside = true;  // inside the half-open slab or not
        continue;
      }
      float t0 = (lo[a] - o) * inv[a][r], t1 = (hi[a] - o) * inv[a][r];
      if (d < 0) std::swap(t0, t1);
      tn = std::max(tn, t0);
      tf = std::min(tf, t1);
    }
    bool hit = !parallelOutside && tn < tf;
    if (hit && occ) {
      const float o[3] = {rays.o[0][r], rays.o[1][r], rays.o[2][r]};
      const float d[3] = {rays.dir[0][r], rays.dir[1][r], rays.dir[2][r]};
      const float iv[3] = {inv[0][r], inv[1][r], inv[2][r]};
      hit = trimToOccupied(*occ, occ->maskOf(r), o, d, iv, &tn, &tf);
    }
    out->tn[i] = tn;
    out->tf[i] = tf;
    if (hit) out->hitBits |= std::uint64_t{1} << i;
    if (!samples) continue;
    if (hit)
      for (int a = 0; a < 3; ++a) {
        const float q0 = rays.o[a][r] + tn * rays.dir[a][r],
                    q1 = rays.o[a][r] + tf * rays.dir[a][r];
        out->boxLo[a] = std::min({out->boxLo[a], q0, q1});
        out->boxHi[a] = std::max({out->boxHi[a], q0, q1});
      }
    out->ks[i] = hit ? firstSampleAtOrAfter(tn, rays.jitter[r], dt) : 0;
    out->ke[i] = hit ? firstSampleAtOrAfter(tf, rays.jitter[r], dt) : 0;
  }
}

}  // namespace voxplore
