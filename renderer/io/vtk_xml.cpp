#include "io/vtk_xml.h"

#include <expat.h>

#include <cmath>
#include <cstring>
#include <exception>
#include <sstream>

#include "core/error.h"
#include "core/parse.h"
#include "io/volume_ops.h"

namespace voxplore {

namespace {

std::optional<FileType> xmlType(const std::string& name) {
  static const std::pair<const char*, FileType> kTypes[] = {
      {"Int8", FileType::Int8},       {"UInt8", FileType::UInt8},   {"Int16", FileType::Int16},
      {"UInt16", FileType::UInt16},   {"Int32", FileType::Int32},   {"UInt32", FileType::UInt32},
      {"Int64", FileType::Int64},     {"UInt64", FileType::UInt64}, {"Float32", FileType::Float32},
      {"Float64", FileType::Float64}, {"Char", FileType::Int8},     {"UChar", FileType::UInt8}};
  for (const auto& [n, t] : kTypes)
    if (name == n) return t;
  return std::nullopt;
}

/// The expat callbacks' state: the element path, the layout so far, the first error.
class VtiParser {
 public:
  VtiParser(const std::string& path, const std::string& array, bool keepText)
      : want_(array), keepText_(keepText) {
    l_.path = path;
    l_.what = baseName(path);
  }

  VtiLayout run();

 private:
  VtiLayout l_;
  std::string want_, scalars_;
  bool keepText_;
  std::vector<std::string> stack_;
  XML_Parser parser_ = nullptr;
  std::exception_ptr error_;
  bool sawImageData_ = false, sawPiece_ = false, stopped_ = false;
  std::uint64_t stopAt_ = 0;
  std::int64_t wholeExtent_[6] = {0, 0, 0, 0, 0, 0};
  VtiArray* collecting_ = nullptr;

