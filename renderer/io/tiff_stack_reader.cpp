#include "io/tiff_stack_reader.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "io/file_util.h"
#include "io/oiio_text.h"
#include "io/ome_xml.h"

namespace voxplore {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool isSliceFile(const fs::directory_entry& entry) {
  std::error_code ec;
  if (!entry.is_regular_file(ec)) return false;
  const std::string name = entry.path().filename().string();
  if (name.empty() || name[0] == '.') return false;  // hidden files, macOS "._x.tif" forks
  const std::string ext = lower(entry.path().extension().string());
  return ext == ".tif" || ext == ".tiff" || ext == ".png";
}

/// Natural order: digit runs compare by value (slice2 < slice10), other characters without case;
/// ties fall back to plain comparison so the order is total.
bool naturalLess(const std::string& a, const std::string& b) {
  auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && digit(a[ie])) ++ie;
      while (je < b.size() && digit(b[je])) ++je;
      std::size_t is = i, js = j;  // skip leading zeros
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      const std::size_t la = ie - is, lb = je - js;
      if (la != lb) return la < lb;
      const int c = a.compare(is, la, b, js, lb);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      const int ca = std::tolower(static_cast<unsigned char>(a[i]));
      const int cb = std::tolower(static_cast<unsigned char>(b[j]));
      if (ca != cb) return ca < cb;
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return (a.size() - i) < (b.size() - j);
  return a < b;
}

// OIIO 2.4's TIFF reader reports a failed page seek with the thread's last libtiff message,
// which is never cleared: a stale message from an earlier file would look like a corrupt page
// directory, and a clean end of the pages would be indistinguishable from a broken page chain.
// Before each seek that may fail, we leave a known message there by opening a file that does
// not exist; a seek error still carrying it (or just the file name) is the clean end.
constexpr const char* kProbeMarker = "voxplore-tiff-probe-nonexistent";

void primeTiffErrors() {
  std::error_code ec;
  fs::path dir = fs::temp_directory_path(ec);
  if (ec) dir = ".";
  const std::string probe = (dir / kProbeMarker / "probe.tif").string();
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create("tiff");
  if (!in) return;
  OIIO::ImageSpec spec;
  in->open(probe, spec);
  in->geterror();
  OIIO::geterror();
}

std::string cleanError(const std::string& text) {
  if (text.find(kProbeMarker) != std::string::npos) return "unknown error";
  return oiioText(text);
}

std::unique_ptr<OIIO::ImageInput> openInput(const std::string& path) {
  primeTiffErrors();
  auto in = OIIO::ImageInput::open(path);
  if (!in) fail(baseName(path), ": cannot read the image (", cleanError(OIIO::geterror()), ")");
  return in;
}

/// Specs of every page (subimage) of an open file; a page directory that cannot be read is an
/// Error, not a silently shorter stack.
std::vector<OIIO::ImageSpec> pageSpecs(OIIO::ImageInput& in, const std::string& path) {
  std::vector<OIIO::ImageSpec> specs;
  specs.push_back(in.spec());
  for (int page = 1;; ++page) {
    in.geterror();
    primeTiffErrors();
    if (!in.seek_subimage(page, 0)) {
      const std::string e = in.geterror();
      if (!e.empty() && e != path && e.find(kProbeMarker) == std::string::npos)
        fail(baseName(path), ": page ", page + 1, " is truncated or corrupt (", oiioText(e), ")");
      break;
    }
    specs.push_back(in.spec());
  }
  return specs;
}

/// Storage type of a file pixel type, and whether that is a conversion.
std::optional<std::pair<VoxelType, bool>> storageFor(OIIO::TypeDesc t) {
  switch (t.basetype) {
    case OIIO::TypeDesc::UINT8:
      return std::pair{VoxelType::UInt8, false};
    case OIIO::TypeDesc::UINT16:
      return std::pair{VoxelType::UInt16, false};
    case OIIO::TypeDesc::INT16:
      return std::pair{VoxelType::Int16, false};
    case OIIO::TypeDesc::FLOAT:
      return std::pair{VoxelType::Float32, false};
    case OIIO::TypeDesc::INT8:
      return std::pair{VoxelType::Int16, true};
    case OIIO::TypeDesc::HALF:
    case OIIO::TypeDesc::DOUBLE:
    case OIIO::TypeDesc::UINT32:
    case OIIO::TypeDesc::INT32:
      return std::pair{VoxelType::Float32, true};
    default:
      return std::nullopt;
  }
}

