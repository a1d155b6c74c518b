// Session files (`.voxplore`, docs/session-format.md): the whole state a user wants
// back. JSON, UTF-8, written atomically; unknown keys are kept as warnings, never failures.
#pragma once

#include <glm/vec4.hpp>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/raw.h"
#include "io/volume_io.h"
#include "render/frame.h"

namespace voxplore {

inline constexpr int kSessionVersion = 1;

/// Where a time series' histogram and the transfer function's value range come from.
enum class ValueRange {
  Step,      ///< the step shown (a single volume: the volume)
  AllSteps,  ///< every step of the series together (io/series_range.h)
};

struct SessionVolume {
  std::string path;                  ///< as written in the file (relative to the session's folder)
  std::optional<RawDescriptor> raw;  ///< headerless raw files only
  std::string dataset;               ///< HDF5 datasets, VTK arrays, NetCDF variables
  std::string series;                ///< DICOM: the series' SeriesInstanceUID
  std::optional<glm::dvec3> origin;  ///< overrides the file's origin
  /// The time step of a series (io/time_series.h); none: as loadVolume opens the path alone.
  std::optional<std::size_t> time;
  std::optional<std::size_t> channel;  ///< a multi-channel TIFF stack's channel
  /// `valueRange`: a series' histogram and value range (presets, legend) per step or over all.
  ValueRange valueRange = ValueRange::Step;

  /// How loadVolume reads it (raw descriptor, dataset, origin, time step; no progress callback).
  LoadOptions loadOptions() const {
    LoadOptions o;
    o.raw = raw;
    o.dataset = dataset;
    o.channel = channel;
    o.series = series;
    o.origin = origin;
    o.time = time;
    return o;
  }
};

/// A ruler the user measured with (`rulers`): two end points in world coordinates. Rulers are
/// annotations of the session; they do not change the rendered image.
struct Ruler {
  glm::dvec3 a{0.0}, b{0.0};
  bool operator==(const Ruler&) const = default;
};

struct Session {
  SessionVolume volume;
  FrameParams frame;  ///< tf, camera, lighting, sampling, size
  RendererKind renderer = RendererKind::Fast;
  glm::dvec4 background{0.0};
  /// Clip planes the user turned off (`clip.disabledPlanes`): kept, not rendered; the same
  /// (nx, ny, nz, d) as frame.clip.planes, which with them hold at most kMaxClipPlanes.
  std::vector<glm::dvec4> disabledPlanes;
  /// The rulers, in the order they were made.
  std::vector<Ruler> rulers;
  /// Keys this version does not know, with their path ("render.foo"): reported, then ignored.
  std::vector<std::string> warnings;

  /// The volume path resolved against the session file's folder.
  std::string resolvedVolumePath(const std::string& sessionPath) const;
};

/// Parses and validates a session document; `what` names the file in errors.
Session sessionFromJson(const nlohmann::json& j, const std::string& what);
nlohmann::json toJson(const Session& s);

/// Reads a session file; refuses wrong formats, newer versions and out-of-range values with one
/// sentence naming the key.
Session loadSession(const std::string& path);
/// Writes atomically (temporary file, fsync, rename): the old file survives any failure.
void saveSession(const Session& s, const std::string& path);

}  // namespace voxplore
