#include "io/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parse.h"
#include "core/volume.h"
#include "io/file_util.h"
#include "io/oiio_text.h"

namespace voxplore {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "voxplore:";

enum class Format { Png, Tiff, Exr };

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

std::string escapeValue(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else
      out += c;
  }
  return out;
}

std::string unescapeValue(const std::string& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] == '\\' && i + 1 < v.size()) {
      const char n = v[++i];
      out += n == 'n' ? '\n' : n == 'r' ? '\r' : n;
    } else {
      out += v[i];
    }
  }
  return out;
}

bool isKeyLine(const std::string& line) {
  return startsWith(line, kPrefix) && line.find('=') != std::string::npos;
}

/// Splits an ImageDescription written by writeImage into the free description and the trailing
/// block of "voxplore:<key>=<value>" lines.
void splitDescription(const std::string& text, std::string& description,
                      std::vector<std::string>& keyLines) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto nl = text.find('\n', start);
    if (nl == std::string::npos) {
      lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  std::size_t first = lines.size();
  while (first > 0 && isKeyLine(lines[first - 1])) --first;
  description.clear();
  for (std::size_t i = 0; i < first; ++i) {
    if (i) description += '\n';
    description += lines[i];
  }
  keyLines.assign(lines.begin() + static_cast<std::ptrdiff_t>(first), lines.end());
}

template <typename T>
std::vector<T> quantiseImage(const Image& image, const ImageWriteOptions& options, int channels) {
  const float maxv = static_cast<float>(std::numeric_limits<T>::max());
  std::vector<T> out(image.pixels.size() * static_cast<std::size_t>(channels));
  const glm::vec4 bg = options.background;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const glm::vec4 p = image.pixels[i];
    T* o = &out[i * static_cast<std::size_t>(channels)];
    if (options.transparent) {
      const float a = p.a;
      for (int c = 0; c < 3; ++c) o[c] = static_cast<T>(a > 0.0f ? quantise(p[c] / a, maxv) : 0u);
      o[3] = static_cast<T>(quantise(a, maxv));
    } else {
      for (int c = 0; c < 3; ++c)
        o[c] = static_cast<T>(quantise(p[c] + (1.0f - p.a) * bg[c], maxv));
    }
  }
  return out;
}

void addMetadata(OIIO::ImageSpec& spec, const ImageWriteOptions& options, Format fileFormat,
                 const std::string& what) {
  bool hasDescription = false;
  std::string description;
  std::string keyLines;
  for (const auto& [key, value] : options.metadata) {
    if (key.empty()) fail(what, ": a metadata key is empty");
    spec.attribute(kPrefix + key, value);
    if (key == "description") {
      hasDescription = true;
      description = value;
    } else {
      keyLines += std::string("\n") + kPrefix + key + "=" + escapeValue(value);
    }
  }
  const bool write = hasDescription || (fileFormat == Format::Tiff && !options.metadata.empty());
  if (!write) return;
  // Without a description the text starts with the first key line (drop its leading newline).
  std::string text =
      hasDescription ? description + keyLines : keyLines.substr(keyLines.empty() ? 0 : 1);
  spec.attribute("ImageDescription", text);
}

/// OIIO's encoders write through this proxy into an AtomicFile, so every byte is checked: OIIO
/// 2.4's PNG writer ignores failed writes of its own (a full disk gave a truncated PNG and
/// success). Only a failure is kept here, to be rethrown once OIIO returns: the encoders are C
/// libraries (libpng, libtiff) that an exception must not unwind through.
class AtomicFileProxy final : public OIIO::Filesystem::IOProxy {
 public:
  explicit AtomicFileProxy(AtomicFile& file) : IOProxy(file.path(), Write), file_(file) {}
  const char* proxytype() const override { return "voxplore-atomic-file"; }
  bool seek(int64_t offset) override {
    if (offset < 0) return false;
    m_pos = offset;
    return true;
  }
  size_t read(void* buf, size_t size) override {
    const size_t n = pread(buf, size, m_pos);
    m_pos += static_cast<int64_t>(n);
    return n;
  }
  size_t write(const void* buf, size_t size) override {
    const size_t n = pwrite(buf, size, m_pos);
    m_pos += static_cast<int64_t>(n);
    return n;
  }
  size_t pread(void* buf, size_t size, int64_t offset) override {
    std::lock_guard<std::mutex> lock(mutex_);
    return offset < 0 ? 0 : file_.readAt(static_cast<std::uint64_t>(offset), buf, size);
  }
  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure_ || offset < 0) return 0;
    try {
      file_.writeAt(static_cast<std::uint64_t>(offset), buf, size);
      return size;
    } catch (...) {
      failure_ = std::current_exception();
      return 0;
    }
  }
  size_t size() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<size_t>(file_.size());
  }
  /// Rethrows the Error of the first write that failed, if any.
  void rethrowFailure() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure_) std::rethrow_exception(failure_);
  }

 private:
  AtomicFile& file_;
  mutable std::mutex mutex_;
  std::exception_ptr failure_;
};

}  // namespace

