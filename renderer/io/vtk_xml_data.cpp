// Decoding one DataArray of an XML ImageData file: inline ascii text, base64 (inline or
// appended) and raw appended bytes, uncompressed (a header with the byte count, then the bytes)
// or vtkZLibDataCompressor blocks (a header with the number of blocks, the block size, the last
// block's size and each block's compressed size). Every size is checked against the extent and
// against what the file can hold before anything is allocated or inflated.
#include <zlib.h>

#include <charconv>
#include <cstring>
#include <limits>
#include <string_view>

#include "core/error.h"
#include "io/vtk_xml.h"

namespace voxplore {

namespace {

/// Bytes of an array's data, read in order.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// Reads up to n bytes; fewer only at the end of the data.
  virtual std::size_t read(std::uint8_t* dst, std::size_t n) = 0;
  /// The most bytes that can still come.
  virtual std::uint64_t bound() const = 0;
};

/// Raw appended bytes from a byte offset of the file.
class RawSource : public ByteSource {
 public:
  RawSource(const std::string& path, std::uint64_t offset)
      : file_(path, "rb"), left_(offset <= fileSize(path) ? fileSize(path) - offset : 0) {
    if (left_ > 0) file_.seek(offset);
  }
  std::size_t read(std::uint8_t* dst, std::size_t n) override {
    const std::size_t got = left_ == 0 ? 0 : std::fread(dst, 1, n, file_.get());
    left_ -= std::min<std::uint64_t>(left_, got);
    return got;
  }
  std::uint64_t bound() const override { return left_; }

 private:
  File file_;
  std::uint64_t left_;
};

/// Base64 characters, from memory (inline text) or from the file (appended); the data end at
/// the end, or at a '<' (the closing tag).
class Base64Source : public ByteSource {
 public:
  Base64Source(std::string_view text, std::string what) : text_(text), what_(std::move(what)) {}
  Base64Source(const std::string& path, std::uint64_t offset, std::string what)
      : file_(std::make_unique<File>(path, "rb")),
        fileLeft_(offset <= fileSize(path) ? fileSize(path) - offset : 0),
        what_(std::move(what)) {
    if (fileLeft_ > 0) file_->seek(offset);
  }

  std::size_t read(std::uint8_t* dst, std::size_t n) override {
    std::size_t got = 0;
    while (got < n) {
      if (have_ == 0 && !decodeQuad()) break;
      const std::size_t k = std::min(n - got, have_);
      std::memcpy(dst + got, out_ + (3 - have_), k);
      // out_ holds the quad's bytes at its end: take them from the front.
      have_ -= k;
      got += k;
    }
    return got;
  }
  std::uint64_t bound() const override {
    const std::uint64_t chars = file_ ? fileLeft_ + (bufEnd_ - bufAt_) : text_.size() - at_;
    return chars / 4 * 3 + 3 + have_;
  }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
  std::unique_ptr<File> file_;
  std::uint64_t fileLeft_ = 0;
  char buf_[1 << 16];
  std::size_t bufAt_ = 0, bufEnd_ = 0;
  std::string what_;
  std::uint8_t out_[3];
  std::size_t have_ = 0;
  bool ended_ = false;

