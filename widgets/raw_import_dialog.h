// The raw import dialog: the dims, voxel type, byte order, spacing and header bytes of a file
// without a header format, checked live against the file's size. OK stays disabled, with the
// reason in one sentence, while the file cannot hold the header and the voxels; a larger file
// is allowed with a note on what the extra bytes may be.
#pragma once

#include <QDialog>

#include "io/raw.h"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSpinBox;

namespace voxplore::widgets {

class RawImportDialog : public QDialog {
  Q_OBJECT

 public:
  /// For the file at `path` (its size is read once), its fields filled from `initial`.
  RawImportDialog(const QString& path, const RawDescriptor& initial, QWidget* parent = nullptr);

  void setDescriptor(const RawDescriptor& descriptor);
  /// The layout as the fields give it.
  RawDescriptor descriptor() const;
  QString path() const { return path_; }
  /// The size check as shown (expected bytes against the file's, and the verdict).
  QString checkText() const;
  /// True when OK is enabled: the file holds the header and the voxels.
  bool acceptable() const;

  QSpinBox* dimBox(int axis) const { return dims_[axis]; }
  QComboBox* typeBox() const { return type_; }
  QComboBox* byteOrderBox() const { return order_; }
  QDoubleSpinBox* spacingBox(int axis) const { return spacing_[axis]; }
  QDoubleSpinBox* headerBox() const { return header_; }
  QPushButton* okButton() const { return ok_; }

 private:
  void check();  ///< updates the check's text and the OK button

  QString path_;
  std::uint64_t fileBytes_ = 0;
  QString fileError_;  ///< why the file's size could not be read, or empty
  QSpinBox* dims_[3];
  QComboBox *type_, *order_;
  QDoubleSpinBox* spacing_[3];
  QDoubleSpinBox* header_;
  QLabel *sizes_, *verdict_, *commandLine_;
  QPushButton* ok_;
};

}  // namespace voxplore::widgets
