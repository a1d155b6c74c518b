// The dataset browser (dock): a folder tree filtered to the volume formats Voxplore reads; the
// selection's size on disk; double-click opens; recent files below.
#pragma once

#include <QWidget>

class QFileSystemModel;
class QLabel;
class QListWidget;
class QTreeView;

namespace voxplore::widgets {

class DatasetBrowser : public QWidget {
  Q_OBJECT

 public:
  explicit DatasetBrowser(QWidget* parent = nullptr);
  void setRoot(const QString& folder);
  QString root() const;
  void setRecentFiles(const QStringList& files);
  /// Name filters of the supported formats ("*.nrrd", "*.nii.gz", ...).
  static QStringList nameFilters();

 signals:
  void openRequested(const QString& path);

 private:
  void showInfo(const QString& path);
  QFileSystemModel* model_;
  QTreeView* tree_;
  QLabel* info_;
  QListWidget* recent_;
};

}  // namespace voxplore::widgets
