// The Cutting panel: a crop box, a low and a high slider per world axis over the volume's box,
// and up to kMaxClipPlanes clip planes, each moved along its normal, flipped, turned off or
// deleted (docs/rendering-model.md, section 9). The panel keeps the exact values (the sliders
// show them rounded); the window turns a "Clip here" request into a plane facing the camera.
#pragma once

#include <QWidget>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <utility>
#include <vector>

#include "render/clip.h"

class QCheckBox;
class QLabel;
class QListWidget;
class QPushButton;
class QSlider;
class QVBoxLayout;

namespace voxplore::widgets {

class CuttingPanel : public QWidget {
  Q_OBJECT

 public:
  /// Positions of a slider: the crop sliders run over the volume's box, a plane's over the
  /// offsets d at which it touches the box's corners.
  static constexpr int kSteps = 1000;

  explicit CuttingPanel(QWidget* parent = nullptr);
  /// The volume's box: the crop sliders' range and the planes' travel (no signal).
  void setVolumeBox(glm::dvec3 lo, glm::dvec3 hi);
  /// Shows a cut: its crop box and planes (enabled), then `disabled` (turned off); no signal.
  void setClip(const Clip& clip, const std::vector<glm::dvec4>& disabled);
  /// The crop box (absent when it is the volume's box) and the enabled planes.
  Clip clip() const;
  /// The planes turned off, kept but not rendered.
  std::vector<glm::dvec4> disabledPlanes() const;
  /// Moves one face of the crop box to `value` (a handle dragged in the view), within the volume's
  /// box and at least one slider step (kSteps) of the volume from the opposite face; the sliders
  /// follow and clipChanged(dragging) is signalled.
  void moveCropFace(int axis, bool high, double value, bool dragging);
  /// Adds an enabled plane and selects it (nothing at kMaxClipPlanes planes); signals.
  void addPlane(glm::dvec4 plane);
  int planeCount() const { return int(planes_.size()); }
  int selectedPlane() const;

  QSlider* cropSlider(int axis, bool high) const { return crop_[axis][high ? 1 : 0]; }
  QPushButton* resetButton() const { return reset_; }
  QPushButton* clipHereButton() const { return clipHere_; }
  QPushButton* flipButton() const { return flip_; }
  QPushButton* deleteButton() const { return delete_; }
  QCheckBox* enabledBox() const { return enabled_; }
  QSlider* planeSlider() const { return planeSlider_; }
  QListWidget* planeList() const { return list_; }

 signals:
  /// The cut changed; `dragging` while a slider is held (the window renders coarsely).
  void clipChanged(bool dragging);
  /// "Clip here": the window answers with addPlane.
  void clipHereRequested();

 private:
  struct Plane {
    glm::dvec4 p;  ///< (nx, ny, nz, d): keeps n . x <= d
    bool enabled = true;
  };
  void buildCrop(QVBoxLayout* layout);
  void buildPlanes(QVBoxLayout* layout);
  void cropMoved(int axis, bool high, int position);
  void showCrop();
  void showPlanes();         ///< the list's rows, then the selected plane's controls
  void showSelectedPlane();  ///< slider, checkbox and buttons follow the selected plane
  /// The offsets d at which the selected plane's normal meets the box's nearest and farthest
  /// corners.
  std::pair<double, double> planeTravel(glm::dvec3 n) const;
  void edited(bool dragging = false);

  glm::dvec3 boxLo_{0.0}, boxHi_{1.0};
  CropBox cropBox_{glm::dvec3(0.0), glm::dvec3(1.0)};
  std::vector<Plane> planes_;
  QSlider* crop_[3][2];
  QLabel* cropLabel_[3];
  QPushButton *reset_, *clipHere_, *flip_, *delete_;
  QCheckBox* enabled_;
  QCheckBox* capped_;  ///< clip.capped
  QSlider* planeSlider_;
  QListWidget* list_;
  bool updating_ = false;
};

}  // namespace voxplore::widgets
