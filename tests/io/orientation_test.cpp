// Orientation (docs/rendering-model.md, section 1): every reader places each voxel at the world
// position its file gives, through axis flips and a rotation, and refuses sheared grids.
#include "core/orientation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <sstream>
#include <string>

#include "core/error.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "io/volume_ops.h"
#include "metaimage_writer.h"
#include "nifti_writer.h"
#include "test_util.h"
#include "vtk_writer.h"

namespace voxplore {
namespace {

using test::TempDir;

constexpr Dims kDims{5, 4, 3};

/// Voxel values 0..59: each voxel names its index in the file.
std::string indexBytes() {
  std::string b;
  for (int n = 0; n < 60; ++n) b.push_back(static_cast<char>(n));
  return b;
}

/// A rotation by `deg` degrees about the unit axis.
glm::dmat3 rotation(glm::dvec3 axis, double deg) {
  const double a = deg * 3.141592653589793 / 180.0, c = std::cos(a), s = std::sin(a);
  axis = glm::normalize(axis);
  glm::dmat3 r;
  for (int col = 0; col < 3; ++col) {
    glm::dvec3 e(0.0);
    e[col] = 1.0;
    r[col] = e * c + glm::cross(axis, e) * s + axis * glm::dot(axis, e) * (1.0 - c);
  }
  return r;
}

/// The file's placement: voxel (i, j, k) at t + steps (i, j, k) (columns: each axis's step).
struct Placement {
  glm::dmat3 steps;
  glm::dvec3 t;
};

/// Every voxel of the loaded volume sits at the world position the file gives it, and the
/// volume's direction is a proper rotation.
void expectPlaced(const Volume& v, const Placement& p, double tol, const std::string& what) {
  ASSERT_EQ(v.dims(), kDims) << what;
  EXPECT_NEAR(glm::determinant(v.direction()), 1.0, 1e-12) << what;
  for (int a = 0; a < 3; ++a) EXPECT_GT(v.spacing()[a], 0) << what;
  int checked = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) {
        const int n = static_cast<int>(v.at(i, j, k));
        const glm::dvec3 fileIndex(n % 5, (n / 5) % 4, n / 20);
        const glm::dvec3 expected = p.t + p.steps * fileIndex;
        const glm::dvec3 frame = v.origin() + glm::dvec3(i, j, k) * v.spacing();
        const glm::dvec3 actual = v.worldPoint(frame);
        EXPECT_LE(glm::length(actual - expected), tol)
            << what << ": voxel " << n << " at (" << actual.x << ", " << actual.y << ", "
            << actual.z << "), the file says (" << expected.x << ", " << expected.y << ", "
            << expected.z << ")";
        ++checked;
      }
  EXPECT_EQ(checked, 60);
}

/// Placements every reader is tried with: axis-aligned with flips, a permutation, obliques.
std::vector<std::pair<std::string, Placement>> placements() {
  const glm::dvec3 s(0.5, 0.75, 2.0);
  auto scaled = [&](const glm::dmat3& r) {
    glm::dmat3 m = r;
    for (int a = 0; a < 3; ++a) m[a] *= s[a];
    return m;
  };
  glm::dmat3 flips(1.0);
  flips[0][0] = -1;
  flips[2][2] = -1;
  glm::dmat3 swap(0.0);  // i along y, j along x: a reflection
  swap[0][1] = 1;
  swap[1][0] = 1;
  swap[2][2] = 1;
  return {{"identity", {scaled(glm::dmat3(1.0)), {1, -2, 3}}},
          {"flips", {scaled(flips), {4, 5, -6}}},
          {"swapped axes", {scaled(swap), {0, 0, 0}}},
          {"oblique", {scaled(rotation({1, 2, 3}, 25)), {-10, 20, 30}}},
          {"oblique reflected", {scaled(rotation({0, 0, 1}, 30) * flips), {1, 1, 1}}}};
}

std::string vec(glm::dvec3 v, const char* open, const char* sep, const char* close) {
  std::ostringstream o;
  o.precision(17);
  o << open << v.x << sep << v.y << sep << v.z << close;
  return o.str();
}

TEST(Orientation, AxisAlignedFlipsLeaveTheIdentityAndMoveTheOriginAsBefore) {
  glm::dmat3 axes(1.0);
  axes[1][1] = -2.0;
  const Orientation o = orientationOf(axes, {1, 2, 3}, kDims, {1, 2, 1}, "f");
  EXPECT_FALSE(o.rotated());
  EXPECT_EQ(o.flip, (std::array<bool, 3>{false, true, false}));
  const bool flipped[3] = {false, true, false};
  EXPECT_EQ(o.origin, originAfterFlips({1, 2, 3}, kDims, {1, 2, 1}, flipped));
}

TEST(Orientation, AReflectionIsTurnedIntoARotationByOneMoreFlip) {
  glm::dmat3 swap(0.0);
  swap[0][1] = 1;
  swap[1][0] = 1;
  swap[2][2] = 1;
  const Orientation o = orientationOf(swap, {0, 0, 0}, kDims, {1, 1, 1}, "f");
  EXPECT_TRUE(o.rotated());
  EXPECT_NEAR(glm::determinant(o.direction), 1.0, 1e-15);
  EXPECT_EQ(int(o.flip[0]) + int(o.flip[1]) + int(o.flip[2]), 1);
}

TEST(Orientation, ShearedAndDegenerateGridsAreRefusedWithOneSentence) {
  glm::dmat3 shear(1.0);
  shear[1] = glm::dvec3(0.2, 1, 0);  // 11 degrees of gantry tilt
  const std::string e = test::errorOf([&] {
    orientationOf(shear, {0, 0, 0}, kDims, {1, 1, 1}, "ct.nrrd");
  });
  EXPECT_NE(e.find("ct.nrrd: axes 1 and 2 are not perpendicular"), std::string::npos) << e;
  glm::dmat3 zero(1.0);
  zero[2] = glm::dvec3(0.0);
  EXPECT_NE(test::errorOf([&] {
              orientationOf(zero, {0, 0, 0}, kDims, {1, 1, 1}, "z");
            }).find("direction of axis 3 is zero"),
            std::string::npos);
}

TEST(Orientation, VolumesRefuseADirectionThatIsNotARotation) {
  Volume v(kDims, VoxelType::UInt8);
  glm::dmat3 reflect(1.0);
  reflect[0][0] = -1;
  EXPECT_THROW(v.setDirection(reflect), Error);
  EXPECT_THROW(v.setDirection(glm::dmat3(2.0)), Error);
  v.setDirection(rotation({0, 1, 0}, 10));
  EXPECT_TRUE(v.oriented());
}

TEST(Orientation, NrrdSpaceDirectionsPlaceEveryVoxel) {
  TempDir dir;
  for (const auto& [name, p] : placements()) {
    std::string h =
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 4 3\n"
        "space: left-posterior-superior\nspace directions:";
    for (int a = 0; a < 3; ++a) h += vec(p.steps[a], " (", ",", ")");
    h += vec(p.t, "\nspace origin: (", ",", ")\nencoding: raw\n\n");
    test::writeBytes(dir.file("o.nrrd"), h + indexBytes());
    const Volume v = loadVolume(dir.file("o.nrrd"));
    expectPlaced(v, p, 1e-9, "NRRD " + name);
    EXPECT_EQ(v.patientAxes(), PatientAxes::LPS);
    const VolumeHeader header = probeVolume(dir.file("o.nrrd"));
    EXPECT_EQ(header.origin, v.origin()) << name;
    EXPECT_EQ(header.direction.has_value(), v.oriented()) << name;
    EXPECT_EQ(header.patientAxes, PatientAxes::LPS);
  }
}

TEST(Orientation, AWrittenNrrdKeepsTheRotationAndThePatientAxes) {
  TempDir dir;
  const auto p = placements()[3].second;
  std::string h =
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 4 3\nspace: RAS\n"
      "space directions:";
  for (int a = 0; a < 3; ++a) h += vec(p.steps[a], " (", ",", ")");
  h += vec(p.t, "\nspace origin: (", ",", ")\nencoding: raw\n\n");
  test::writeBytes(dir.file("o.nrrd"), h + indexBytes());
  const Volume v = loadVolume(dir.file("o.nrrd"));
  writeNrrd(v, dir.file("again.nrrd"));
  const Volume w = loadVolume(dir.file("again.nrrd"));
  expectPlaced(w, p, 1e-9, "written again");
  EXPECT_EQ(w.patientAxes(), PatientAxes::RAS);
}

TEST(Orientation, NiftiSformAndQformPlaceEveryVoxel) {
  TempDir dir;
  for (const auto& [name, p] : placements()) {
    test::NiftiHeader n;
    n.dim[1] = 5;
    n.dim[2] = 4;
    n.dim[3] = 3;
    for (int a = 0; a < 3; ++a) n.pixdim[a + 1] = static_cast<float>(glm::length(p.steps[a]));
    n.sformCode = 1;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) n.srow[r][c] = static_cast<float>(p.steps[c][r]);
      n.srow[r][3] = static_cast<float>(p.t[r]);
    }
    test::writeNifti(dir.file("o.nii"), n, indexBytes());
    const Volume v = loadVolume(dir.file("o.nii"));
    // The sform is single precision.
    expectPlaced(v, p, 1e-5, "NIfTI sform " + name);
    EXPECT_EQ(v.patientAxes(), PatientAxes::RAS);
    EXPECT_TRUE(v.notes().empty()) << v.notes()[0];
    EXPECT_EQ(probeVolume(dir.file("o.nii")).origin, v.origin()) << name;
  }
}

