#include "session/session.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_util.h"
#include "io/file_util.h"
#include "io/volume_io.h"

namespace voxplore {

using nlohmann::json;

namespace {

/// Reads keys from an object, remembering which were seen so unknown ones can be reported.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string prefix, const std::string& what, Session& s)
      : j_(j), prefix_(std::move(prefix)), what_(what), s_(s) {
    if (!j.is_object()) fail(what, ": '", prefix_, "' must be an object");
  }
  ~ObjectReader() {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key())) s_.warnings.push_back(key(it.key()));
  }
  bool has(const std::string& k) {
    seen_.insert(k);
    return j_.contains(k);
  }
  const json& at(const std::string& k) {
    seen_.insert(k);
    return j_.at(k);
  }
  std::string key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }
  double number(const std::string& k, double fallback) {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (!v.is_number()) fail(what_, ": ", key(k), " must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(what_, ": ", key(k), " must be finite");
    return d;
  }
  std::string string(const std::string& k, const std::string& fallback) {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (!v.is_string()) fail(what_, ": ", key(k), " must be a string");
    return v.get<std::string>();
  }
  glm::dvec3 vec3(const std::string& k, glm::dvec3 fallback) {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (!v.is_array() || v.size() != 3) fail(what_, ": ", key(k), " must be [x, y, z]");
    glm::dvec3 out;
    for (int i = 0; i < 3; ++i) {
      const json& e = v[static_cast<std::size_t>(i)];
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        fail(what_, ": ", key(k), " must hold 3 finite numbers");
      out[i] = e.get<double>();
    }
    return out;
  }
  bool boolean(const std::string& k, bool fallback) {
    if (!has(k)) return fallback;
    if (!j_.at(k).is_boolean()) fail(what_, ": ", key(k), " must be true or false");
    return j_.at(k).get<bool>();
  }

 private:
  const json& j_;
  std::string prefix_;
  const std::string& what_;
  Session& s_;
  std::set<std::string> seen_;
};

/// An array of `n` finite numbers at `key` of `j` (for the errors: `name`).
std::vector<double> finiteNumbers(const json& j, std::size_t n, const std::string& what,
                                  const std::string& name, const char* shape) {
  if (!j.is_array() || j.size() != n) fail(what, ": ", name, " must be ", shape);
  std::vector<double> out;
  for (const json& e : j) {
    if (!e.is_number() || !std::isfinite(e.get<double>()))
      fail(what, ": ", name, " must hold ", n, " finite numbers");
    out.push_back(e.get<double>());
  }
  return out;
}

/// A list of [nx, ny, nz, d] at `name` (clip.planes, clip.disabledPlanes).
std::vector<glm::dvec4> planesFromJson(const json& ps, const std::string& name,
                                       const std::string& what) {
  if (!ps.is_array()) fail(what, ": ", name, " must be a list of [nx, ny, nz, d]");
  std::vector<glm::dvec4> out;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto p = finiteNumbers(ps[i], 4, what, format(name, "[", i, "]"), "[nx, ny, nz, d]");
    out.emplace_back(p[0], p[1], p[2], p[3]);
  }
  return out;
}

