// An input a widget answers (a key, a mouse gesture) and what it does: the widgets publish
// theirs so the help's list of shortcuts is made from the same tables the handlers read.
#pragma once

#include <QString>

namespace voxplore::widgets {

struct Binding {
  QString input;  ///< "R", "Left drag", "Wheel", keys in the platform's names
  QString action;
};

}  // namespace voxplore::widgets
