// What the views draw over their images: rulers (a line, its end points and its length) and the
// colours of the three axes, shared by the 3D view's annotations and the slice views.
#pragma once

#include <QColor>
#include <QPointF>
#include <QString>
#include <array>
#include <cstdint>
#include <glm/vec3.hpp>

#include "core/volume.h"

class QPainter;

namespace voxplore::widgets {

/// A ruler as a view draws it: end points in world coordinates and its label (the length).
struct RulerMark {
  glm::dvec3 a{0.0}, b{0.0};
  QString label;
};

/// The colour of axis 0, 1 or 2 (x red, y green, z blue, as the 3D view's axis triad): a slice
/// view's frame and label, and its plane's outline in the 3D view.
QColor axisColor(int axis);
/// The rulers' colour.
QColor rulerColor();

/// A length in world units as rulers show it ("12.35 mm"; "units" when `unit` is empty).
QString lengthText(double length, const QString& unit);

/// A ruler from `a` to `b` (widget pixels) with its end points and `label` beside `b`; `faint`
/// draws it thin and dashed (a ruler seen off its plane).
void drawRuler(QPainter& p, QPointF a, QPointF b, const QString& label, bool faint);
/// The first end point of a ruler being made.
void drawRulerPoint(QPainter& p, QPointF at);

/// The four corners (in order round it) of the rectangle where slice `index` across `axis` cuts
/// the volume's box, in world coordinates.
std::array<glm::dvec3, 4> sliceCorners(const Volume& volume, int axis, std::int64_t index);

}  // namespace voxplore::widgets
