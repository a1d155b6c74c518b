// Errors and invariant checks shared by the whole renderer library.
//
// Input and user errors are `voxplore::Error` exceptions whose message is one
// sentence with context ("brain.nii: dim[3] = -4, must be > 0"); they are caught
// once at the CLI or GUI boundary. Invariant checks print both sides.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace voxplore {

/// A user-facing error: the message is one clear sentence naming the file and field. Control
/// characters (a file's bytes quoted in the message, say) are shown as \xHH, so the message
/// stays one printable line.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(printable(message)) {}

  static std::string printable(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if (u >= 0x20 && u != 0x7f) {
        out += c;
      } else {
        const char* hex = "0123456789abcdef";
        out += "\\x";
        out += hex[u >> 4];
        out += hex[u & 15];
      }
    }
    return out;
  }
};

/// Builds a message from streamable parts: `format("a = ", 3)`.
template <typename... Parts>
std::string format(const Parts&... parts) {
  std::ostringstream out;
  out.precision(10);
  (out << ... << parts);
  return out.str();
}

/// Throws an Error whose message is the concatenation of the parts.
template <typename... Parts>
[[noreturn]] void fail(const Parts&... parts) {
  throw Error(format(parts...));
}

/// Throws Error("<what>: <key> = v, must be in [lo, hi]") unless v is finite and in [lo, hi].
inline void requireInRange(double v, double lo, double hi, const std::string& what,
                           const char* key) {
  if (!(v >= lo && v <= hi)) fail(what, ": ", key, " = ", v, ", must be in [", lo, ", ", hi, "]");
}

}  // namespace voxplore

#define VX_CHECK(cond)                                                            \
  do {                                                                            \
    if (!(cond))                                                                  \
      throw std::logic_error(                                                     \
          ::voxplore::format(__FILE__, ":", __LINE__, ": check failed: " #cond)); \
  } while (0)

#define VX_CHECK_OP(a, op, b)                                                                     \
  do {                                                                                            \
    const auto& vx_a_ = (a);                                                                      \
    const auto& vx_b_ = (b);                                                                      \
    if (!(vx_a_ op vx_b_))                                                                        \
      throw std::logic_error(::voxplore::format(__FILE__, ":", __LINE__,                          \
                                                ": check failed: " #a " " #op " " #b " (", vx_a_, \
                                                " vs ", vx_b_, ")"));                             \
  } while (0)
#define VX_CHECK_EQ(a, b) VX_CHECK_OP(a, ==, b)
#define VX_CHECK_LE(a, b) VX_CHECK_OP(a, <=, b)
#define VX_CHECK_LT(a, b) VX_CHECK_OP(a, <, b)

#ifdef NDEBUG
#define VX_DCHECK(cond) ((void)0)
#else
#define VX_DCHECK(cond) VX_CHECK(cond)
#endif