/// "clip": {"box": [[x0, y0, z0], [x1, y1, z1]], "planes": [[nx, ny, nz, d], ...],
/// "disabledPlanes": [...]}
/// (docs/rendering-model.md, section 9).
Clip clipFromJson(ObjectReader& top, const std::string& what, Session& s) {
  ObjectReader c(top.at("clip"), "clip", what, s);
  Clip clip;
  if (c.has("box")) {
    const json& b = c.at("box");
    if (!b.is_array() || b.size() != 2)
      fail(what, ": clip.box must be [[x0, y0, z0], [x1, y1, z1]]");
    const auto lo = finiteNumbers(b[0], 3, what, "clip.box[0]", "[x0, y0, z0]");
    const auto hi = finiteNumbers(b[1], 3, what, "clip.box[1]", "[x1, y1, z1]");
    clip.box = CropBox{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
  }
  if (c.has("planes")) clip.planes = planesFromJson(c.at("planes"), "clip.planes", what);
  clip.capped = c.boolean("capped", false);
  clip.validate(what + ": clip");
  if (c.has("disabledPlanes")) {
    s.disabledPlanes = planesFromJson(c.at("disabledPlanes"), "clip.disabledPlanes", what);
    for (std::size_t i = 0; i < s.disabledPlanes.size(); ++i) {
      const glm::dvec4& p = s.disabledPlanes[i];
      if (p.x == 0 && p.y == 0 && p.z == 0)
        fail(what, ": clip.disabledPlanes[", i, "] has a zero normal");
    }
    if (clip.planes.size() + s.disabledPlanes.size() > std::size_t(kMaxClipPlanes))
      fail(what, ": ", clip.planes.size() + s.disabledPlanes.size(),
           " clip planes in clip.planes and clip.disabledPlanes, at most ", kMaxClipPlanes);
  }
  return clip;
}

/// "slices": {"planes": [{"axis": "x", "index": 40, "color": "gray", "window": 100,
/// "level": 50}, ...]} (docs/rendering-model.md, section 12).
OpaqueSlices slicesFromJson(ObjectReader& top, const std::string& what, Session& s) {
  ObjectReader o(top.at("slices"), "slices", what, s);
  OpaqueSlices slices;
  if (!o.has("planes")) return slices;
  const json& ps = o.at("planes");
  if (!ps.is_array()) fail(what, ": slices.planes must be a list of slice objects");
  if (ps.size() > std::size_t(kMaxOpaqueSlices))
    fail(what, ": slices.planes holds ", ps.size(), " slices, at most ", kMaxOpaqueSlices);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const std::string name = format("slices.planes[", i, "]");
    ObjectReader p(ps[i], name, what, s);
    OpaqueSlice slice;
    const std::string axis = p.string("axis", "");
    if (axis != "x" && axis != "y" && axis != "z")
      fail(what, ": ", name, ".axis must be \"x\", \"y\" or \"z\"");
    slice.axis = axis[0] - 'x';
    if (!p.has("index")) fail(what, ": ", name, ".index is missing");
    slice.index = p.number("index", 0.0);
    const std::string color = p.string("color", "gray");
    if (color == "tf")
      slice.coloring = SliceColoring::TransferFunction;
    else if (color != "gray")
      fail(what, ": ", name, ".color = '", color, "', must be gray or tf");
    if (slice.coloring == SliceColoring::Gray && (!p.has("window") || !p.has("level")))
      fail(what, ": ", name, " is grey and needs a window and a level");
    slice.window = p.number("window", slice.window);
    slice.level = p.number("level", slice.level);
    if (!(slice.window > 0)) fail(what, ": ", name, ".window = ", slice.window, ", must be > 0");
    slices.planes.push_back(slice);
  }
  return slices;
}

/// "rulers": [[[x0, y0, z0], [x1, y1, z1]], ...] in world coordinates.
std::vector<Ruler> rulersFromJson(const json& rs, const std::string& what) {
  constexpr const char* kShape = "[[x0, y0, z0], [x1, y1, z1]]";
  if (!rs.is_array()) fail(what, ": rulers must be a list of ", kShape);
  std::vector<Ruler> out;
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const std::string name = format("rulers[", i, "]");
    if (!rs[i].is_array() || rs[i].size() != 2) fail(what, ": ", name, " must be ", kShape);
    const auto a = finiteNumbers(rs[i][0], 3, what, name + "[0]", "[x0, y0, z0]");
    const auto b = finiteNumbers(rs[i][1], 3, what, name + "[1]", "[x1, y1, z1]");
    out.push_back({{a[0], a[1], a[2]}, {b[0], b[1], b[2]}});
  }
  return out;
}

}  // namespace

std::string Session::resolvedVolumePath(const std::string& sessionPath) const {
  if (volume.path == kBuiltinSamplePath) return volume.path;
  std::filesystem::path p(volume.path);
  if (p.is_relative()) p = std::filesystem::path(sessionPath).parent_path() / p;
  return p.lexically_normal().string();
}

