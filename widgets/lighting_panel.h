// Lighting: off / diffuse / Phong, ka, kd, ks, shininess, headlight or a fixed light by azimuth
// and elevation relative to the camera (docs/rendering-model.md, section 5).
#pragma once

#include <QWidget>

#include "render/frame.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;

namespace voxplore::widgets {

class LightingPanel : public QWidget {
  Q_OBJECT

 public:
  explicit LightingPanel(QWidget* parent = nullptr);
  void setLighting(const Lighting& lighting);  ///< no signal
  Lighting lighting() const;

  QComboBox* modeBox() const { return mode_; }
  QDoubleSpinBox* spin(
      const char* name) const;  ///< "ka", "kd", "ks", "shininess", "azimuth", "elevation"

 signals:
  void lightingChanged(const voxplore::Lighting& lighting);

 private:
  void emitChanged();
  void updateEnabled();
  QComboBox* mode_;
  QDoubleSpinBox *ka_, *kd_, *ks_, *shininess_, *azimuth_, *elevation_;
  QCheckBox* headlight_;
  bool updating_ = false;
};

}  // namespace voxplore::widgets