TEST(Orientation, ANiftiWithAShearedSformFallsBackToItsQform) {
  TempDir dir;
  test::NiftiHeader n;
  n.dim[1] = 5;
  n.dim[2] = 4;
  n.dim[3] = 3;
  n.sformCode = 1;
  n.srow[0][1] = 0.5f;  // sheared
  test::writeNifti(dir.file("shear.nii"), n, indexBytes());
  EXPECT_NE(test::errorOf([&] { loadVolume(dir.file("shear.nii")); }).find("not perpendicular"),
            std::string::npos);
  n.qformCode = 1;  // the identity quaternion, qfac 1
  test::writeNifti(dir.file("shear.nii"), n, indexBytes());
  const Volume v = loadVolume(dir.file("shear.nii"));
  EXPECT_FALSE(v.oriented());
  ASSERT_EQ(v.notes().size(), 1u);
  EXPECT_NE(v.notes()[0].find("the qform is used instead"), std::string::npos) << v.notes()[0];
}

TEST(Orientation, MetaImageTransformMatrixPlacesEveryVoxel) {
  TempDir dir;
  for (const auto& [name, p] : placements()) {
    const glm::dvec3 spacing(glm::length(p.steps[0]), glm::length(p.steps[1]),
                             glm::length(p.steps[2]));
    std::string extra = vec(spacing, "ElementSpacing = ", " ", "\n");
    extra += vec(p.t, "Offset = ", " ", "\nTransformMatrix =");
    for (int a = 0; a < 3; ++a) extra += vec(glm::normalize(p.steps[a]), " ", " ", "");
    extra += "\nAnatomicalOrientation = RAI\n";
    test::writeBytes(dir.file("o.mha"),
                     test::metaHeader("MET_UCHAR", "5 4 3", "LOCAL", extra) + indexBytes());
    const Volume v = loadVolume(dir.file("o.mha"));
    expectPlaced(v, p, 1e-9, "MetaImage " + name);
    EXPECT_EQ(v.patientAxes(), PatientAxes::LPS);
    EXPECT_TRUE(v.notes().empty());
    EXPECT_EQ(probeVolume(dir.file("o.mha")).origin, v.origin()) << name;
  }
}