Session sessionFromJson(const json& j, const std::string& what) {
  Session s;
  if (!j.is_object()) fail(what, ": a session must be a JSON object");
  ObjectReader top(j, "", what, s);
  if (!top.has("format") || !j["format"].is_string() || j["format"] != "voxplore-session")
    fail(what, ": format must be \"voxplore-session\"");
  if (!top.has("version") || !j["version"].is_number_integer())
    fail(what, ": version must be an integer");
  const int version = j["version"].get<int>();
  if (version > kSessionVersion)
    fail(what, ": version ", version, " is newer than this Voxplore reads (", kSessionVersion,
         "); please update Voxplore");
  if (version < 1) fail(what, ": version = ", version, ", must be >= 1");

  if (!top.has("volume")) fail(what, ": volume is missing");
  {
    ObjectReader v(top.at("volume"), "volume", what, s);
    s.volume.path = v.string("path", "");
    if (s.volume.path.empty()) fail(what, ": volume.path must name the volume file");
    if (v.has("raw")) {
      ObjectReader r(v.at("raw"), "volume.raw", what, s);
      RawDescriptor d;
      if (!r.has("dims") || !r.at("dims").is_array() || r.at("dims").size() != 3)
        fail(what, ": volume.raw.dims must be [nx, ny, nz]");
      for (int a = 0; a < 3; ++a) {
        const json& e = r.at("dims")[static_cast<std::size_t>(a)];
        if (!e.is_number_integer() || e.get<std::int64_t>() <= 0)
          fail(what, ": volume.raw.dims[", a, "] must be an integer > 0");
        d.dims[a] = e.get<std::int64_t>();
      }
      checkedVolumeBytes(d.dims, 8, what + ": volume.raw.dims");
      parseRawType(r.string("type", "uint8"), what + ": volume.raw", &d.type, &d.bigEndian);
      d.spacing = r.vec3("spacing", {1, 1, 1});
      for (int a = 0; a < 3; ++a)
        if (!(d.spacing[a] > 0)) fail(what, ": volume.raw.spacing[", a, "] must be > 0");
      const double skip = r.number("headerBytes", 0);
      if (skip < 0 || skip != std::floor(skip))
        fail(what, ": volume.raw.headerBytes must be a whole number >= 0");
      d.headerBytes = static_cast<std::uint64_t>(skip);
      s.volume.raw = d;
    }
    s.volume.dataset = v.string("dataset", "");
    if (v.has("channel")) {
      const double c = v.number("channel", 0);
      if (!(c >= 0 && c <= 4095 && c == std::floor(c)))
        fail(what, ": volume.channel must be a whole number from 0 to 4095");
      s.volume.channel = static_cast<std::size_t>(c);
    }
    s.volume.series = v.string("series", "");
    if (v.has("origin")) s.volume.origin = v.vec3("origin", {0, 0, 0});
    if (v.has("time")) {
      const json& t = v.at("time");
      if (!t.is_number_integer() || t.get<std::int64_t>() < 0)
        fail(what, ": volume.time must be a whole number >= 0 (a time step)");
      s.volume.time = static_cast<std::size_t>(t.get<std::int64_t>());
    }
    if (v.has("valueRange")) {
      const json& r = v.at("valueRange");
      if (r == "step")
        s.volume.valueRange = ValueRange::Step;
      else if (r == "allSteps")
        s.volume.valueRange = ValueRange::AllSteps;
      else
        fail(what, ": volume.valueRange must be \"step\" or \"allSteps\"");
    }
  }

  FrameParams& f = s.frame;
  if (top.has("transferFunction")) {
    f.tf = transferFunctionFromJson(top.at("transferFunction"), what + ": transferFunction");
  } else {
    fail(what, ": transferFunction is missing");
  }
  if (top.has("camera")) {
    ObjectReader c(top.at("camera"), "camera", what, s);
    const std::string proj = c.string("projection", "perspective");
    if (proj == "perspective")
      f.camera.projection = Projection::Perspective;
    else if (proj == "orthographic")
      f.camera.projection = Projection::Orthographic;
    else
      fail(what, ": camera.projection = '", proj, "', must be perspective or orthographic");
    f.camera.eye = c.vec3("eye", f.camera.eye);
    f.camera.center = c.vec3("center", f.camera.center);
    f.camera.up = c.vec3("up", f.camera.up);
    f.camera.fovY = c.number("fovY", 30.0);
    f.camera.height = c.number("height", 1.0);
  } else {
    fail(what, ": camera is missing");
  }
  if (top.has("lighting")) {
    ObjectReader l(top.at("lighting"), "lighting", what, s);
    f.lighting.mode = parseLightingMode(l.string("mode", "phong"), what + ": lighting.mode");
    f.lighting.ka = l.number("ka", f.lighting.ka);
    f.lighting.kd = l.number("kd", f.lighting.kd);
    f.lighting.ks = l.number("ks", f.lighting.ks);
    f.lighting.shininess = l.number("shininess", f.lighting.shininess);
    if (l.has("light")) {
      ObjectReader d(l.at("light"), "lighting.light", what, s);
      f.lighting.headlight = false;
      f.lighting.azimuth = d.number("azimuth", 0.0);
      f.lighting.elevation = d.number("elevation", 0.0);
    }
  }
  if (top.has("render")) {
    ObjectReader r(top.at("render"), "render", what, s);
    const double w = r.number("width", 512), h = r.number("height", 512);
    if (w != std::floor(w) || h != std::floor(h) || w < 1 || h < 1 || w > 16384 || h > 16384)
      fail(what, ": render.width and render.height must be whole numbers from 1 to 16384");
    f.width = static_cast<int>(w);
    f.height = static_cast<int>(h);
    s.renderer = parseRendererKind(r.string("renderer", "fast"), what + ": render.renderer");
    f.mode = parseRenderMode(r.string("mode", "dvr"), what + ": render.mode");
    f.iso.value = r.number("iso", f.iso.value);
    f.iso.opacity = r.number("isoOpacity", f.iso.opacity);
    f.sampling.step = r.number("step", f.sampling.step);
    f.sampling.earlyTermination = r.number("earlyTermination", f.sampling.earlyTermination);
    f.sampling.preIntegration = r.boolean("preIntegration", false);
    f.sampling.jitter = r.boolean("jitter", false);
    f.sampling.deltaP = r.number("deltaP", f.sampling.deltaP);
    f.sampling.rda = r.number("rda", 0.0);
    f.sampling.dtMin = r.number("dtMin", 0.0);
    f.sampling.dtMax = r.number("dtMax", 0.0);
    const double threads = r.number("threads", 0);
    if (threads < 0 || threads > 1024 || threads != std::floor(threads))
      fail(what, ": render.threads must be a whole number from 0 to 1024");
    f.threads = static_cast<int>(threads);
    if (r.has("background")) {
      const json& b = r.at("background");
      if (!b.is_array() || b.size() != 4) fail(what, ": render.background must be [r, g, b, a]");
      for (int i = 0; i < 4; ++i) {
        const json& e = b[static_cast<std::size_t>(i)];
        if (!e.is_number() || !(e.get<double>() >= 0 && e.get<double>() <= 1))
          fail(what, ": render.background[", i, "] must be in [0, 1]");
        s.background[i] = e.get<double>();
      }
    }
  }
  if (top.has("clip")) f.clip = clipFromJson(top, what, s);
  if (top.has("slices")) f.slices = slicesFromJson(top, what, s);
  if (top.has("rulers")) s.rulers = rulersFromJson(top.at("rulers"), what);
  f.validate(what);
  return s;
}