void writeImage(const Image& image, const std::string& path, const ImageWriteOptions& options) {
  const std::string what = baseName(path);
  const std::string ext = asciiLower(fs::path(path).extension().string());
  Format fileFormat;
  if (ext == ".png")
    fileFormat = Format::Png;
  else if (ext == ".tif" || ext == ".tiff")
    fileFormat = Format::Tiff;
  else if (ext == ".exr")
    fileFormat = Format::Exr;
  else
    fail(what, ": unsupported image format, use .png, .tif or .exr");

  if (image.width <= 0 || image.height <= 0)
    fail(what, ": the image is empty (", image.width, " x ", image.height, " pixels)");
  VX_CHECK_EQ(image.pixels.size(), static_cast<std::size_t>(image.width) * image.height);

  // Create the file first: a folder that cannot take it is refused before any encoding.
  AtomicFile file(path);

  const int channels = fileFormat == Format::Exr || options.transparent ? 4 : 3;
  const OIIO::TypeDesc type = fileFormat == Format::Png    ? OIIO::TypeDesc::UINT8
                              : fileFormat == Format::Tiff ? OIIO::TypeDesc::UINT16
                                                           : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(image.width, image.height, channels, type);
  // Straight alpha must be declared, otherwise OIIO divides the colour by alpha once more.
  if (fileFormat != Format::Exr && options.transparent) spec.attribute("oiio:UnassociatedAlpha", 1);
  if (fileFormat == Format::Exr) spec.attribute("oiio:ColorSpace", "Linear");
  spec.attribute("Software", "Voxplore");
  addMetadata(spec, options, fileFormat, what);

  std::vector<std::uint8_t> bytes8;
  std::vector<std::uint16_t> bytes16;
  const void* data = image.pixels.data();
  if (fileFormat == Format::Png) {
    bytes8 = quantiseImage<std::uint8_t>(image, options, channels);
    data = bytes8.data();
  } else if (fileFormat == Format::Tiff) {
    bytes16 = quantiseImage<std::uint16_t>(image, options, channels);
    data = bytes16.data();
  }

  // (Before the output, which may still write through it when it dies.)
  AtomicFileProxy proxy(file);
  void* proxyPointer = &proxy;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxyPointer);
  // Create by format name: OIIO encodes through the proxy, never opening `path` itself.
  const char* formatName = fileFormat == Format::Png    ? "png"
                           : fileFormat == Format::Tiff ? "tiff"
                                                        : "openexr";
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(formatName);
  if (!out) file.fail(oiioText(OIIO::geterror()));
  VX_CHECK(out->supports("ioproxy"));
  // A failed write of ours is the cause to report, whatever OIIO made of it.
  const auto check = [&](bool ok) {
    proxy.rethrowFailure();
    if (!ok) file.fail(oiioText(out->geterror()));
  };
  check(out->open(path, spec));
  check(out->write_image(type, data));
  check(out->close());
  // Only the return values count: OIIO 2.4 with libtiff 4.5 leaves "failed
  // TIFFWriteCustomDirectory() of the Exif data" pending after every good TIFF write.
  out->geterror();
  out.reset();
  file.commit();
}

namespace {

std::unique_ptr<OIIO::ImageInput> openImage(const std::string& path,
                                            const OIIO::ImageSpec* config) {
  const std::string what = baseName(path);
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) fail(what, ": no such file");
  if (!fs::is_regular_file(status)) fail(what, ": not a regular file");
  auto in = OIIO::ImageInput::open(path, config);
  if (!in) fail(what, ": cannot read the image (", oiioText(OIIO::geterror()), ")");
  return in;
}

}  // namespace

