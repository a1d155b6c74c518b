// Setting up a packet's rays (render/packet_tracer.h): the pixels' rays met with the volume's box
// and rebased, their parts in the clipped region (and capped cuts), and differential sampling's
// lattice rows.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "render/packet_tracer.h"

namespace voxplore {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Each ray's part in the clipped region, found on the reference renderer's own ray (pixelRay,
/// which raySetup reproduces bit for bit) with clipInterval, rebased to tau; rays that miss the
/// region leave the packet's live set, clear. A ray that meets an opaque slice in it ends there,
/// as a clip plane would cut it (docs/rendering-model.md, section 12).
void clipRays(const FrameContext& ctx, int px0, int py0, Packet& p) {
  const FrameParams& f = *ctx.frame;
  for (int r = 0; r < p.count; ++r) {
    p.slice[r] = -1;
    const int x = px0 + p.pixel[r] % kPacket, y = py0 + p.pixel[r] / kPacket;
    const Ray ray = pixelRay(f.camera, ctx.rays.frame, x, y, f.width, f.height);
    double ta = p.t0[r], tb = p.t1[r];
    glm::dvec3 cut(0.0);
    if (ctx.clip && !clipInterval(*ctx.clip, ray, p.t0[r], p.t1[r], &ta, &tb, &cut)) {
      p.live &= ~(std::uint64_t{1} << r);
      p.clipLo[r] = kInf;
      p.clipHi[r] = -kInf;
      continue;
    }
    p.clipLo[r] = static_cast<float>(ta - p.t0[r]);
    p.clipHi[r] = ctx.clip ? static_cast<float>(tb - p.t0[r]) : kInf;  // (slices only: unclipped)
    if (ctx.capShader && cut != glm::dvec3(0.0)) {
      // A capped cut (docs/rendering-model.md, section 9): the ray ends on it where the TF
      // shows the value there.
      const float q[3] = {p.rays.o[0][r] + p.clipLo[r] * p.rays.dir[0][r],
                          p.rays.o[1][r] + p.clipLo[r] * p.rays.dir[1][r],
                          p.rays.o[2][r] + p.clipLo[r] * p.rays.dir[2][r]};
      const double v = sampleField(ctx.march, q, nullptr);
      if (const auto cap = capPixel(f.tf, *ctx.capShader, v, cut, ray.direction)) {
        for (int ch = 0; ch < 4; ++ch) p.rays.rgba[ch][r] = static_cast<float>((*cap)[ch]);
        p.live &= ~(std::uint64_t{1} << r);
        continue;
      }
    }
    double ts;
    int which;
    if (ctx.slices && firstSliceHit(*ctx.slices, *ctx.volume, ray, ta, tb, &ts, &which)) {
      p.clipHi[r] = static_cast<float>(ts - p.t0[r]);
      p.slice[r] = static_cast<std::int8_t>(which);
    }
  }
}

}  // namespace

void compositeSlices(const FrameContext& ctx, Packet& p) {
  const FrameParams& f = *ctx.frame;
  for (int r = 0; r < p.count; ++r) {
    if (p.slice[r] < 0) continue;
    // The field where the ray meets the slice, on the rebased ray as the caps sample it.
    const float q[3] = {p.rays.o[0][r] + p.clipHi[r] * p.rays.dir[0][r],
                        p.rays.o[1][r] + p.clipHi[r] * p.rays.dir[1][r],
                        p.rays.o[2][r] + p.clipHi[r] * p.rays.dir[2][r]};
    const double v = sampleField(ctx.march, q, nullptr);
    const glm::dvec3 c = sliceColorOf(f.slices.planes[std::size_t(p.slice[r])], f.tf, v);
    const float A = std::min(p.rays.rgba[3][r], 1.0f);
    for (int ch = 0; ch < 3; ++ch) p.rays.rgba[ch][r] += (1.0f - A) * static_cast<float>(c[ch]);
    p.rays.rgba[3][r] = 1.0f;
  }
}

void setupRays(const FrameContext& ctx, int px0, int py0, Packet& p, Counters& c) {
  const FrameParams& f = *ctx.frame;
  p.count = 0;
  RayRow row;
  for (int y = py0; y < std::min(py0 + kPacket, f.height); ++y) {
    ctx.raySetup(ctx.rays, px0, y, &row);
    // The row's rays that meet the box go to the packet's arrays field by field: a whole row
    // array to array, a partial one through the list of its hits (copied ray by ray across all
    // the fields it took about three times as long as field by field).
    int at[kPacket], n = 0;
    for (int i = 0; i < kPacket && px0 + i < f.width; ++i)
      if (row.hit[i]) at[n++] = i;
    const bool whole = n == kPacket;
    auto take = [&](auto* dst, const auto* src) {
      if (whole)
        std::copy_n(src, kPacket, dst);
      else
        for (int k = 0; k < n; ++k) dst[k] = src[at[k]];
    };
    const int r0 = p.count;
    p.count += n;
    c.rays += std::uint64_t(n);
    take(p.t0 + r0, row.t0);
    take(p.t1 + r0, row.t1);
    take(p.rays.len + r0, row.len);
    for (int a = 0; a < 3; ++a) {
      take(p.eye[a] + r0, row.eye[a]);
      take(p.invDir[a] + r0, row.invDir[a]);
      take(p.rays.o[a] + r0, row.o[a]);
      take(p.rays.dir[a] + r0, row.dir[a]);
      take(p.rays.w[a] + r0, row.w[a]);
      take(p.inv[a] + r0, row.inv[a]);
    }
    auto set = [&](auto* dst, auto value) { std::fill_n(dst, n, value); };
    for (int ch = 0; ch < 4; ++ch) set(p.rays.rgba[ch] + r0, 0.0f);
    set(p.rays.next + r0, 0);
    set(p.runs + r0, 0);
    set(p.lastExit + r0, -1.0f);
    set(p.lastEnd + r0, 0);
    for (int k = 0; k < n; ++k) {
      const int x = px0 + at[k];
      p.pixel[r0 + k] = (y - py0) * kPacket + at[k];
      p.rays.jitter[r0 + k] =
          f.sampling.jitter ? static_cast<float>(pixelJitter(x, y, f.sampling.jitterSeed)) : 0.0f;
    }
  }
  p.live = p.count == kPacketRays ? ~std::uint64_t{0} : (std::uint64_t{1} << p.count) - 1;
  if (ctx.clip || ctx.slices)
    clipRays(ctx, px0, py0, p);
  else
    std::fill_n(p.slice, p.count, std::int8_t{-1});
  // Lanes past the last ray are computed by whole-vector code (leafSpans): keep them defined.
  for (int r = p.count; r < kPacketRays; ++r) {
    for (int a = 0; a < 3; ++a) p.rays.o[a][r] = p.rays.dir[a][r] = p.inv[a][r] = 0.0f;
    p.rays.len[r] = p.rays.jitter[r] = 0.0f;
  }
}

void buildLattice(const Sampling& s, Packet& p, std::vector<float>& buffer) {
  auto stepAt = [&](double t) { return std::clamp(s.rda * t, s.dtMin, s.dtMax); };
  std::int64_t longest = 1;
  for (int r = 0; r < p.count; ++r) {
    std::int64_t n = 1;
    for (double t = p.t0[r] + p.rays.jitter[r] * stepAt(p.t0[r]); t < p.t1[r]; t += stepAt(t)) ++n;
    longest = std::max(longest, n);
  }
  if (longest * kPacketRays > (std::int64_t{1} << 26))
    fail("differential sampling would take ", longest, " samples on a ray; raise dtMin");
  p.latticeStride = static_cast<std::int32_t>(longest);
  buffer.resize(std::size_t(p.count) * std::size_t(longest));
  for (int r = 0; r < p.count; ++r) {
    float* row = buffer.data() + std::size_t(r) * std::size_t(longest);
    std::int64_t k = 0;
    double t = p.t0[r] + p.rays.jitter[r] * stepAt(p.t0[r]);
    for (; t < p.t1[r]; t += stepAt(t)) row[k++] = static_cast<float>(t - p.t0[r]);
    row[k++] = static_cast<float>(t - p.t0[r]);
    std::fill(row + k, row + longest, std::numeric_limits<float>::infinity());
  }
  p.lattice = buffer.data();
}

}  // namespace voxplore