struct Slice {
  std::string file;
  int page = 0;
  int channel = 0;   ///< the sample read of an interleaved (samples-per-pixel > 1) page
  std::string name;  ///< for messages: "a.tif" or "a.tif page 3"
  OIIO::ImageSpec spec;
};

/// Reads one slice's pixels into dst (nx*ny voxels of the volume's type). OIIO normalises
/// integer conversions, so only float-to-float conversion is left to it; other conversions
/// read the file's own type and convert the values here.
void readSlice(OIIO::ImageInput& in, const Slice& s, VoxelType type, std::uint8_t* dst) {
  const OIIO::TypeDesc t = s.spec.format;
  const std::size_t n = static_cast<std::size_t>(s.spec.width) * s.spec.height;
  in.geterror();
  bool ok = true;
  auto read = [&](OIIO::TypeDesc as, void* buffer) {
    ok = in.read_image(s.page, 0, s.channel, s.channel + 1, as, buffer);
  };
  if (!storageFor(t)->second) {
    read(t, dst);
  } else if (t.basetype == OIIO::TypeDesc::INT8) {
    std::vector<std::int8_t> buf(n);
    read(t, buf.data());
    auto* out = reinterpret_cast<std::int16_t*>(dst);
    for (std::size_t i = 0; i < n; ++i) out[i] = buf[i];
  } else if (t.basetype == OIIO::TypeDesc::UINT32) {
    std::vector<std::uint32_t> buf(n);
    read(t, buf.data());
    auto* out = reinterpret_cast<float*>(dst);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(buf[i]);
  } else if (t.basetype == OIIO::TypeDesc::INT32) {
    std::vector<std::int32_t> buf(n);
    read(t, buf.data());
    auto* out = reinterpret_cast<float*>(dst);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(buf[i]);
  } else {
    VX_CHECK(type == VoxelType::Float32);
    read(OIIO::TypeDesc::FLOAT, dst);  // half, double
  }
  // OIIO 2.4 can report a failed strip read only through geterror() and still return true.
  const std::string e = in.geterror();
  if (!ok || !e.empty()) fail(s.name, ": cannot read the pixels (", oiioText(e), ")");
}

/// Our names for OIIO pixel types ("uint32", not OIIO's "uint").
std::string typeName(OIIO::TypeDesc t) {
  switch (t.basetype) {
    case OIIO::TypeDesc::UINT8:
      return "uint8";
    case OIIO::TypeDesc::INT8:
      return "int8";
    case OIIO::TypeDesc::UINT16:
      return "uint16";
    case OIIO::TypeDesc::INT16:
      return "int16";
    case OIIO::TypeDesc::UINT32:
      return "uint32";
    case OIIO::TypeDesc::INT32:
      return "int32";
    case OIIO::TypeDesc::UINT64:
      return "uint64";
    case OIIO::TypeDesc::INT64:
      return "int64";
    case OIIO::TypeDesc::HALF:
      return "float16";
    case OIIO::TypeDesc::FLOAT:
      return "float32";
    case OIIO::TypeDesc::DOUBLE:
      return "float64";
    default:
      return t.c_str();
  }
}

std::string describe(const OIIO::ImageSpec& s) {
  return format(s.width, " x ", s.height, " ", typeName(s.format));
}

}  // namespace

bool isImageStackFolder(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return false;
  for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec))
    if (isSliceFile(*it)) return true;
  return false;
}

