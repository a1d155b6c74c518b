// Writes the fuzz targets' seed corpora: `fuzz_make_seeds tests/fuzz/corpus`. The committed
// corpus came from this program (plus inputs libFuzzer found that add coverage); rerun it when
// a format gains a feature worth seeding.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/transfer_function.h"
#include "dicom_writer.h"
#include "sample_files.h"
#include "session/session.h"

namespace fs = std::filesystem;

namespace {
void writeDicomSeeds(const fs::path& dir);

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}
/// DICOM seeds for fuzz_dicom: a CT slice (12 bits, HU rescale), every compressed syntax GDCM
/// writes, and an enhanced multi-frame object.
void writeDicomSeeds(const fs::path& dir) {
  using voxplore::test::DicomSpec;
  fs::create_directories(dir);
  DicomSpec s;
  s.isSigned = false;
  s.bitsStored = 12;
  s.slope = 1;
  s.intercept = -1024;
  for (int i = 0; i < s.columns * s.rows; ++i) s.values.push_back(i * 37 % 4096);
  voxplore::test::writeDicom((dir / "ct.dcm").string(), s);
  DicomSpec big = s;  // JPEG 2000 needs at least 32 x 32 pixels
  big.columns = 32;
  big.rows = 32;
  big.values.clear();
  for (int i = 0; i < 32 * 32; ++i) big.values.push_back(i * 37 % 4096);
  const std::pair<const char*, const char*> syntaxes[] = {
      {"jpeg-lossless", "1.2.840.10008.1.2.4.70"},
      {"jpeg-ls", "1.2.840.10008.1.2.4.80"},
      {"jpeg2000", "1.2.840.10008.1.2.4.90"},
      {"rle", "1.2.840.10008.1.2.5"},
      {"deflate", "1.2.840.10008.1.2.1.99"}};
  for (const auto& [name, uid] : syntaxes) {
    const std::string path = (dir / (std::string(name) + ".dcm")).string();
    voxplore::test::writeDicom(path, big);
    voxplore::test::recompressDicom(path, uid);
  }
  DicomSpec multi = s;
  multi.frames = 3;
  multi.values.clear();
  for (int f = 0; f < 3; ++f) {
    multi.framePositions.push_back({0, 0, 2.0 - f});
    for (int i = 0; i < s.columns * s.rows; ++i) multi.values.push_back(f * 100 + i);
  }
  voxplore::test::writeDicom((dir / "enhanced.dcm").string(), multi);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace voxplore;
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds CORPUS_DIR\n";
    return 2;
  }
  const fs::path root(argv[1]);
  writeDicomSeeds(root / "dicom");
  const fs::path scratch = fs::temp_directory_path() / "voxplore-seeds";
  fs::create_directories(scratch);
  for (const auto& f : test::sampleFiles(scratch)) {
    const std::string ext = fs::path(f.name).extension().string();
    if (ext == ".nrrd") put(root / "nrrd", f.name, f.bytes);
    if (ext == ".h5") put(root / "hdf5", f.name, f.bytes);
    if (ext == ".mha") put(root / "mhd", f.name, f.bytes);
    if (ext == ".nc") put(root / "netcdf", f.name, f.bytes);
    if (ext == ".tif") put(root / "tiff", f.name, f.bytes);
    if (ext == ".raw") put(root / "raw", f.name, f.raw + "\n" + f.bytes);
    // fuzz_vtk's first byte picks the form: even .vtk, odd .vti.
    if (ext == ".vtk") put(root / "vtk", f.name, std::string(1, '\0') + f.bytes);
    if (ext == ".vti") put(root / "vtk", f.name, std::string(1, '\1') + f.bytes);
    if (f.name.find(".nii") != std::string::npos) {
      // fuzz_nifti's first byte picks the form: 0 .nii, 1 .nii.gz, 2 .hdr/.img.
      if (ext == ".nii") {
        put(root / "nifti", "form0-" + f.name, std::string(1, '\0') + f.bytes);
        put(root / "nifti", "form1-" + f.name, std::string(1, '\1') + f.bytes);
        std::string pair = f.bytes;
        pair[344 + 1] = 'i';  // "ni1": a header with a separate image
        put(root / "nifti", "form2-" + f.name, std::string(1, '\2') + pair);
      }
    }
  }
  // MetaImage headers naming the data files fuzz_mhd writes beside them (copies of the input),
  // whose last bytes are the voxels (HeaderSize = -1).
  const std::string mhd = "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nHeaderSize = -1\n";
  const std::string voxels(60, '\x11');
  put(root / "mhd", "detached.mha",
      mhd + "ElementType = MET_UCHAR\nElementDataFile = in.raw\n" + voxels);
  put(root / "mhd", "list.mha",
      mhd + "ElementType = MET_UCHAR\nElementDataFile = LIST 2D\nin0.raw\nin1.raw\nin2.raw\n" +
          voxels);
  put(root / "mhd", "pattern.mha",
      mhd +
          "BinaryDataByteOrderMSB = True\nElementType = MET_SHORT\nElementDataFile = in%d.raw 0 2 "
          "1\n" +
          voxels + voxels);
  put(root / "raw", "u8.txt", "4x4x4:uint8\n" + std::string(64, 'x'));
  put(root / "raw", "f64.txt", "2x2x2:float64be:1e-3,2,3e4\n" + std::string(64, '\0'));

  // Transfer functions: every preset, and one with a reference length.
  for (const auto& name : presetNames())
    put(root / "tf", name + ".json", toJson(preset(name, -100, 1000)).dump(1));
  TransferFunction step;
  step.opacity = {{0, 0}, {10, 0}, {10, 1}, {20, 1}};
  step.color = {{0, {1, 0, 0}}, {20, {0, 0, 1}}};
  step.referenceLength = 0.25;
  put(root / "tf", "step.json", toJson(step).dump());

  // Sessions: the default one, a lit orthographic one with a raw volume, an HDF5 one.
  Session s;
  s.volume.path = "brain.nrrd";
  s.frame.tf = preset("mri-brain", 0, 255);
  put(root / "session", "default.voxplore", toJson(s).dump(2));
  s.volume.path = "ct.raw";
  s.volume.raw = parseRawDescriptor("256x256x108:int16le:0.957,0.957,1.5");
  s.volume.origin = glm::dvec3(1, 2, 3);
  s.frame.camera.projection = Projection::Orthographic;
  s.frame.lighting.mode = LightingMode::Diffuse;
  s.frame.sampling.preIntegration = true;
  s.frame.sampling.rda = 0.01;
  s.frame.sampling.dtMin = 0.1;
  s.frame.sampling.dtMax = 2;
  s.background = glm::dvec4(0.1, 0.2, 0.3, 1);
  put(root / "session", "raw-ortho.voxplore", toJson(s).dump(2));
  s = Session();
  s.volume.path = "cells.h5";
  s.volume.dataset = "/exported/data";
  s.renderer = RendererKind::Reference;
  nlohmann::json j = toJson(s);
  j["future"] = {{"key", 1}};
  put(root / "session", "hdf5-unknown-key.voxplore", j.dump());

  // Command lines (one argument per line), as users' scripts write them.
  put(root / "cli", "basic.txt", "brain.nii.gz\n-o\nout.png\n");
  put(root / "cli", "full.txt",
      "brain.nii.gz\n-o\nout.exr\n--size\n640x480\n--orbit\n30,20,500\n--projection\northographic\n"
      "--step\n0.25\n--lighting\ndiffuse\n--early-termination\n0.01\n--threads\n2\n--background\n"
      "0.1,0.2,0.3\n--leaf-size\n4\n--kernel\nscalar\n--delta-p\n0.001\n--pre-integration\n"
      "--differential\n0.01,0.1,2\n--repeat\n3\n--memory-budget\n512M\n");
  put(root / "cli", "quality.txt",
      "x.nrrd\n--output\nx.png\n--quality\nhigh\n--preset\nct-bone\n--simd\nSSE4\n");
  put(root / "cli", "session.txt",
      "--session\ns.voxplore\n-o\nx.tif\n--renderer\nreference\n--no-bvh\n--stats\n");
  fs::remove_all(scratch);
  std::cout << "seeds written to " << root << "\n";
  return 0;
}