TEST(Orientation, VtkImageDataDirectionPlacesEveryVoxel) {
  TempDir dir;
  for (const auto& [name, p] : placements()) {
    test::VtkGrid g;
    for (int a = 0; a < 3; ++a) {
      g.spacing[a] = glm::length(p.steps[a]);
      g.origin[a] = p.t[a];
    }
    test::VtiOptions o;
    std::ostringstream d;
    d.precision(17);
    for (int r = 0; r < 3; ++r)  // row-major
      for (int c = 0; c < 3; ++c) d << (r + c ? " " : "") << p.steps[c][r] / g.spacing[c];
    o.direction = d.str();
    test::VtkArrayData a = test::vtkRamp("v", test::vtkTypes()[0], 60);
    a.bytes = indexBytes();
    a.ascii.clear();
    std::ostringstream text;
    for (int n = 0; n < 60; ++n) text << (n ? " " : "") << n;
    a.ascii = text.str();
    test::writeBytes(dir.file("o.vti"), test::vtiFile(g, {a}, o));
    expectPlaced(loadVolume(dir.file("o.vti")), p, 1e-9, "VTK " + name);
  }
}

TEST(Orientation, PatientLabelsFollowTheAxes) {
  EXPECT_EQ(directionLabel(PatientAxes::LPS, {1, 0, 0}), "L");
  EXPECT_EQ(directionLabel(PatientAxes::RAS, {1, 0, 0}), "R");
  EXPECT_EQ(directionLabel(PatientAxes::LPS, {0, -0.9, 0.1}), "A");
  EXPECT_EQ(directionLabel(PatientAxes::RAS, {0, 0.1, -1}), "I");
  EXPECT_EQ(directionLabel(PatientAxes::None, {0, -1, 0}), "-y");
  EXPECT_EQ(patientDirection(PatientAxes::LPS, 'A'), glm::dvec3(0, -1, 0));
  EXPECT_EQ(patientDirection(PatientAxes::RAS, 'A'), glm::dvec3(0, 1, 0));
  Volume v(kDims, VoxelType::UInt8);
  EXPECT_EQ(anatomicalPlane(v, 2), "");
  v.setPatientAxes(PatientAxes::RAS);
  EXPECT_EQ(anatomicalPlane(v, 2), "axial");
  // A sagittal acquisition: index axis 2 runs left to right.
  glm::dmat3 r(glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0));
  v.setDirection(r);
  EXPECT_EQ(anatomicalPlane(v, 2), "sagittal");
  EXPECT_EQ(anatomicalPlane(v, 0), "coronal");
  const std::string d = describeOrientation(v);
  EXPECT_EQ(d.rfind("i→A  j→S  k→R  (RAS); rotated: i (0, 1, 0)", 0), 0u) << d;
}

}  // namespace
}  // namespace voxplore