  static void onStart(void* self, const XML_Char* name, const XML_Char** atts);
  static void onEnd(void* self, const XML_Char* name);
  static void onText(void* self, const XML_Char* s, int len);
  void start(const std::string& name, const XML_Char** atts);
  void dataArray(const XML_Char** atts, bool onPoints);
  void extent(const char* value, const char* field, std::int64_t out[6]);
  std::vector<double> numbers(const char* value, std::size_t n, const char* field);
  bool inside(std::initializer_list<const char*> path) const;
};

const char* attr(const XML_Char** atts, const char* key) {
  for (int i = 0; atts[i]; i += 2)
    if (std::strcmp(atts[i], key) == 0) return atts[i + 1];
  return nullptr;
}

bool VtiParser::inside(std::initializer_list<const char*> path) const {
  if (stack_.size() != path.size()) return false;
  std::size_t i = 0;
  for (const char* p : path)
    if (stack_[i++] != p) return false;
  return true;
}

std::vector<double> VtiParser::numbers(const char* value, std::size_t n, const char* field) {
  const auto w = splitWords(value);
  if (w.size() != n) fail(l_.what, ": ", field, " has ", w.size(), " numbers, must have ", n);
  std::vector<double> out;
  for (const auto& x : w) {
    const auto v = parseDouble(x);
    if (!v || !std::isfinite(*v))
      fail(l_.what, ": ", field, " = '", x.substr(0, 40), "' is not a finite number");
    out.push_back(*v);
  }
  return out;
}

void VtiParser::extent(const char* value, const char* field, std::int64_t out[6]) {
  const auto w = splitWords(value);
  if (w.size() != 6) fail(l_.what, ": ", field, " has ", w.size(), " numbers, must have 6");
  for (int i = 0; i < 6; ++i) {
    const auto v = parseInt64(w[static_cast<std::size_t>(i)]);
    if (!v || std::abs(*v) > (std::int64_t(1) << 52))
      fail(l_.what, ": ", field, "[", i, "] = '", w[static_cast<std::size_t>(i)].substr(0, 40),
           "' is not an integer in range");
    out[i] = *v;
  }
  for (int a = 0; a < 3; ++a)
    if (out[2 * a + 1] < out[2 * a])
      fail(l_.what, ": ", field, " along ", "xyz"[a], " runs from ", out[2 * a], " down to ",
           out[2 * a + 1]);
}

void VtiParser::dataArray(const XML_Char** atts, bool onPoints) {
  VtiArray a;
  const char* name = attr(atts, "Name");
  a.info.name = name ? name : "";
  const std::string field = "DataArray '" + a.info.name.substr(0, 40) + "'";
  const char* type = attr(atts, "type");
  if (!type) fail(l_.what, ": ", field, " has no type");
  a.info.type = type;
  a.type = xmlType(type);
  a.info.onPoints = onPoints;
  if (const char* c = attr(atts, "NumberOfComponents")) {
    const auto n = parseInt64(c);
    if (!n || *n < 1 || *n > 1 << 20)
      fail(l_.what, ": ", field, " NumberOfComponents = '", std::string(c).substr(0, 40),
           "' is not a count");
    a.info.components = static_cast<int>(*n);
  }
  const char* form = attr(atts, "format");
  a.format = form ? form : "";
  if (a.format != "ascii" && a.format != "binary" && a.format != "appended")
    fail(l_.what, ": ", field, " format = '", a.format.substr(0, 40),
         "', must be ascii, binary or appended");
  if (a.format == "appended") {
    const char* off = attr(atts, "offset");
    const auto o = off ? parseInt64(off) : std::nullopt;
    if (!o || *o < 0)
      fail(l_.what, ": ", field, " offset = '", off ? std::string(off).substr(0, 40) : "",
           "' is not a byte offset");
    a.offset = static_cast<std::uint64_t>(*o);
  }
  const bool chosen = onPoints && !l_.chosen &&
                      (!want_.empty()     ? a.info.name == want_
                       : scalars_.empty() ? true
                                          : a.info.name == scalars_);
  l_.arrays.push_back(std::move(a));
  if (chosen) {
    l_.chosen = l_.arrays.size() - 1;
    if (keepText_ && l_.arrays.back().format != "appended") collecting_ = &l_.arrays.back();
  }
}

void VtiParser::start(const std::string& name, const XML_Char** atts) {
  if (stack_.empty()) {
    if (name != "VTKFile")
      fail(l_.what, ": the root element is <", name.substr(0, 40), ">, not <VTKFile>");
    const char* type = attr(atts, "type");
    if (!type || std::string(type) != "ImageData")
      fail(l_.what, ": VTKFile type = '", type ? std::string(type).substr(0, 40) : "",
           "'; Voxplore reads ImageData (.vti) only");
    const char* order = attr(atts, "byte_order");
    const std::string bo = order ? order : "LittleEndian";
    if (bo != "LittleEndian" && bo != "BigEndian")
      fail(l_.what, ": byte_order = '", bo.substr(0, 40), "', must be LittleEndian or BigEndian");
    l_.bigEndian = bo == "BigEndian";
    const char* header = attr(atts, "header_type");
    const std::string ht = header ? header : "UInt32";
    if (ht != "UInt32" && ht != "UInt64")
      fail(l_.what, ": header_type = '", ht.substr(0, 40), "', must be UInt32 or UInt64");
    l_.uint64Header = ht == "UInt64";
    if (const char* c = attr(atts, "compressor")) {
      if (std::string(c) != "vtkZLibDataCompressor")
        fail(l_.what, ": compressor = '", std::string(c).substr(0, 40),
             "'; Voxplore reads vtkZLibDataCompressor or uncompressed data");
      l_.zlib = true;
    }
  } else if (inside({"VTKFile"}) && name == "ImageData") {
    if (sawImageData_) fail(l_.what, ": the file has several ImageData elements");
    sawImageData_ = true;
    const char* we = attr(atts, "WholeExtent");
    if (!we) fail(l_.what, ": ImageData has no WholeExtent");
    extent(we, "WholeExtent", wholeExtent_);
    for (int a = 0; a < 3; ++a) l_.dims[a] = wholeExtent_[2 * a + 1] - wholeExtent_[2 * a] + 1;
    checkedVolumeBytes(l_.dims, 8, l_.what);
    if (const char* s = attr(atts, "Spacing")) {
      const auto v = numbers(s, 3, "Spacing");
      for (int a = 0; a < 3; ++a) {
        l_.spacing[a] = v[static_cast<std::size_t>(a)];
        if (!(l_.spacing[a] > 0))
          fail(l_.what, ": Spacing[", a, "] = ", l_.spacing[a], ", must be > 0");
      }
    }
    if (const char* o = attr(atts, "Origin")) {
      const auto v = numbers(o, 3, "Origin");
      for (int a = 0; a < 3; ++a) l_.origin[a] = v[static_cast<std::size_t>(a)];
    }
    if (const char* d = attr(atts, "Direction")) {
      const auto v = numbers(d, 9, "Direction");
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) l_.axes[c][r] = v[static_cast<std::size_t>(3 * r + c)];
    }
    // Voxel (i, j, k) of the whole extent sits at Origin + Direction ((i, j, k) * Spacing).
    glm::dvec3 start(0.0);
    for (int a = 0; a < 3; ++a) start[a] = double(wholeExtent_[2 * a]) * l_.spacing[a];
    l_.origin += l_.axes * start;
  } else if (inside({"VTKFile", "ImageData"}) && name == "Piece") {
    if (sawPiece_) fail(l_.what, ": ImageData has several Pieces; Voxplore reads a single Piece");
    sawPiece_ = true;
    const char* e = attr(atts, "Extent");
    if (!e) fail(l_.what, ": Piece has no Extent");
    std::int64_t ext[6];
    extent(e, "Piece Extent", ext);
    if (!std::equal(ext, ext + 6, wholeExtent_))
      fail(l_.what,
           ": the Piece's Extent differs from the WholeExtent; Voxplore reads a single "
           "Piece covering the whole extent");
  } else if (inside({"VTKFile", "ImageData", "Piece"}) && name == "PointData") {
    if (const char* s = attr(atts, "Scalars")) scalars_ = s;
  } else if (inside({"VTKFile", "ImageData", "Piece", "PointData"}) && name == "DataArray") {
    dataArray(atts, true);
  } else if (inside({"VTKFile", "ImageData", "Piece", "CellData"}) && name == "DataArray") {
    dataArray(atts, false);
  } else if (inside({"VTKFile"}) && name == "AppendedData") {
    const char* enc = attr(atts, "encoding");
    const std::string e = enc ? enc : "";
    if (e != "raw" && e != "base64")
      fail(l_.what, ": AppendedData encoding = '", e.substr(0, 40), "', must be raw or base64");
    l_.appended = true;
    l_.appendedBase64 = e == "base64";
    stopAt_ = static_cast<std::uint64_t>(XML_GetCurrentByteIndex(parser_)) +
              static_cast<std::uint64_t>(XML_GetCurrentByteCount(parser_));
    stopped_ = true;
    XML_StopParser(parser_, XML_FALSE);
  }
  stack_.push_back(name);
}

void VtiParser::onStart(void* self, const XML_Char* name, const XML_Char** atts) {
  auto* p = static_cast<VtiParser*>(self);
  if (p->error_) return;
  try {
    p->start(name, atts);
  } catch (...) {
    p->error_ = std::current_exception();
    XML_StopParser(p->parser_, XML_FALSE);
  }
}

void VtiParser::onEnd(void* self, const XML_Char*) {
  auto* p = static_cast<VtiParser*>(self);
  if (p->error_ || p->stack_.empty()) return;
  p->stack_.pop_back();
  p->collecting_ = nullptr;
}

void VtiParser::onText(void* self, const XML_Char* s, int len) {
  auto* p = static_cast<VtiParser*>(self);
  if (p->collecting_ && p->stack_.size() == 5 && p->stack_.back() == "DataArray")
    p->collecting_->text.append(s, static_cast<std::size_t>(len));
}

VtiLayout VtiParser::run() {
  const std::uint64_t size = fileSize(l_.path);
  File file(l_.path, "rb");
  parser_ = XML_ParserCreate(nullptr);
  if (!parser_) fail(l_.what, ": cannot start the XML parser");
  struct Free {
    XML_Parser p;
    ~Free() { XML_ParserFree(p); }
  } free{parser_};
  XML_SetUserData(parser_, this);
  XML_SetElementHandler(parser_, &VtiParser::onStart, &VtiParser::onEnd);
  XML_SetCharacterDataHandler(parser_, &VtiParser::onText);
  std::vector<char> buf(1 << 16);
  std::uint64_t read = 0;
  while (true) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), file.get());
    read += n;
    const bool last = n == 0 || read >= size;
    const XML_Status st = XML_Parse(parser_, buf.data(), static_cast<int>(n), last);
    if (error_) std::rethrow_exception(error_);
    if (stopped_) break;
    if (st != XML_STATUS_OK)
      fail(l_.what, ": the XML is not well-formed at line ", XML_GetCurrentLineNumber(parser_),
           " (", XML_ErrorString(XML_GetErrorCode(parser_)), ")");
    if (last) break;
  }
  if (!sawImageData_) fail(l_.what, ": the file has no ImageData element");
  if (!sawPiece_) fail(l_.what, ": ImageData has no Piece");
  if (stopped_) {
    // The appended data start after the first '_' (whitespace may come before it).
    file.seek(stopAt_);
    int c;
    std::uint64_t at = stopAt_;
    while ((c = std::fgetc(file.get())) != EOF && std::isspace(c)) ++at;
    if (c != '_') fail(l_.what, ": AppendedData does not start with '_'");
    l_.appendedStart = at + 1;
  }
  return std::move(l_);
}

}  // namespace

