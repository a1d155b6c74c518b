#include "io/ome_xml.h"

#include <expat.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>

#include "core/error.h"
#include "core/parse.h"

namespace voxplore {

namespace {

/// Micrometres per unit of the OME UnitsLength values a microscope writes.
std::optional<double> micrometresPer(const std::string& unit) {
  static const std::pair<const char*, double> units[] = {
      {"\xc2\xb5m", 1.0}, {"um", 1.0}, {"\xce\xbcm", 1.0}, {"nm", 1e-3}, {"pm", 1e-6},
      {"\xc3\x85", 1e-4}, {"mm", 1e3}, {"cm", 1e4},        {"m", 1e6}};
  for (const auto& [name, factor] : units)
    if (unit == name) return factor;
  return std::nullopt;
}

/// Strips a namespace prefix ("ome:Pixels" -> "Pixels").
std::string local(const XML_Char* name) {
  const char* colon = std::strrchr(name, ':');
  return colon ? colon + 1 : name;
}

const char* attr(const XML_Char** atts, const char* key) {
  for (int i = 0; atts[i]; i += 2)
    if (local(atts[i]) == key) return atts[i + 1];
  return nullptr;
}

struct Parser {
  std::string what;
  OmePixels pixels;
  bool sawOme = false, sawPixels = false, inPixels = false, done = false;
  int depth = 0, pixelsDepth = -1;
  std::exception_ptr error;

  std::size_t size(const XML_Char** atts, const char* key, bool required) {
    const char* v = attr(atts, key);
    if (!v) {
      if (required) fail(what, ": the OME-XML Pixels element has no ", key);
      return 1;
    }
    const auto n = parseInt64(v);
    if (!n || *n < 1 || *n > (std::int64_t{1} << 31))
      fail(what, ": OME-XML Pixels ", key, " = '", v, "', must be a positive integer");
    return static_cast<std::size_t>(*n);
  }

  void physical(const XML_Char** atts, int axis) {
    const std::string key = std::string("PhysicalSize") + "XYZ"[axis];
    const char* v = attr(atts, key.c_str());
    if (!v) return;
    const auto x = parseDouble(v);
    if (!x || !std::isfinite(*x) || *x <= 0)
      fail(what, ": OME-XML Pixels ", key, " = '", v, "', must be a finite number > 0");
    const char* u = attr(atts, (key + "Unit").c_str());
    const std::string unit = u ? u : "\xc2\xb5m";  // the schema's default
    const auto factor = micrometresPer(unit);
    if (!factor) fail(what, ": OME-XML Pixels ", key, "Unit = '", unit, "' is not a length unit");
    pixels.physicalSize[static_cast<std::size_t>(axis)] = *x * *factor;
  }

  void start(const std::string& name, const XML_Char** atts) {
    ++depth;
    if (done) return;
    if (depth == 1) {
      if (name != "OME") fail(what, ": the OME-XML's root element is ", name, ", not OME");
      sawOme = true;
    }
    if (name == "Pixels" && !sawPixels) {
      sawPixels = inPixels = true;
      pixelsDepth = depth;
      pixels.sizeX = size(atts, "SizeX", true);
      pixels.sizeY = size(atts, "SizeY", true);
      pixels.sizeZ = size(atts, "SizeZ", false);
      pixels.sizeC = size(atts, "SizeC", false);
      pixels.sizeT = size(atts, "SizeT", false);
      if (const char* order = attr(atts, "DimensionOrder")) {
        const std::string o = order;
        static const char* orders[] = {"XYZCT", "XYZTC", "XYCZT", "XYCTZ", "XYTZC", "XYTCZ"};
        bool known = false;
        for (const char* k : orders) known = known || o == k;
        if (!known)
          fail(what, ": OME-XML Pixels DimensionOrder = '", o,
               "' is not one of XYZCT, XYZTC, XYCZT, XYCTZ, XYTZC, XYTCZ");
        pixels.dimensionOrder = o;
      }
      for (int a = 0; a < 3; ++a) physical(atts, a);
    } else if (inPixels && name == "Channel" && depth == pixelsDepth + 1) {
      if (pixels.channels.size() >= 4096) fail(what, ": the OME-XML lists more than 4096 channels");
      OmeChannel c;
      if (const char* n = attr(atts, "Name")) c.name = n;
      if (const char* s = attr(atts, "SamplesPerPixel")) {
        const auto v = parseInt64(s);
        if (!v || *v < 1 || *v > 64)
          fail(what, ": OME-XML Channel SamplesPerPixel = '", s, "', must be 1 to 64");
        c.samplesPerPixel = static_cast<int>(*v);
      }
      pixels.channels.push_back(c);
    }
  }
  void end() {
    if (inPixels && depth == pixelsDepth) {
      inPixels = false;
      done = true;
    }
    --depth;
  }
};

void onStart(void* self, const XML_Char* name, const XML_Char** atts) {
  auto* p = static_cast<Parser*>(self);
  if (p->error) return;
  try {
    p->start(local(name), atts);
  } catch (...) {
    p->error = std::current_exception();
  }
}
void onEnd(void* self, const XML_Char*) {
  static_cast<Parser*>(self)->end();
}

}  // namespace

std::size_t OmePixels::page(std::size_t z, std::size_t c, std::size_t t) const {
  std::size_t index = 0, stride = 1;
  for (std::size_t i = 2; i < 5; ++i) {
    const char d = dimensionOrder[i];
    const std::size_t at = d == 'Z' ? z : d == 'C' ? c : t;
    const std::size_t n = d == 'Z' ? sizeZ : d == 'C' ? sizeC : sizeT;
    index += at * stride;
    stride *= n;
  }
  return index;
}

bool looksLikeOmeXml(const std::string& description) {
  const auto at = description.find("<OME");
  return at != std::string::npos && at < 1024;
}

OmePixels parseOmeXml(const std::string& xml, const std::string& what) {
  if (xml.size() > (std::size_t{64} << 20)) fail(what, ": the OME-XML is larger than 64 MB");
  Parser p;
  p.what = what;
  XML_Parser parser = XML_ParserCreate(nullptr);
  if (!parser) fail(what, ": cannot start the XML parser");
  struct Free {
    XML_Parser p;
    ~Free() { XML_ParserFree(p); }
  } free{parser};
  XML_SetUserData(parser, &p);
  XML_SetElementHandler(parser, &onStart, &onEnd);
  const XML_Status st = XML_Parse(parser, xml.data(), static_cast<int>(xml.size()), 1);
  if (p.error) std::rethrow_exception(p.error);
  if (st != XML_STATUS_OK)
    fail(what, ": the OME-XML is not well-formed at line ", XML_GetCurrentLineNumber(parser), " (",
         XML_ErrorString(XML_GetErrorCode(parser)), ")");
  if (!p.sawOme) fail(what, ": the OME-XML has no OME element");
  if (!p.sawPixels) fail(what, ": the OME-XML has no Image with a Pixels element");
  const double planes = double(p.pixels.sizeZ) * double(p.pixels.sizeC) * double(p.pixels.sizeT);
  if (planes > double(std::numeric_limits<std::int32_t>::max()))
    fail(what, ": OME-XML Pixels SizeZ x SizeC x SizeT = ", planes, ", too many planes");
  return p.pixels;
}

}  // namespace voxplore
