// Writes NIfTI-1 files for the tests, with every header field open to tampering.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "test_util.h"

namespace voxplore::test {

struct NiftiHeader {
  std::int16_t dim[8] = {3, 4, 3, 2, 1, 1, 1, 1};
  std::int16_t datatype = 2;
  std::int16_t bitpix = 8;
  float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  float voxOffset = 352;
  float sclSlope = 1, sclInter = 0;
  std::int16_t qformCode = 0, sformCode = 0;
  float srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  char magic[4] = {'n', '+', '1', '\0'};
  std::int32_t sizeofHdr = 348;
  bool bigEndian = false;
};

template <typename T>
void put(std::string& h, std::size_t off, T v, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (swap)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(h.data() + off, b, sizeof(T));
}

/// The 348-byte header plus 4 extension bytes (352 bytes).
inline std::string niftiHeaderBytes(const NiftiHeader& n) {
  std::string h(352, '\0');
  const bool s = n.bigEndian;
  put(h, 0, n.sizeofHdr, s);
  for (int i = 0; i < 8; ++i) put(h, 40 + 2 * i, n.dim[i], s);
  put(h, 70, n.datatype, s);
  put(h, 72, n.bitpix, s);
  for (int i = 0; i < 8; ++i) put(h, 76 + 4 * i, n.pixdim[i], s);
  put(h, 108, n.voxOffset, s);
  put(h, 112, n.sclSlope, s);
  put(h, 116, n.sclInter, s);
  put(h, 252, n.qformCode, s);
  put(h, 254, n.sformCode, s);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) put(h, 280 + 16 * r + 4 * c, n.srow[r][c], s);
  std::memcpy(h.data() + 344, n.magic, 4);
  return h;
}

/// Header + padding to vox_offset + payload; gzipped when `gzip`.
inline void writeNifti(const std::string& path, const NiftiHeader& n, const std::string& payload,
                       bool gzip = false) {
  std::string bytes = niftiHeaderBytes(n);
  // Pad up to vox_offset (offsets beyond 1 MB are left unpadded: those tests want them past the
  // end).
  if (n.voxOffset > 352 && n.voxOffset < 1e6f)
    bytes.resize(static_cast<std::size_t>(n.voxOffset), '\0');
  bytes += payload;
  if (!gzip) {
    writeBytes(path, bytes);
    return;
  }
  gzFile gz = gzopen(path.c_str(), "wb");
  gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size()));
  gzclose(gz);
}

inline void gzipFile(const std::string& path, const std::string& bytes) {
  gzFile gz = gzopen(path.c_str(), "wb");
  gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size()));
  gzclose(gz);
}

}  // namespace voxplore::test