VtiLayout parseVti(const std::string& path, const std::string& array, bool keepText) {
  VtiLayout l = VtiParser(path, array, keepText).run();
  if (!l.chosen) {
    std::string names, cells;
    for (const auto& a : l.arrays)
      (a.info.onPoints ? names : cells) +=
          ((a.info.onPoints ? names : cells).empty() ? "" : ", ") + a.info.name;
    if (!array.empty())
      fail(l.what, ": no PointData DataArray is named '", array, "'",
           names.empty() ? std::string() : " (the file has " + names + ")");
    if (!cells.empty() && names.empty())
      fail(l.what,
           ": the file has CellData only; the volume's values must be on points "
           "(PointData)");
    fail(l.what, ": PointData holds no DataArray");
  }
  const VtiArray& a = l.arrays[*l.chosen];
  const std::string field = "DataArray '" + a.info.name.substr(0, 40) + "'";
  if (!a.type)
    fail(l.what, ": ", field, " type = '", a.info.type.substr(0, 40),
         "' is not one Voxplore reads (Int8 to UInt64, Float32, Float64)");
  if (a.info.components != 1)
    fail(l.what, ": ", field, " has ", a.info.components,
         " components; Voxplore reads scalar arrays of 1 component");
  if (a.format == "appended" && !l.appended)
    fail(l.what, ": ", field, " is appended but the file has no AppendedData");
  return l;
}