json toJson(const Session& s) {
  json j;
  j["format"] = "voxplore-session";
  j["version"] = kSessionVersion;
  json v;
  v["path"] = s.volume.path;
  if (s.volume.raw) {
    const RawDescriptor& d = *s.volume.raw;
    v["raw"] = {{"dims", {d.dims[0], d.dims[1], d.dims[2]}},
                {"type", rawTypeName(d.type, d.bigEndian)},
                {"spacing", {d.spacing.x, d.spacing.y, d.spacing.z}}};
    if (d.headerBytes) v["raw"]["headerBytes"] = d.headerBytes;
  }
  if (!s.volume.dataset.empty()) v["dataset"] = s.volume.dataset;
  if (s.volume.channel) v["channel"] = *s.volume.channel;
  if (!s.volume.series.empty()) v["series"] = s.volume.series;
  if (s.volume.origin) v["origin"] = {s.volume.origin->x, s.volume.origin->y, s.volume.origin->z};
  if (s.volume.time) v["time"] = *s.volume.time;
  if (s.volume.valueRange == ValueRange::AllSteps) v["valueRange"] = "allSteps";
  j["volume"] = v;
  const FrameParams& f = s.frame;
  j["transferFunction"] = toJson(f.tf);
  json c;
  c["projection"] = f.camera.projection == Projection::Perspective ? "perspective" : "orthographic";
  c["eye"] = {f.camera.eye.x, f.camera.eye.y, f.camera.eye.z};
  c["center"] = {f.camera.center.x, f.camera.center.y, f.camera.center.z};
  c["up"] = {f.camera.up.x, f.camera.up.y, f.camera.up.z};
  if (f.camera.projection == Projection::Perspective)
    c["fovY"] = f.camera.fovY;
  else
    c["height"] = f.camera.height;
  j["camera"] = c;
  json l;
  l["mode"] = lightingModeName(f.lighting.mode);
  l["ka"] = f.lighting.ka;
  l["kd"] = f.lighting.kd;
  l["ks"] = f.lighting.ks;
  l["shininess"] = f.lighting.shininess;
  if (!f.lighting.headlight)
    l["light"] = {{"azimuth", f.lighting.azimuth}, {"elevation", f.lighting.elevation}};
  j["lighting"] = l;
  json r;
  r["width"] = f.width;
  r["height"] = f.height;
  r["renderer"] = rendererKindName(s.renderer);
  if (f.mode != RenderMode::Dvr) r["mode"] = renderModeName(f.mode);
  if (f.mode == RenderMode::Iso || !(f.iso == Isosurface{})) {
    r["iso"] = f.iso.value;
    r["isoOpacity"] = f.iso.opacity;
  }
  r["step"] = f.sampling.step;
  r["earlyTermination"] = f.sampling.earlyTermination;
  r["preIntegration"] = f.sampling.preIntegration;
  if (f.sampling.jitter) r["jitter"] = true;
  r["deltaP"] = f.sampling.deltaP;
  if (f.sampling.rda > 0) {
    r["rda"] = f.sampling.rda;
    r["dtMin"] = f.sampling.dtMin;
    r["dtMax"] = f.sampling.dtMax;
  }
  if (f.threads) r["threads"] = f.threads;
  r["background"] = {s.background.r, s.background.g, s.background.b, s.background.a};
  j["render"] = r;
  if (f.clip.active() || f.clip.capped || !s.disabledPlanes.empty()) {
    json c = json::object();
    if (f.clip.box) {
      const CropBox& b = *f.clip.box;
      c["box"] = {{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}};
    }
    if (!f.clip.planes.empty()) {
      json ps = json::array();
      for (const glm::dvec4& p : f.clip.planes) ps.push_back({p.x, p.y, p.z, p.w});
      c["planes"] = ps;
    }
    if (!s.disabledPlanes.empty()) {
      json ps = json::array();
      for (const glm::dvec4& p : s.disabledPlanes) ps.push_back({p.x, p.y, p.z, p.w});
      c["disabledPlanes"] = ps;
    }
    if (f.clip.capped) c["capped"] = true;
    j["clip"] = c;
  }
  if (f.slices.active()) {
    json ps = json::array();
    for (const OpaqueSlice& p : f.slices.planes)
      ps.push_back({{"axis", std::string(1, char('x' + p.axis))},
                    {"index", p.index},
                    {"color", sliceColoringName(p.coloring)},
                    {"window", p.window},
                    {"level", p.level}});
    j["slices"] = {{"planes", ps}};
  }
  if (!s.rulers.empty()) {
    json rs = json::array();
    for (const Ruler& r : s.rulers) rs.push_back({{r.a.x, r.a.y, r.a.z}, {r.b.x, r.b.y, r.b.z}});
    j["rulers"] = rs;
  }
  return j;
}

Session loadSession(const std::string& path) {
  const std::string what = baseName(path);
  if (fileSize(path) > (64u << 20)) fail(what, ": larger than 64 MB, not a session file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(what, ": cannot open");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    fail(what, ": not a valid session file (", jsonErrorText(e), ")");
  }
  return sessionFromJson(j, what);
}

void saveSession(const Session& s, const std::string& path) {
  writeFileAtomic(path, toJson(s).dump(2) + "\n");
}

}  // namespace voxplore
