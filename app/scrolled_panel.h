// A dock's panel in a scroll area (the main window's docks).
#pragma once

#include <QScrollArea>
#include <QScrollBar>

namespace voxplore::app {

/// A panel in a scroll area, so a dock shorter than the panel keeps every control reachable;
/// as wide as the panel needs, so it never scrolls sideways.
inline QScrollArea* scrolled(QWidget* panel, QWidget* parent) {
  auto* area = new QScrollArea(parent);
  area->setWidget(panel);
  area->setWidgetResizable(true);
  area->setFrameShape(QFrame::NoFrame);
  area->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  area->setMinimumWidth(panel->minimumSizeHint().width() +
                        area->verticalScrollBar()->sizeHint().width());
  return area;
}

}  // namespace voxplore::app