Image readImage(const std::string& path) {
  const std::string what = baseName(path);
  // Ask for the stored values of straight-alpha files; we premultiply in float ourselves
  // (OIIO would otherwise premultiply in the file's 8/16-bit precision).
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = openImage(path, &config);
  const OIIO::ImageSpec spec = in->spec();
  if (spec.depth > 1) fail(what, ": a 3D image (depth ", spec.depth, "), must be 2D");
  // OIIO 2.4's TIFF reader returns zeros for 64-bit samples (see tiff_stack_reader.cpp).
  if (spec.format.basetype == OIIO::TypeDesc::DOUBLE && std::string(in->format_name()) == "tiff")
    fail(what, ": float64 pixels cannot be read through OpenImageIO, save as float32");
  const int nch = spec.nchannels;
  if (nch < 1) fail(what, ": ", nch, " channels, must be at least 1");
  checkedVolumeBytes(Dims{spec.width, spec.height, 1},
                     sizeof(float) * static_cast<std::size_t>(nch), what);

  const std::size_t count = static_cast<std::size_t>(spec.width) * spec.height * nch;
  const OIIO::TypeDesc native = spec.format;
  std::vector<float> values(count);
  std::string failure;
  in->geterror();  // discard anything left from opening
  bool ok = true;
  if (native == OIIO::TypeDesc::UINT8 || native == OIIO::TypeDesc::UINT16) {
    // Scale by exactly 1/255 or 1/65535 here so quantised values come back exactly.
    const bool is8 = native == OIIO::TypeDesc::UINT8;
    std::vector<std::uint8_t> raw(count * (is8 ? 1 : 2));
    ok = in->read_image(0, 0, 0, nch, native, raw.data());
    if (is8) {
      for (std::size_t i = 0; i < count; ++i) values[i] = raw[i] / 255.0f;
    } else {
      const auto* r16 = reinterpret_cast<const std::uint16_t*>(raw.data());
      for (std::size_t i = 0; i < count; ++i) values[i] = r16[i] / 65535.0f;
    }
  } else {
    // Other integer types come normalised by OIIO; floats are kept as they are.
    ok = in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, values.data());
    if (!native.is_floating_point())
      for (float& v : values) v = std::clamp(v, 0.0f, 1.0f);
  }
  // OIIO 2.4 may report a failed strip read only through geterror() and still return true.
  failure = in->geterror();
  if (!ok || !failure.empty()) fail(what, ": cannot read the pixels (", oiioText(failure), ")");

  int alpha = spec.alpha_channel;
  if (alpha < 0 || alpha >= nch) alpha = (nch == 2 || nch == 4) ? nch - 1 : -1;
  const bool straight = alpha >= 0 && spec.get_int_attribute("oiio:UnassociatedAlpha", 0) != 0;
  const bool gray = nch < 3;

  Image image(spec.width, spec.height);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float* v = &values[i * static_cast<std::size_t>(nch)];
    glm::vec4 p = gray ? glm::vec4(v[0], v[0], v[0], 1.0f) : glm::vec4(v[0], v[1], v[2], 1.0f);
    if (alpha >= 0) p.a = v[alpha];
    if (straight) {
      p.r *= p.a;
      p.g *= p.a;
      p.b *= p.a;
    }
    image.pixels[i] = p;
  }
  return image;
}

std::string readImageAttribute(const std::string& path, const std::string& name) {
  auto in = openImage(path, nullptr);
  const OIIO::ImageSpec& spec = in->spec();
  if (const OIIO::ParamValue* p = spec.find_attribute(name)) return p->get_string();
  if (!startsWith(name, kPrefix)) return "";
  // TIFF: custom attributes live in the ImageDescription lines written by writeImage.
  std::string description;
  std::vector<std::string> keyLines;
  splitDescription(spec.get_string_attribute("ImageDescription"), description, keyLines);
  if (name == std::string(kPrefix) + "description") return description;
  const std::string lead = name + "=";
  for (const std::string& line : keyLines)
    if (startsWith(line, lead)) return unescapeValue(line.substr(lead.size()));
  return "";
}

std::uint32_t quantise(float x, float maxv) {
  const float v = x * maxv;
  if (!(v > 0.0f)) return 0;
  if (v >= maxv) return static_cast<std::uint32_t>(maxv);
  return static_cast<std::uint32_t>(std::lround(v));
}

}  // namespace voxplore
