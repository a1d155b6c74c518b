// The dataset browser (dock): a folder tree filtered to the volume formats Voxplore reads; the
// selection's metadata from its header (format, dims, type, spacing, size on disk and in
// memory), read off the UI thread; an HDF5 file lists its 3D datasets with shape and type;
// double-click (or Enter) opens; recent files below. Headers are read on the browser's own
// thread, not Qt's global pool, which Qt's raster painting needs free (a header read that hangs
// on a slow disk must not hold up the window's painting).
#pragma once

#include <QFutureWatcher>
#include <QThreadPool>
#include <QWidget>

class QFileSystemModel;
class QLabel;
class QListWidget;
class QTreeView;

namespace voxplore::widgets {

/// What the browser shows about one file (filled off the UI thread).
struct FileInfo {
  QString path;
  QString text;               ///< metadata lines, or the reason the file cannot be read
  QStringList datasets;       ///< HDF5: dataset paths
  QStringList datasetLabels;  ///< HDF5: "path  256 x 256 x 128  uint16"
};

class DatasetBrowser : public QWidget {
  Q_OBJECT

 public:
  explicit DatasetBrowser(QWidget* parent = nullptr);
  ~DatasetBrowser() override;
  void setRoot(const QString& folder);
  QString root() const;
  void setRecentFiles(const QStringList& files);
  /// Shows the metadata of a file (as selecting it does).
  void select(const QString& path);
  /// The metadata shown (for tests), and the datasets listed.
  QString infoText() const;
  int datasetCount() const;
  /// Name filters of the supported formats ("*.nrrd", "*.nii.gz", ...).
  static QStringList nameFilters();
  /// Reads the metadata of a file (blocking; the browser calls it off the UI thread).
  static FileInfo describe(const QString& path);

 signals:
  /// `dataset` names an HDF5 dataset, else empty.
  void openRequested(const QString& path, const QString& dataset);
  void infoShown();

 private:
  void showInfo(const FileInfo& info);
  QFileSystemModel* model_;
  QTreeView* tree_;
  QLabel* info_;
  QListWidget* datasets_;
  QListWidget* recent_;
  QThreadPool pool_;  ///< one thread: one header is read at a time
  QFutureWatcher<FileInfo> watcher_;
  QString pending_;
};

}  // namespace voxplore::widgets
