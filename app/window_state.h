// The main window's state machine: what the window is doing with its volume. Loading and BVH
// builds run in the background; the window changes state only through these transitions:
//
//   Empty         -> Loading        a file is opened
//   Loading       -> Loading        a newer file supersedes the one loading
//   Loading       -> Ready          loaded; or failed or cancelled while a volume was shown
//   Loading       -> Empty          failed or cancelled with no volume shown
//   Ready         -> Loading        a file is opened
//   Ready         -> RebuildingBvh  the BVH leaf size changed
//   RebuildingBvh -> Ready          built (or failed: the old renderer stays)
//   RebuildingBvh -> Loading        a file is opened (the build is dropped)
#pragma once

namespace voxplore::app {

enum class WindowState { Empty, Loading, Ready, RebuildingBvh };

/// True for the transitions above.
constexpr bool isTransition(WindowState from, WindowState to) {
  using S = WindowState;
  switch (from) {
    case S::Empty:
      return to == S::Loading;
    case S::Loading:
      return to == S::Loading || to == S::Ready || to == S::Empty;
    case S::Ready:
      return to == S::Loading || to == S::RebuildingBvh;
    case S::RebuildingBvh:
      return to == S::Ready || to == S::Loading;
  }
  return false;
}

/// The state's name, for messages.
constexpr const char* stateName(WindowState s) {
  switch (s) {
    case WindowState::Empty:
      return "Empty";
    case WindowState::Loading:
      return "Loading";
    case WindowState::Ready:
      return "Ready";
    case WindowState::RebuildingBvh:
      return "RebuildingBvh";
  }
  return "?";
}

}  // namespace voxplore::app
