// `voxplore info`: what a file holds (its volume, HDF5 datasets, NetCDF variables, DICOM series,
// time steps, channels, orientation) as text or one JSON object.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>

#include "bvh/bvh.h"
#include "cli_commands.h"
#include "cli_dicom.h"
#include "cli_time.h"
#include "core/error.h"
#include "core/orientation.h"
#include "core/timing.h"
#include "io/file_util.h"
#include "io/hdf5_reader.h"
#include "io/netcdf.h"
#include "io/volume_io.h"
#include "io/vtk.h"
#include "progress_bar.h"
#include "render/fast_renderer.h"

namespace voxplore::cli {

namespace {

/// What Voxplore allocates to show `v`: its voxels unless mapped from the file, the BVH and the
/// tables (what the memory budget counts).
std::uint64_t allocatedBytes(const Volume& v) {
  return (v.mapped() ? 0 : v.bytes()) + rendererBytesFor(v.dims());
}

const char* kInfoHelp =
    "Usage: voxplore info FILE [--raw DIMS:TYPE[:SPACING]] [--dataset /path] [--series UID|N]\n"
    "                          [--time T] [--channel N] [--json]\n"
    "\n"
    "Prints dims, voxel type, spacing, origin, value range, NaN count, memory, compression, the\n"
    "data files a header names, the orientation, and a histogram summary. For an\n"
    "HDF5 file without --dataset, lists its 3D and 4D (time, z, y, x) datasets, and for a NetCDF\n"
    "file its 3D and 4D variables, with their time steps; for a VTK file, its encoding and\n"
    "arrays. For DICOM (a\n"
    "folder, DICOMDIR or one file of a series) with several series and no --series, lists them\n"
    "(patient, study, description, modality, dims, slices, orientation). For a time series\n"
    "(numbered files such as step_0000.nrrd, a folder of them, a 4D file, or a DICOM series\n"
    "with temporal positions), the step count\n"
    "and pattern; every step must match step 0's dims, type and spacing.\n"
    "  --raw 256x256x108:int16le:0.957,0.957,1.5   describe a headerless raw file\n"
    "  --dataset /group/name                        the HDF5 dataset (VTK: array; NetCDF:\n"
    "                                               variable) to read\n"
    "  --series UID|N                               the DICOM series: its UID or its index\n"
    "  --time T                                     describe time step T of a series (default:\n"
    "                                               the file given, or step 0)\n"
    "  --channel N                                  a multi-channel TIFF's channel (default 0)\n"
    "  --json                                       print one JSON object\n";

/// Percentile of the histogram's value distribution.
double histogramPercentile(const Histogram& h, double p) {
  std::uint64_t total = 0;
  for (auto c : h.counts) total += c;
  if (total == 0) return h.lo;
  const double target = p * double(total);
  std::uint64_t acc = 0;
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    acc += h.counts[i];
    if (double(acc) >= target)
      return h.lo + (h.hi - h.lo) * (double(i) + 0.5) / double(h.counts.size());
  }
  return h.hi;
}

/// A VTK file's encoding and arrays, for info; nothing for other formats.
std::optional<VtkDescription> vtkDescription(const std::string& path, const Args& args) {
  std::error_code ec;
  if (args.has("--raw") || std::filesystem::is_directory(path, ec)) return std::nullopt;
  const VolumeFormat f = detectVolumeFormat(path, false);
  if (f == VolumeFormat::VtkLegacy) return describeVtkLegacy(path, args.get("--dataset"));
  if (f == VolumeFormat::VtkImageData) return describeVti(path, args.get("--dataset"));
  return std::nullopt;
}

void printVtkDescription(const VtkDescription& d, std::ostream& out) {
  out << "  encoding  " << d.encoding << "\n  arrays   ";
  for (std::size_t i = 0; i < d.arrays.size(); ++i) {
    const VtkArray& a = d.arrays[i];
    out << (i ? ", " : " ") << (a.onPoints ? "" : "cells: ") << a.name << " (" << a.type
        << (a.components != 1 ? format(" x", a.components) : "")
        << (a.onPoints && a.name == d.array ? ", read" : "") << ")";
  }
  out << "\n";
}

nlohmann::json vtkJson(const VtkDescription& d) {
  nlohmann::json arrays = nlohmann::json::array();
  for (const auto& a : d.arrays)
    arrays.push_back({{"name", a.name},
                      {"type", a.type},
                      {"components", a.components},
                      {"on", a.onPoints ? "points" : "cells"}});
  return {{"encoding", d.encoding}, {"array", d.array}, {"arrays", arrays}};
}

/// A NetCDF file's volume variables, for info without --dataset.
void printNetcdfVariables(const std::string& path, bool json, std::ostream& out) {
  const auto list = listNetcdfVariables(path);
  if (json) {
    nlohmann::json j;
    j["file"] = path;
    j["format"] = "NetCDF";
    j["variables"] = nlohmann::json::array();
    for (const auto& v : list)
      j["variables"].push_back({{"name", v.name},
                                {"dims", {v.dims[0], v.dims[1], v.dims[2]}},
                                {"dimensions", v.dimensions},
                                {"time_steps", v.timeSteps},
                                {"type", v.type},
                                {"packed", v.packed},
                                {"compressed", v.compressed}});
    out << j.dump(2) << "\n";
    return;
  }
  if (list.empty()) {
    out << baseName(path)
        << ": NetCDF file with no volume variable (a volume is a numeric variable of 3 "
           "dimensions, z, y and x, or 4 with time first)\n";
    return;
  }
  out << baseName(path) << ": NetCDF file with " << list.size() << " volume variable"
      << (list.size() == 1 ? "" : "s") << " (choose one with --dataset)\n";
  for (const auto& v : list)
    out << "  " << v.name << "  " << v.dims[0] << " x " << v.dims[1] << " x " << v.dims[2] << "  "
        << v.type << "  (" << v.dimensions << ")"
        << (std::count(v.dimensions.begin(), v.dimensions.end(), ',') == 3
                ? format("  ", v.timeSteps, " time step", v.timeSteps == 1 ? "" : "s")
                : "")
        << (v.packed ? "  packed" : "") << (v.compressed ? "  deflate" : "") << "\n";
}

}  // namespace