  int next() {
    if (!file_) return at_ < text_.size() ? static_cast<unsigned char>(text_[at_++]) : -1;
    if (bufAt_ == bufEnd_) {
      if (fileLeft_ == 0) return -1;
      bufEnd_ = std::fread(buf_, 1, std::min<std::uint64_t>(sizeof buf_, fileLeft_), file_->get());
      bufAt_ = 0;
      fileLeft_ -= bufEnd_;
      if (bufEnd_ == 0) {
        fileLeft_ = 0;
        return -1;
      }
    }
    return static_cast<unsigned char>(buf_[bufAt_++]);
  }
  static int value(int c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  }
  /// Decodes the next four characters into out_; false at the end of the data.
  bool decodeQuad() {
    if (ended_) return false;
    int v[4], n = 0, pad = 0;
    while (n < 4) {
      const int c = next();
      if (c == -1 || c == '<') {
        ended_ = true;
        if (n == 0) return false;
        fail(what_, ": base64 data end inside a group of four characters");
      }
      if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
      if (c == '=') {
        if (n < 2) fail(what_, ": base64 data have '=' padding in the wrong place");
        v[n++] = 0;
        ++pad;
        continue;
      }
      const int x = value(c);
      if (x < 0 || pad > 0) fail(what_, ": base64 data hold an invalid character");
      v[n++] = x;
    }
    const std::uint32_t bits = std::uint32_t(v[0]) << 18 | std::uint32_t(v[1]) << 12 |
                               std::uint32_t(v[2]) << 6 | std::uint32_t(v[3]);
    const std::uint8_t bytes[3] = {std::uint8_t(bits >> 16), std::uint8_t(bits >> 8),
                                   std::uint8_t(bits)};
    have_ = static_cast<std::size_t>(3 - pad);
    std::memcpy(out_ + (3 - have_), bytes, have_);
    return true;
  }
};

/// One header integer (UInt32 or UInt64, in the file's byte order).
std::uint64_t headerInt(ByteSource& src, const VtiLayout& l, const std::string& what) {
  std::uint8_t b[8] = {};
  const std::size_t n = l.uint64Header ? 8 : 4;
  if (src.read(b, n) != n) fail(what, ": the data end inside their header");
  if (l.bigEndian) std::reverse(b, b + n);
  std::uint64_t v = 0;
  for (std::size_t i = n; i-- > 0;) v = v << 8 | b[i];
  return v;
}

void readExactly(ByteSource& src, std::uint8_t* dst, std::uint64_t bytes, const std::string& what,
                 const Progress& progress) {
  constexpr std::uint64_t kChunk = 8u << 20;
  for (std::uint64_t done = 0; done < bytes;) {
    const std::size_t n = static_cast<std::size_t>(std::min(kChunk, bytes - done));
    const std::size_t got = src.read(dst + done, n);
    done += got;
    if (got < n) fail(what, ": the data end after ", done, " of ", bytes, " bytes");
    if (progress && !progress(double(done) / double(bytes))) fail("loading cancelled");
  }
}

Volume readUncompressed(ByteSource& src, const VtiLayout& l, FileType t, const std::string& what,
                        const Progress& progress) {
  const std::uint64_t expected = checkedVolumeBytes(l.dims, fileTypeSize(t), l.what);
  const std::uint64_t declared = headerInt(src, l, what);
  if (declared != expected)
    fail(what, ": the data declare ", declared, " bytes, the extent needs ", expected);
  if (src.bound() < declared)
    fail(what, ": the data declare ", declared, " bytes but the file holds at most ", src.bound());
  PayloadBuffer buf(l.dims, t, l.what);
  readExactly(src, buf.data(), buf.bytes(), what, progress);
  return buf.finish(l.bigEndian);
}

Volume readZlib(ByteSource& src, const VtiLayout& l, FileType t, const std::string& what,
                const Progress& progress) {
  const std::uint64_t expected = checkedVolumeBytes(l.dims, fileTypeSize(t), l.what);
  const std::uint64_t blocks = headerInt(src, l, what);
  const std::uint64_t blockSize = headerInt(src, l, what);
  const std::uint64_t lastSize = headerInt(src, l, what);
  const std::uint64_t intBytes = l.uint64Header ? 8 : 4;
  if (blocks > src.bound() / intBytes)
    fail(what, ": the zlib header declares ", blocks, " blocks, more than the file can hold");
  if (blocks == 0 && expected > 0) fail(what, ": the zlib header declares no blocks");
  if (blockSize == 0 || lastSize > blockSize)
    fail(what, ": the zlib header's block size ", blockSize, " and last block size ", lastSize,
         " do not fit (the last must not exceed the block size, which must be > 0)");
  const std::uint64_t full = lastSize == 0 ? blocks : blocks - 1;
  if (full > 0 && blockSize > expected / full)
    fail(what, ": the zlib blocks hold more than the ", expected, " bytes the extent needs");
  const std::uint64_t total = full * blockSize + lastSize;
  if (total != expected)
    fail(what, ": the zlib blocks hold ", total, " bytes, the extent needs ", expected);
  std::vector<std::uint64_t> sizes(blocks);
  std::uint64_t sum = 0, largest = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    sizes[b] = headerInt(src, l, what);
    const std::uint64_t out = b + 1 == blocks && lastSize != 0 ? lastSize : blockSize;
    if (sizes[b] == 0 || out > maxInflatedBytes(sizes[b]))
      fail(what, ": zlib block ", b, " of ", sizes[b], " bytes cannot inflate to ", out);
    sum += std::min(sizes[b], src.bound() + 1);
    largest = std::max(largest, sizes[b]);
  }
  if (sum > src.bound())
    fail(what, ": the zlib blocks declare ", sum, " compressed bytes but the file holds at most ",
         src.bound());
  PayloadBuffer buf(l.dims, t, l.what, largest);
  std::vector<std::uint8_t> in(largest);
  std::uint64_t at = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const std::uint64_t out = b + 1 == blocks && lastSize != 0 ? lastSize : blockSize;
    if (src.read(in.data(), sizes[b]) != sizes[b])
      fail(what, ": the data end inside zlib block ", b);
    uLongf produced = static_cast<uLongf>(out);
    const int rc = uncompress(buf.data() + at, &produced, in.data(), static_cast<uLong>(sizes[b]));
    if (rc != Z_OK || produced != out)
      fail(what, ": zlib block ", b, " is corrupt or does not inflate to its ", out, " bytes");
    at += out;
    if (progress && !progress(double(at) / double(expected))) fail("loading cancelled");
  }
  return buf.finish(l.bigEndian);
}

