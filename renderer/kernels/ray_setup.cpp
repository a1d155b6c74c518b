#include "kernels/ray_setup.h"

#include <algorithm>

namespace voxplore {

void raySetupScalar(const RaySetupParams& s, int x0, int y, RayRow* row) {
  const glm::dvec3 lo(s.boxMin[0], s.boxMin[1], s.boxMin[2]),
      hi(s.boxMax[0], s.boxMax[1], s.boxMax[2]);
  const glm::dvec3 origin(s.origin[0], s.origin[1], s.origin[2]);
  const glm::dvec3 invS(s.invSpacing[0], s.invSpacing[1], s.invSpacing[2]);
  for (int i = 0; i < kRowRays; ++i) {
    const Ray ray = pixelRay(s.camera, s.frame, x0 + i, y, s.width, s.height);
    double t0, t1;
    row->hit[i] = 0;
    if (!intersectBox(ray, lo, hi, &t0, &t1)) continue;
    t0 = std::max(t0, 0.0);
    if (!(t1 > t0)) continue;
    row->hit[i] = 1;
    row->t0[i] = t0;
    row->t1[i] = t1;
    // Rebase: tau = t - t0, so single precision keeps its digits for distant eyes.
    const glm::dvec3 q = (ray.origin + t0 * ray.direction - origin) * invS;
    const glm::dvec3 d = ray.direction * invS;
    const glm::dvec3 e = (ray.origin - origin) * invS;
    for (int a = 0; a < 3; ++a) {
      row->eye[a][i] = e[a];
      row->invDir[a][i] = 1.0 / d[a];
      row->o[a][i] = static_cast<float>(q[a]);
      row->dir[a][i] = static_cast<float>(d[a]);
      row->w[a][i] = static_cast<float>(ray.direction[a]);
      row->inv[a][i] = 1.0f / row->dir[a][i];
    }
    row->len[i] = static_cast<float>(t1 - t0);
  }
}

}  // namespace voxplore
