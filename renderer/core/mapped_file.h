// A file's bytes mapped into memory copy-on-write, as a volume's voxels: opening a volume
// stored as it is in its file then costs no copy and no allocation, only the page cache's
// pages. A file that shrinks beneath its mapping would kill the program with SIGBUS on the next
// access to a page past its new end; a handler maps zero pages there instead and marks the
// mapping, so that the program can say so in one sentence (fileMappingProblem).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace voxplore {

/// One mapping: `data` points at the first byte asked for, inside [base, base + length).
struct FileMapping {
  std::uint8_t* base = nullptr;
  std::size_t length = 0;
  std::uint8_t* data = nullptr;
  int slot = -1;  ///< its entry in the registry the SIGBUS handler reads
};

/// Maps `bytes` bytes of `path` from `offset` copy-on-write (writes stay private), followed by
/// `padding` zero bytes; nullopt when the file cannot be mapped (the caller reads it instead).
/// The file's size and modification time are kept to tell a change later.
std::optional<FileMapping> mapFileRange(const std::string& path, std::uint64_t offset,
                                        std::uint64_t bytes, std::size_t padding);
/// Unmaps it and frees its registry entry.
void unmapFileRange(const FileMapping& m);
/// Empty while the file is as it was when mapped; else one sentence naming it: it shrank
/// (an access faulted, and reads zeros since) or its size or modification time changed.
std::string fileMappingProblem(const FileMapping& m);

/// Whether loads map files at all (tests compare mapped and copied loads; true by default).
bool fileMappingEnabled();
void setFileMappingEnabled(bool enabled);

}  // namespace voxplore
