// Session files (.voxplore): a session that loads must validate, save, and load back equal.
#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "session/session.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore;
  using namespace voxplore::fuzz;
  const std::string path = writeInput("in.voxplore", data, size);
  Session s;
  try {
    s = loadSession(path);
  } catch (const Error& e) {
    checkMessage(e);
    return 0;
  }
  try {
    s.frame.validate("fuzz");
    (void)s.resolvedVolumePath(path);
    const std::string saved = (scratch() / "saved.voxplore").string();
    saveSession(s, saved);
    const Session back = loadSession(saved);
    if (toJson(back).dump() != toJson(s).dump()) die("a session does not load back as saved");
  } catch (const Error& e) {
    die(std::string("a loaded session fails to validate or round-trip: ") + e.what());
  }
  return 0;
}