int cmdInfo(const std::vector<std::string>& argv, std::ostream& out) {
  if (wantsHelp(argv)) {
    out << kInfoHelp;
    return 0;
  }
  Args args(argv, "info", {"--raw", "--dataset", "--series", "--time", "--channel"}, {"--json"});
  if (args.positional().size() != 1)
    fail("voxplore info: give exactly one FILE (see voxplore info --help)");
  const std::string path = args.positional()[0];
  const bool json = args.has("--json");
  if (!args.has("--raw") && !args.has("--dataset") &&
      detectVolumeFormat(path, false) == VolumeFormat::Hdf5) {
    const auto list = listHdf5Datasets(path);
    if (json) {
      nlohmann::json j;
      j["file"] = path;
      j["format"] = "HDF5";
      j["datasets"] = nlohmann::json::array();
      for (const auto& d : list)
        j["datasets"].push_back({{"path", d.path},
                                 {"dims", {d.dims[0], d.dims[1], d.dims[2]}},
                                 {"time_steps", d.timeSteps},
                                 {"type", d.type},
                                 {"chunked", d.chunked},
                                 {"compression", d.compression}});
      out << j.dump(2) << "\n";
    } else {
      const bool any4d = std::any_of(list.begin(), list.end(),
                                     [](const Hdf5DatasetInfo& d) { return d.rank == 4; });
      if (list.empty())
        out << baseName(path)
            << ": HDF5 file with no volume dataset (a numeric dataset of 3 dimensions, z, y and "
               "x, or 4 with time first)\n";
      else
        out << baseName(path) << ": HDF5 file with " << list.size()
            << (any4d ? " volume dataset" : " 3D dataset") << (list.size() == 1 ? "" : "s")
            << " (choose one with --dataset)\n";
      for (const auto& d : list)
        out << "  " << d.path << "  " << d.dims[0] << " x " << d.dims[1] << " x " << d.dims[2]
            << "  " << d.type
            << (d.rank == 4 ? format("  (time, z, y, x)  ", d.timeSteps, " time step",
                                     d.timeSteps == 1 ? "" : "s")
                            : "")
            << (d.chunked ? "  chunked" : "") << (d.compression.empty() ? "" : "  " + d.compression)
            << "\n";
    }
    return 0;
  }
  if (!args.has("--raw") && !args.has("--dataset") &&
      detectVolumeFormat(path, false) == VolumeFormat::Netcdf) {
    printNetcdfVariables(path, json, out);
    return 0;
  }
  std::optional<DicomSeries> dicom;
  if (!args.has("--raw") && detectVolumeFormat(path, false) == VolumeFormat::Dicom) {
    const auto list = listDicomSeries(path);
    const DicomSeries* chosen = findDicomSeries(list, args.get("--series"));
    if (!chosen && !args.has("--series")) {
      printDicomListing(path, list, json, out);
      return 0;
    }
    if (chosen) dicom = *chosen;  // else loadVolume names the series it cannot find
  }
  LoadOptions o = loadOptionsFrom(args);
  // A series: its steps, each checked against step 0 before any voxels are read.
  const TimeSeriesInfo series = describeTimeSeries(path, o);
  checkTimeSeriesSteps(path, o);
  const std::size_t step = shownStep(series, o.time);
  ProgressBar bar("loading");
  o.progress = bar.callback();
  const auto t = Clock::now();
  const Volume v = loadVolume(path, o);
  // What opening it takes must fit the memory budget, as the window and render would ask.
  checkRendererBudget(v);
  const double loadMs = msSince(t);
  const Histogram h = v.histogram(256);
  const auto& d = v.dims();
  const std::optional<VtkDescription> vtk = vtkDescription(path, args);
  // What the header says beyond the volume: compression, data files, an unapplied direction.
  const VolumeHeader header = probeVolume(path, o);
  if (json) {
    nlohmann::json j;
    j["file"] = path;
    j["format"] = volumeFormatName(detectVolumeFormat(path, args.has("--raw")));
    j["dims"] = {d[0], d[1], d[2]};
    j["type"] = voxelTypeName(v.type());
    j["spacing"] = {v.spacing().x, v.spacing().y, v.spacing().z};
    j["origin"] = {v.origin().x, v.origin().y, v.origin().z};
    j["min"] = v.minValue();
    j["max"] = v.maxValue();
    j["nonFinite"] = v.nonFiniteCount();
    j["bytes"] = v.bytes();
    j["mapped"] = v.mapped();
    j["bvh_bytes"] = Bvh::bytesFor(d, kDefaultLeafSize);
    j["tables_bytes"] = rendererBytesFor(d) - Bvh::bytesFor(d, kDefaultLeafSize);
    j["allocated_bytes"] = allocatedBytes(v);
    j["memory_budget_bytes"] = memoryBudget();
    j["histogram"] = {{"bins", h.counts.size()},
                      {"lo", h.lo},
                      {"hi", h.hi},
                      {"p01", histogramPercentile(h, 0.01)},
                      {"p50", histogramPercentile(h, 0.5)},
                      {"p99", histogramPercentile(h, 0.99)},
                      {"counts", h.counts}};
    j["notes"] = v.notes();
    j["compressed"] = header.compressed;
    if (!header.dataFiles.empty()) j["data_files"] = header.dataFiles;
    if (v.oriented()) {
      j["direction"] = nlohmann::json::array();
      for (int a = 0; a < 3; ++a)
        j["direction"].push_back({v.direction()[a].x, v.direction()[a].y, v.direction()[a].z});
    }
    if (v.patientAxes() != PatientAxes::None) j["patient_axes"] = patientAxesName(v.patientAxes());
    j["time_steps"] = header.timeSteps;
    if (!header.channels.empty()) {
      j["channels"] = header.channels;
      j["channel"] = header.channel;
    }
    j["load_ms"] = loadMs;
    j["time"] = timeSeriesJson(series, step);
    if (vtk) j.update(vtkJson(*vtk));
    if (dicom) j["dicom"] = dicomSeriesJson(*dicom);
    out << j.dump(2) << "\n";
    return 0;
  }
  out << std::setprecision(6);
  out << baseName(path) << " (" << volumeFormatName(detectVolumeFormat(path, args.has("--raw")))
      << ")\n"
      << "  dims      " << d[0] << " x " << d[1] << " x " << d[2] << "  (" << v.voxelCount()
      << " voxels)\n"
      << "  type      " << voxelTypeName(v.type()) << "\n"
      << "  spacing   " << v.spacing().x << ", " << v.spacing().y << ", " << v.spacing().z << "\n"
      << "  origin    " << v.origin().x << ", " << v.origin().y << ", " << v.origin().z << "\n"
      << "  range     " << v.minValue() << " to " << v.maxValue() << "\n"
      << "  NaN/Inf   " << v.nonFiniteCount() << "\n"
      << "  memory    " << formatBytes(double(v.bytes()))
      << (v.mapped() ? " of voxels mapped from the file" : " of voxels") << " + "
      << formatBytes(double(Bvh::bytesFor(d, kDefaultLeafSize))) << " BVH + "
      << formatBytes(double(rendererBytesFor(d) - Bvh::bytesFor(d, kDefaultLeafSize)))
      << " tables (" << formatBytes(double(allocatedBytes(v))) << " of the "
      << formatBytes(double(memoryBudget())) << " budget)\n";
  printTimeSeries(series, step, out);
  if (vtk) printVtkDescription(*vtk, out);
  if (!header.channels.empty()) {
    out << "  channels ";
    for (std::size_t c = 0; c < header.channels.size(); ++c)
      out << (c ? ", " : " ") << c << (header.channels[c].empty() ? "" : " " + header.channels[c])
          << (c == header.channel ? " (read)" : "");
    out << "\n";
  }
  if (dicom) printDicomSeries(*dicom, out);
  if (header.compressed) out << "  compressed yes\n";
  if (!header.dataFiles.empty()) out << "  data      " << header.dataFiles << "\n";
  if (v.oriented() || v.patientAxes() != PatientAxes::None)
    out << "  axes      " << describeOrientation(v) << "\n";
  out << "  histogram 1% " << histogramPercentile(h, 0.01) << ", median "
      << histogramPercentile(h, 0.5) << ", 99% " << histogramPercentile(h, 0.99) << "\n";
  // A one-line sparkline of the log histogram.
  {
    const char* levels[] = {" ", "▁", "▂", "▃", "▄", "▅", "▆", "▇", "█"};
    std::vector<double> cols(64, 0.0);
    for (std::size_t i = 0; i < h.counts.size(); ++i)
      cols[i * 64 / h.counts.size()] += double(h.counts[i]);
    double peak = 0;
    for (double& c : cols) peak = std::max(peak, c = std::log1p(c));
    out << "            ";
    for (double c : cols) out << levels[peak > 0 ? static_cast<int>(std::round(c / peak * 8)) : 0];
    out << "\n";
  }
  for (const auto& n : v.notes()) out << "  note      " << n << "\n";
  for (const auto& n : series.notes) out << "  note      " << n << "\n";
  return 0;
}
}  // namespace voxplore::cli
