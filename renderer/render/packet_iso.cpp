// The isosurface's hits of a packet (render/packet_tracer.h, docs/rendering-model.md, section
// 11): each traced ray's crossing bisected to the hit, lit in the surface's colour.
#include "render/packet_tracer.h"

namespace voxplore {

// The crossing segments the kernel found bisected side by side (isoRefine), each hit lit with
// c(V).
void shadeIsosurface(const FrameContext& ctx, Packet& p) {
  const MarchParams& m = ctx.march;
  IsoBrackets b;
  int ray[kPacketRays];
  for (int r = 0; r < p.count; ++r) {
    const std::int32_t k = p.reduced.crossing[r];
    if (k <= 0) continue;  // (no crossing: the pixel stays clear)
    const int i = b.count++;
    ray[i] = r;
    const float j = p.rays.jitter[r];
    b.lo[i] = sampleTau(m, r, k - 1, j);
    b.hi[i] = sampleTau(m, r, k, j);
    float q[3];
    for (int a = 0; a < 3; ++a) {
      b.o[a][i] = p.rays.o[a][r];
      b.d[a][i] = p.rays.dir[a][r];
      q[a] = b.o[a][i] + b.lo[i] * b.d[a][i];
    }
    b.before[i] = sampleField(m, q, nullptr) >= m.isoValue ? 1 : 0;
  }
  if (b.count == 0) return;
  // Lanes past the last bracket compute on defined values.
  for (int i = b.count; i < kPacketRays; ++i) {
    b.lo[i] = b.hi[i] = 0.0f;
    b.before[i] = 0;
    for (int a = 0; a < 3; ++a) b.o[a][i] = b.d[a][i] = 0.0f;
  }
  ctx.isoRefine(m, b, ctx.isoTolerance);
  for (int i = 0; i < b.count; ++i) {
    const int r = ray[i];
    float c[3] = {ctx.isoColor[0], ctx.isoColor[1], ctx.isoColor[2]};
    const float g[3] = {b.g[0][i], b.g[1][i], b.g[2][i]};
    const float w[3] = {p.rays.w[0][r], p.rays.w[1][r], p.rays.w[2][r]};
    if (m.lighting != LightingMode::Off) lightColor(m, g, w, c);
    for (int ch = 0; ch < 3; ++ch) p.rays.rgba[ch][r] = ctx.isoOpacity * c[ch];
    p.rays.rgba[3][r] = ctx.isoOpacity;
  }
}

}  // namespace voxplore