namespace {

/// The stack's slices, checked for one size and type, before anything is allocated.
struct Stack {
  std::vector<Slice> slices;
  std::unique_ptr<OIIO::ImageInput> stackInput;  ///< the multi-page file, kept open
  VoxelType type = VoxelType::UInt8;
  bool converted = false;
  OIIO::TypeDesc format;
  Dims dims{0, 0, 0};
  std::optional<OmePixels> ome;
  std::vector<std::string> channels;  ///< names ("" unnamed), when the stack has several
  std::size_t channel = 0;            ///< the one read
};

/// An OME-TIFF's pages for one channel (of time point 0) in z order, by its DimensionOrder; or
/// an interleaved page's sample. Sets the channel list (when there are several).
void chooseChannel(std::vector<Slice>& slices, const OmePixels& ome,
                   std::optional<std::size_t> channel, const std::string& what, Stack& out) {
  const int samples = slices[0].spec.nchannels;
  const bool interleaved = samples > 1;
  const std::size_t count = interleaved ? static_cast<std::size_t>(samples) : ome.sizeC;
  for (std::size_t c = 0; c < count && count > 1; ++c)
    out.channels.push_back(c < ome.channels.size() ? ome.channels[c].name : "");
  out.channel = channel.value_or(0);
  if (out.channel >= count)
    fail(what, ": channel ", out.channel, " does not exist (the stack has ", count, " channel",
         count == 1 ? "" : "s", ", 0 to ", count - 1, ")");
  if (interleaved) {
    for (Slice& s : slices) s.channel = static_cast<int>(out.channel);
    return;
  }
  const std::size_t planes = ome.sizeZ * ome.sizeC * ome.sizeT;
  if (slices.size() < planes)
    fail(what, ": the OME-XML declares ", planes, " planes (SizeZ ", ome.sizeZ, ", SizeC ",
         ome.sizeC, ", SizeT ", ome.sizeT, "), but the file has ", slices.size(), " pages");
  std::vector<Slice> chosen;
  for (std::size_t z = 0; z < ome.sizeZ; ++z) chosen.push_back(slices[ome.page(z, out.channel, 0)]);
  slices = std::move(chosen);
}

Stack parseStack(const std::string& pathOrFolder, std::optional<std::size_t> channel) {
  const std::string what = baseName(pathOrFolder);
  std::error_code ec;
  const auto status = fs::status(pathOrFolder, ec);
  if (ec || !fs::exists(status)) fail(what, ": no such file or folder");
  const bool folder = fs::is_directory(status);

  // 1. Every slice's spec, before anything is allocated.
  std::vector<Slice> slices;
  std::unique_ptr<OIIO::ImageInput> stackInput;  // the multi-page file, kept open
  if (folder) {
    std::vector<fs::path> files;
    for (fs::directory_iterator it(pathOrFolder, ec), end; !ec && it != end; it.increment(ec))
      if (isSliceFile(*it)) files.push_back(it->path());
    if (ec) fail(what, ": cannot list the folder (", ec.message(), ")");
    if (files.empty()) fail(what, ": no .tif, .tiff or .png slices in the folder");
    std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
      return naturalLess(a.filename().string(), b.filename().string());
    });
    for (const fs::path& f : files) {
      const std::string file = f.string();
      auto in = openInput(file);
      const std::vector<OIIO::ImageSpec> specs = pageSpecs(*in, file);
      if (specs.size() > 1)
        fail(baseName(file), ": ", specs.size(), " pages, a slice in a folder must have 1");
      slices.push_back({file, 0, 0, baseName(file), specs[0]});
    }
  } else {
    if (!fs::is_regular_file(status)) fail(what, ": not a regular file or folder");
    stackInput = openInput(pathOrFolder);
    const std::vector<OIIO::ImageSpec> specs = pageSpecs(*stackInput, pathOrFolder);
    for (std::size_t p = 0; p < specs.size(); ++p) {
      std::string name = specs.size() > 1 ? format(what, " page ", p + 1) : what;
      slices.push_back({pathOrFolder, static_cast<int>(p), 0, std::move(name), specs[p]});
    }
  }
  Stack out;
  const std::string description = slices[0].spec.get_string_attribute("ImageDescription");
  if (!folder && looksLikeOmeXml(description)) out.ome = parseOmeXml(description, what);
  if (out.ome) {
    chooseChannel(slices, *out.ome, channel, what, out);
  } else if (slices[0].spec.nchannels > 1 && channel) {
    // Interleaved samples without OME-XML: the channel asked for.
    OmePixels plain;
    chooseChannel(slices, plain, channel, what, out);
  } else if (channel && *channel != 0) {
    fail(what, ": channel ", *channel, " does not exist (the stack has 1 channel)");
  }

  // 2. Consistency: grayscale 2D slices of one supported type and size.
  const OIIO::ImageSpec& first = slices[0].spec;
  for (const Slice& s : slices) {
    if (s.spec.depth > 1)
      fail(s.name, ": a 3D image (depth ", s.spec.depth, "), must be a 2D slice");
    if (s.spec.nchannels != 1 && s.channel >= s.spec.nchannels)
      fail(s.name, ": ", s.spec.nchannels, " channels, but channel ", s.channel, " was chosen");
    if (s.spec.nchannels != 1 && out.channels.empty())
      fail(s.name, ": ", s.spec.nchannels, " channels; choose one with --channel (0 to ",
           s.spec.nchannels - 1, ")");
    if (!storageFor(s.spec.format))
      fail(s.name, ": pixel type ", typeName(s.spec.format), " is not supported");
    // OIIO 2.4's TIFF reader never copies 64-bit samples out of its scratch buffer: the read
    // "succeeds" with zeros. Refuse rather than load a blank volume.
    if (s.spec.format.basetype == OIIO::TypeDesc::DOUBLE)
      fail(s.name, ": float64 pixels cannot be read through OpenImageIO, save as float32");
    if (s.spec.width != first.width || s.spec.height != first.height ||
        s.spec.format != first.format)
      fail(s.name, ": ", describe(s.spec), ", but ", slices[0].name, " is ", describe(first));
  }
  std::tie(out.type, out.converted) = *storageFor(first.format);
  out.format = first.format;
  out.dims = Dims{first.width, first.height, static_cast<std::int64_t>(slices.size())};
  checkedVolumeBytes(out.dims, voxelSize(out.type), what);
  out.slices = std::move(slices);
  out.stackInput = std::move(stackInput);
  return out;
}

}  // namespace