Volume readVti(const std::string& path, const std::string& array, const Progress& progress) {
  const VtiLayout l = parseVti(path, array, true);
  Volume v = readVtiArray(l, progress);
  v.setSpacing(l.spacing);
  // Axes reversed so that spacing stays positive and the rest is a rotation (model section 1).
  applyOrientation(v, orientationOf(l.axes, l.origin, l.dims, l.spacing, l.what + ": Direction"));
  v.source = path;
  v.finalize();
  return v;
}

VtkDescription describeVti(const std::string& path, const std::string& array) {
  const VtiLayout l = parseVti(path, array, false);
  VtkDescription d;
  for (const auto& a : l.arrays) d.arrays.push_back(a.info);
  const VtiArray& a = l.arrays[*l.chosen];
  d.array = a.info.name;
  d.encoding = a.format == "appended" ? (l.appendedBase64 ? "appended base64" : "appended raw")
               : a.format == "binary" ? "inline base64"
                                      : "inline ascii";
  if (a.format != "ascii") {
    d.encoding += l.zlib ? ", zlib" : ", uncompressed";
    d.encoding += l.uint64Header ? ", UInt64 header" : ", UInt32 header";
    d.encoding += l.bigEndian ? ", big-endian" : ", little-endian";
  }
  VolumeHeader& h = d.header;
  h.format = "VTK ImageData";
  h.dims = l.dims;
  h.fileType = fileTypeName(*a.type);
  h.storedAs = storageTypeFor(*a.type);
  h.spacing = l.spacing;
  const Orientation o = orientationOf(l.axes, l.origin, l.dims, l.spacing, l.what + ": Direction");
  h.origin = o.origin;
  if (o.rotated()) h.direction = o.direction;
  h.compressed = l.zlib && a.format != "ascii";
  return d;
}

bool isVtiFile(const std::string& path) {
  const auto head = readHead(path, 512);
  const std::string s(head.begin(), head.end());
  const auto root = s.find("<VTKFile");
  return root != std::string::npos && s.find("ImageData", root) != std::string::npos;
}

}  // namespace voxplore
