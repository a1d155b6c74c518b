#include "cli_args.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/parse.h"
#include "render/clip.h"

namespace voxplore::cli {

Args::Args(const std::vector<std::string>& argv, const std::string& command,
           const std::set<std::string>& valued, const std::set<std::string>& flags)
    : command_(command) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' &&
        !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name = a;
      std::string value;
      bool hasValue = false;
      if (const auto eq = a.find('='); eq != std::string::npos) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        hasValue = true;
      }
      if (valued.count(name)) {
        if (!hasValue) {
          if (i + 1 >= argv.size()) fail("voxplore ", command, ": option ", name, " needs a value");
          value = argv[++i];
        }
        values_[name] = value;
        repeated_[name].push_back(value);
      } else if (flags.count(name)) {
        if (hasValue) fail("voxplore ", command, ": option ", name, " takes no value");
        flags_.insert(name);
      } else {
        fail("voxplore ", command, ": unknown option ", name, " (see voxplore ", command,
             " --help)");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::vector<std::string> Args::all(const std::string& name) const {
  const auto it = repeated_.find(name);
  return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

double Args::number(const std::string& name, double fallback) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  const auto v = parseDouble(it->second);
  if (!v || !std::isfinite(*v))
    fail("voxplore ", command_, ": ", name, " = '", it->second, "' is not a finite number");
  return *v;
}

int Args::integer(const std::string& name, int fallback, int lo, int hi) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  const auto parsed = parseInt64(it->second);
  if (!parsed)
    fail("voxplore ", command_, ": ", name, " = '", it->second, "' is not a whole number");
  const std::int64_t v = *parsed;
  if (v < lo || v > hi)
    fail("voxplore ", command_, ": ", name, " = ", v, ", must be ", lo, " to ", hi);
  return static_cast<int>(v);
}

void parseSize(const std::string& text, const std::string& what, int* w, int* h) {
  const auto x = text.find('x');
  if (x == std::string::npos) fail(what, " = '", text, "' must be WxH, e.g. 512x512");
  const auto a = parseInt64(text.substr(0, x)), b = parseInt64(text.substr(x + 1));
  if (!a || !b) fail(what, " = '", text, "' must be WxH, e.g. 512x512");
  if (*a < 1 || *b < 1 || *a > 16384 || *b > 16384)
    fail(what, " = '", text, "' must be 1 to 16384 on each side");
  *w = static_cast<int>(*a);
  *h = static_cast<int>(*b);
}

std::vector<double> parseNumbers(const std::string& text, const std::string& what, std::size_t lo,
                                 std::size_t hi) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    const auto v = parseDouble(part);
    if (!v || !std::isfinite(*v))
      fail(what, " = '", text, "': '", part, "' is not a finite number");
    out.push_back(*v);
  }
  if (out.size() < lo || out.size() > hi)
    fail(what, " = '", text, "' must have ", lo == hi ? format(lo) : format(lo, " to ", hi),
         " numbers");
  return out;
}

std::unique_ptr<tbb::global_control> threadLimit(const Args& args) {
  const int threads = args.integer("--threads", 0, 0, 1024);
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               std::size_t(threads));
}

void applyClipOptions(const Args& args, Clip& clip) {
  if (args.has("--crop")) {
    const auto c = parseNumbers(args.get("--crop"), "--crop", 6, 6);
    clip.box = CropBox{{c[0], c[1], c[2]}, {c[3], c[4], c[5]}};
  }
  if (args.has("--clip-plane")) {
    clip.planes.clear();
    for (const std::string& text : args.all("--clip-plane")) {
      const auto p = parseNumbers(text, "--clip-plane", 4, 4);
      clip.planes.emplace_back(p[0], p[1], p[2], p[3]);
    }
  }
  clip.validate("--crop and --clip-plane");
}

}  // namespace voxplore::cli

namespace voxplore::cli {

void applySliceOptions(const Args& args, double lo, double hi, OpaqueSlices& slices) {
  if (args.has("--slice")) {
    slices.planes.clear();
    const double range = hi - lo;
    for (const std::string& text : args.all("--slice")) {
      const std::size_t comma = text.find(',');
      const std::string axis = text.substr(0, comma);
      if (comma == std::string::npos || (axis != "x" && axis != "y" && axis != "z"))
        fail("--slice = '", text, "' must be AXIS,INDEX with AXIS x, y or z, e.g. z,40");
      OpaqueSlice s;
      s.axis = axis[0] - 'x';
      s.index = parseNumbers(text.substr(comma + 1), "--slice", 1, 1)[0];
      s.window = range > 0 ? range : 1.0;
      s.level = 0.5 * (lo + hi);
      slices.planes.push_back(s);
    }
  }
  if (args.has("--slice-color")) {
    const std::string text = args.get("--slice-color");
    OpaqueSlice c;
    if (text == "tf") {
      c.coloring = SliceColoring::TransferFunction;
    } else if (text.rfind("gray:", 0) == 0) {
      const auto wl = parseNumbers(text.substr(5), "--slice-color gray", 2, 2);
      if (!(wl[0] > 0)) fail("--slice-color = '", text, "': the window must be > 0");
      c.window = wl[0];
      c.level = wl[1];
    } else {
      fail("--slice-color = '", text, "' must be gray:WINDOW,LEVEL or tf");
    }
    for (OpaqueSlice& s : slices.planes) {
      s.coloring = c.coloring;
      if (c.coloring == SliceColoring::Gray) {
        s.window = c.window;
        s.level = c.level;
      }
    }
  }
  slices.validate("--slice");
}

}  // namespace voxplore::cli