namespace {

/// The spacing an OME-TIFF's physical sizes give, in micrometres (1 where not given).
glm::dvec3 omeSpacing(const Stack& st) {
  glm::dvec3 s(1.0);
  if (st.ome)
    for (int a = 0; a < 3; ++a)
      if (const auto& p = st.ome->physicalSize[static_cast<std::size_t>(a)]) s[a] = *p;
  return s;
}

bool hasPhysicalSize(const Stack& st) {
  return st.ome && (st.ome->physicalSize[0] || st.ome->physicalSize[1] || st.ome->physicalSize[2]);
}

}  // namespace

VolumeHeader probeTiffStack(const std::string& pathOrFolder, std::optional<std::size_t> channel) {
  const Stack st = parseStack(pathOrFolder, channel);
  VolumeHeader h;
  h.format = st.ome ? "OME-TIFF" : "TIFF stack";
  h.dims = st.dims;
  h.fileType = typeName(st.format);
  h.storedAs = st.type;
  h.spacing = omeSpacing(st);
  if (hasPhysicalSize(st)) h.unit = "\u00b5m";
  h.channels = st.channels;
  h.channel = st.channel;
  return h;
}

Volume readTiffStack(const std::string& pathOrFolder, const Progress& progress,
                     std::optional<std::size_t> channel) {
  const std::string what = baseName(pathOrFolder);
  Stack st = parseStack(pathOrFolder, channel);
  const std::vector<Slice>& slices = st.slices;
  std::unique_ptr<OIIO::ImageInput>& stackInput = st.stackInput;
  const VoxelType type = st.type;
  const Dims dims = st.dims;

  // 3. Allocate, then read slice by slice.
  Volume volume(dims, type, omeSpacing(st));
  const std::size_t sliceBytes =
      static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) * voxelSize(type);
  for (std::size_t z = 0; z < slices.size(); ++z) {
    const Slice& s = slices[z];
    std::uint8_t* dst = volume.data() + z * sliceBytes;
    if (stackInput) {
      readSlice(*stackInput, s, type, dst);
    } else {
      auto in = openInput(s.file);
      readSlice(*in, s, type, dst);
    }
    if (progress && !progress(static_cast<double>(z + 1) / static_cast<double>(slices.size())))
      fail("loading cancelled");
  }
  stackInput.reset();

  if (st.converted)
    volume.notes().push_back(
        format(typeName(st.format), " pixels converted to ", voxelTypeName(type)));
  if (!st.channels.empty())
    volume.notes().push_back(format(
        "channel ", st.channel, " of ", st.channels.size(), " read",
        st.channels[st.channel].empty() ? std::string() : " (" + st.channels[st.channel] + ")"));
  if (!hasPhysicalSize(st))
    volume.notes().push_back("voxel spacing is not read from image stacks, set to 1 x 1 x 1");
  volume.finalize();
  volume.source = pathOrFolder;
  return volume;
}

}  // namespace voxplore
