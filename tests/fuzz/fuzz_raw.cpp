// Raw descriptors ("256x256x108:int16le:0.957,0.957,1.5"): the first line is the descriptor,
// the rest the file it describes. A descriptor that parses must print and parse back to itself.
#include <sstream>

#include "fuzz_util.h"
#include "io/raw.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore;
  using namespace voxplore::fuzz;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t eol = input.find('\n');
  const std::string text = input.substr(0, eol);
  RawDescriptor d;
  try {
    d = parseRawDescriptor(text);
  } catch (const Error& e) {
    checkMessage(e);
    return 0;
  }
  std::ostringstream again;
  again.precision(17);
  again << d.dims[0] << 'x' << d.dims[1] << 'x' << d.dims[2] << ':'
        << rawTypeName(d.type, d.bigEndian) << ':' << d.spacing.x << ',' << d.spacing.y << ','
        << d.spacing.z;
  try {
    const RawDescriptor e = parseRawDescriptor(again.str());
    if (e.dims != d.dims || e.type != d.type || e.bigEndian != d.bigEndian ||
        e.spacing != d.spacing)
      die("descriptor '" + text + "' printed as '" + again.str() + "' parses differently");
  } catch (const Error& e) {
    die("descriptor '" + text + "' printed as '" + again.str() + "' does not parse: " + e.what());
  }
  LoadOptions o;
  o.raw = d;
  const std::string payload = eol == std::string::npos ? std::string() : input.substr(eol + 1);
  probeAndLoad(writeInput("in.raw", payload), o);
  return 0;
}
