// A small command-line parser for the `voxplore` subcommands: `--name value` and `--flag`
// options, positional arguments, and one clear sentence for anything it does not know.
#pragma once

#include <tbb/global_control.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/volume.h"
#include "render/clip.h"
#include "render/opaque_slices.h"

namespace voxplore::cli {

class Args {
 public:
  /// `valued` options take a value; `flags` take none. Throws Error for unknown options.
  Args(const std::vector<std::string>& argv, const std::string& command,
       const std::set<std::string>& valued, const std::set<std::string>& flags);

  bool has(const std::string& name) const { return values_.count(name) || flags_.count(name); }
  /// The option's value, or `fallback` when absent.
  std::string get(const std::string& name, const std::string& fallback = "") const;
  /// Every value a repeatable option was given, in order (get() answers the last).
  std::vector<std::string> all(const std::string& name) const;
  double number(const std::string& name, double fallback) const;
  int integer(const std::string& name, int fallback, int lo, int hi) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> repeated_;
  std::set<std::string> flags_;
  std::vector<std::string> positional_;
};

/// Parses "WxH" (e.g. 512x512) into width and height; throws Error naming `what`.
void parseSize(const std::string& text, const std::string& what, int* w, int* h);
/// Parses comma-separated numbers, expecting between lo and hi of them.
std::vector<double> parseNumbers(const std::string& text, const std::string& what, std::size_t lo,
                                 std::size_t hi);
/// --crop X0,Y0,Z0,X1,Y1,Z1 and --clip-plane NX,NY,NZ,D (repeatable) into `clip` (a crop box
/// given replaces the clip's, planes given replace its planes); validated.
void applyClipOptions(const Args& args, Clip& clip);
/// --slice AXIS,INDEX (repeatable, e.g. x,40 or z,12.5: up to three opaque slices, replacing
/// `slices`' planes) and --slice-color gray:W,L | tf (every slice's colours; default grey over
/// the values [lo, hi]: the volume's range, as the slice views open, or a series'); validated.
void applySliceOptions(const Args& args, double lo, double hi, OpaqueSlices& slices);
/// --threads N (N > 0) bounds every parallel stage of the command while the result lives (the
/// volume's loading and the BVH's build as well as its frames), not only the frames' tiles;
/// null without it.
std::unique_ptr<tbb::global_control> threadLimit(const Args& args);

}  // namespace voxplore::cli