template <typename T>
void parseAscii(std::string_view text, std::uint8_t* dst, std::uint64_t n, const std::string& what,
                const std::string& type, const Progress& progress) {
  std::size_t at = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    if (at == text.size()) fail(what, " holds ", i, " of the ", n, " values the extent needs");
    std::size_t end = at;
    while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end]))) ++end;
    T v{};
    const auto r = std::from_chars(text.data() + at, text.data() + end, v);
    if (r.ec != std::errc() || r.ptr != text.data() + end)
      fail(what, " value ", i, " = '", text.substr(at, std::min<std::size_t>(end - at, 40)),
           "' is not a valid ", type, " value");
    std::memcpy(dst + i * sizeof(T), &v, sizeof v);
    at = end;
    if (progress && (i & 0xfffff) == 0xfffff && !progress(double(i) / double(n)))
      fail("loading cancelled");
  }
  while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
  if (at != text.size()) fail(what, " holds more values than the ", n, " the extent needs");
}

Volume readAscii(const VtiArray& a, const VtiLayout& l, FileType t, const std::string& what,
                 const Progress& progress) {
  PayloadBuffer buf(l.dims, t, l.what);
  const std::uint64_t n = buf.bytes() / fileTypeSize(t);
  const std::string_view s = a.text;
  switch (t) {
    case FileType::Int8:
      parseAscii<std::int8_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::UInt8:
      parseAscii<std::uint8_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::Int16:
      parseAscii<std::int16_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::UInt16:
      parseAscii<std::uint16_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::Int32:
      parseAscii<std::int32_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::UInt32:
      parseAscii<std::uint32_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::Int64:
      parseAscii<std::int64_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::UInt64:
      parseAscii<std::uint64_t>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::Float32:
      parseAscii<float>(s, buf.data(), n, what, a.info.type, progress);
      break;
    case FileType::Float64:
      parseAscii<double>(s, buf.data(), n, what, a.info.type, progress);
      break;
  }
  return buf.finish(false);
}

}  // namespace

Volume readVtiArray(const VtiLayout& l, const Progress& progress) {
  const VtiArray& a = l.arrays[*l.chosen];
  const FileType t = *a.type;
  const std::string what = l.what + ": DataArray '" + a.info.name.substr(0, 40) + "'";
  if (a.format == "ascii") return readAscii(a, l, t, what, progress);
  std::unique_ptr<ByteSource> src;
  if (a.format == "binary") {
    src = std::make_unique<Base64Source>(a.text, what);
  } else {
    if (a.offset > std::numeric_limits<std::uint64_t>::max() - l.appendedStart ||
        l.appendedStart + a.offset >= fileSize(l.path))
      fail(what, ": offset ", a.offset, " is beyond the end of the file");
    if (l.appendedBase64)
      src = std::make_unique<Base64Source>(l.path, l.appendedStart + a.offset, what);
    else
      src = std::make_unique<RawSource>(l.path, l.appendedStart + a.offset);
  }
  return l.zlib ? readZlib(*src, l, t, what, progress)
                : readUncompressed(*src, l, t, what, progress);
}

}  // namespace voxplore
